"""Global joint-space planning with OMPL: from the current configuration to the start of the
demonstration-based trajectory, avoiding the collision map.

RRTConnect by default (any planner of ``PLANNERS``), path simplification, then the trapezoidal
time parameterisation of :mod:`delta_bt.motion.timing`. Every motion OMPL tries between two
states, and every shortcut, is checked whole by
:meth:`delta_bt.motion.checker.StateChecks.segment_free` (conservative advancement,
:mod:`delta_bt.motion.swept`): a path found is collision-free between its states too, so
validation, which checks the timed trajectory every 5 mm, passes it. A plan runs in the skill's
thread; its cancel token (:mod:`delta_bt.cancel`) ends OMPL's solve through its termination
condition, so a halted skill stops planning at once.

Holding an object, a plan is asked to keep the object's safety margin too (``keep``,
:mod:`delta_bt.motion.margins`): the robot knows where the object sits in the hand only to a few
millimetres, and an exact path may graze a shelf's side with it.
"""

from __future__ import annotations

import functools
import itertools
import time
from dataclasses import dataclass

import numpy as np

from delta_bt.cancel import CancelToken, check
from delta_bt.errors import UnknownNameError
from delta_bt.motion.checker import StateChecks


def _planners() -> dict:
    from ompl import geometric as og

    return {"RRTConnect": og.RRTConnect, "RRT": og.RRT, "RRTstar": og.RRTstar, "PRM": og.PRM,
            "PRMstar": og.PRMstar, "InformedRRTstar": og.InformedRRTstar}


PLANNER_NAMES = ("RRTConnect", "RRT", "RRTstar", "PRM", "PRMstar", "InformedRRTstar")


@dataclass(frozen=True)
class GlobalPlannerConfig:
    """Planner choice and budgets.

    Attributes:
        planner: an OMPL geometric planner of ``PLANNER_NAMES``.
        time_budget_s: the most time one solve may take (s).
        simplify: shorten the path by greedy shortcuts (OMPL's own simplifier costs about ten
            times the solve here).
        seed: OMPL's random seed (set once per process, before its first use).
        range: longest tree edge (rad) of tree planners; short edges are cheap to check.
        keep_tries: solves (each within ``time_budget_s``) a plan with a stricter check to keep
            (:func:`plan_joint_path`'s ``keep``) may take to find a path that check passes.
    """

    planner: str = "RRTConnect"
    time_budget_s: float = 1.0
    simplify: bool = True
    seed: int = 0
    range: float = 1.0
    keep_tries: int = 3

    def __post_init__(self) -> None:
        if self.planner not in PLANNER_NAMES:
            raise UnknownNameError("OMPL planner", self.planner, list(PLANNER_NAMES))


@dataclass(frozen=True)
class PathResult:
    """A collision-free joint path (K, dof) from start to goal, or why there is none."""

    ok: bool
    path: np.ndarray
    reason: str
    seconds: float
    checks: int


_seeded = False


def _seed_once(seed: int) -> None:
    global _seeded
    if not _seeded:
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_NONE) if hasattr(ou, "LogLevel") else ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(seed)
        _seeded = True


def plan_joint_path(checker: StateChecks, q_start: np.ndarray, q_goal: np.ndarray,
                    config: GlobalPlannerConfig = GlobalPlannerConfig(),
                    cancel: CancelToken | None = None, keep: StateChecks | None = None) -> PathResult:
    """Plan from ``q_start`` to ``q_goal`` (rad) in this process.

    ``keep``: a stricter check the path should pass where it can (a held object's safety margin,
    :func:`delta_bt.motion.margins.transit_checker`). A path ``checker`` finds that ``keep``
    rejects is planned again, up to ``config.keep_tries`` solves; where none passes, the first
    path found is returned. A straight motion only ``checker`` passes is planned with ``keep``.

    Raises:
        CancelledError: when ``cancel`` is set, checked between solves and by OMPL as it searches.
    """
    started = time.perf_counter()
    checks_before = checker.checks + (keep.checks if keep is not None else 0)
    robot = checker.robot
    q_start, q_goal = np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)

    def done(ok: bool, path: np.ndarray | None, reason: str = "") -> PathResult:
        checks = checker.checks + (keep.checks if keep is not None else 0) - checks_before
        path = np.zeros((0, robot.dof)) if path is None else path
        return PathResult(ok, path, reason, time.perf_counter() - started, checks)

    for label, q in (("start", q_start), ("goal", q_goal)):
        contacts = checker.contacts(q) if robot.within_limits(q) else []
        if not robot.within_limits(q) or contacts:
            why = f"'{contacts[0].body_a}' touches '{contacts[0].body_b}'" if contacts else "outside the joint limits"
            return done(False, None, f"the {label} configuration is invalid: {why}")
    straight = np.array([q_start, q_goal])
    direct = checker.segment_free(q_start, q_goal)
    if direct and (keep is None or keep.segment_free(q_start, q_goal)):
        return done(True, straight)
    if direct:  # the exact search would return the straight motion: search with the stricter check
        path = _solve(keep, q_start, q_goal, config, cancel)
        check(cancel, "global planning")
        return done(True, straight if path is None else _simplified(path, keep, config))
    first = None
    for _ in range(config.keep_tries if keep is not None else 1):
        path = _solve(checker, q_start, q_goal, config, cancel)
        check(cancel, "global planning")
        if path is None:
            break
        if keep is not None and _path_free(keep, path):  # simplified within the stricter check too
            return done(True, _simplified(path, keep, config))
        path = _simplified(path, checker, config)
        if keep is None or _path_free(keep, path):
            return done(True, path)
        first = path if first is None else first
    if first is not None:
        return done(True, first)
    return done(False, None, f"{config.planner} found no collision-free path within {config.time_budget_s:g} s")


def _path_free(checker: StateChecks, path: np.ndarray) -> bool:
    return all(checker.segment_free(a, b) for a, b in itertools.pairwise(path))


def _simplified(path: np.ndarray, checker: StateChecks, config: GlobalPlannerConfig) -> np.ndarray:
    return shortcut(path, checker, ends_blocked=True) if config.simplify else path


def _solve(checker: StateChecks, q_start: np.ndarray, q_goal: np.ndarray, config: GlobalPlannerConfig,
           cancel: CancelToken | None = None) -> np.ndarray | None:
    """OMPL's path, each of its motions checked whole; None when none found."""
    from ompl import base as ob
    from ompl import geometric as og

    robot = checker.robot
    _seed_once(config.seed)
    space = ob.RealVectorStateSpace(robot.dof)
    bounds = ob.RealVectorBounds(robot.dof)
    # Joints with a wide (continuous, +-2 pi) range are searched within pi of the start and goal:
    # the rest of their range only repeats the same arm poses.
    low = np.maximum(robot.lower, np.minimum(q_start, q_goal) - np.pi)
    high = np.minimum(robot.upper, np.maximum(q_start, q_goal) + np.pi)
    for i in range(robot.dof):
        bounds.setLow(i, float(low[i]))
        bounds.setHigh(i, float(high[i]))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(lambda s: checker.valid(np.array([s[i] for i in range(robot.dof)])))
    info = setup.getSpaceInformation()
    motions = _motion_validator()(info, checker)
    info.setMotionValidator(motions)
    start, goal = space.allocState(), space.allocState()
    for i in range(robot.dof):
        start[i], goal[i] = float(q_start[i]), float(q_goal[i])
    setup.setStartAndGoalStates(start, goal)
    planner = _planners()[config.planner](info)
    if config.range > 0 and hasattr(planner, "setRange"):
        planner.setRange(config.range)
    setup.setPlanner(planner)
    if cancel is None:
        solved = setup.solve(config.time_budget_s)
    else:  # the solve ends at its budget or as soon as the work is cancelled
        solved = setup.solve(ob.plannerOrTerminationCondition(ob.timedPlannerTerminationCondition(config.time_budget_s),
                                                              ob.PlannerTerminationCondition(cancel.is_set)))
        if cancel.is_set():
            return None
    if not solved or not setup.haveExactSolutionPath():
        return None
    solution = setup.getSolutionPath()
    return np.array([[solution.getState(k)[i] for i in range(robot.dof)] for k in range(solution.getStateCount())])


@functools.cache
def _motion_validator():
    """The class of OMPL's check of the motion between two states (OMPL is imported on first use)."""
    from ompl import base as ob

    class MotionValidator(ob.MotionValidator):
        """The checker's certified segment check."""

        def __init__(self, info, checker: StateChecks) -> None:
            super().__init__(info)
            self.checker = checker
            self.dof = checker.robot.dof

        def checkMotion(self, s1, s2) -> bool:  # OMPL's name
            a = np.array([s1[i] for i in range(self.dof)])
            return self.checker.segment_free(a, np.array([s2[i] for i in range(self.dof)]))

    return MotionValidator


def shortcut(path: np.ndarray, checker: StateChecks, ends_blocked: bool = False) -> np.ndarray:
    """Greedy string pulling: from each kept state jump to the farthest state a straight
    collision-free segment reaches (each segment checked whole); ``ends_blocked``: the straight
    segment from the first state to the last is known to be blocked."""
    kept, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        if ends_blocked and i == 0 and j > 1:
            j -= 1
        while j > i + 1 and not checker.segment_free(path[i], path[j]):
            j -= 1
        kept.append(path[j])
        i = j
    return np.array(kept)
