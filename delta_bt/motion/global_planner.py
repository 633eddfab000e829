"""Global joint-space planning with OMPL: from the current configuration to the start of the
demonstration-based trajectory, avoiding the collision map.

RRTConnect by default (any planner of ``PLANNERS``), path simplification, then the trapezoidal
time parameterisation of :mod:`delta_bt.motion.timing`. A plan runs in the skill's thread; its
cancel token (:mod:`delta_bt.cancel`) ends OMPL's solve through its termination condition, so a
halted skill stops planning at once.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass

import numpy as np

from delta_bt.cancel import CancelToken, check
from delta_bt.errors import UnknownNameError
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.validate import REACH as VALIDATION_REACH
from delta_bt.motion.validate import RESOLUTION as VALIDATION_RESOLUTION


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
        edge_resolution: joint step (rad) at which OMPL checks motions between states; the final
            trajectory is checked again at 5 mm by :func:`delta_bt.motion.validate.validate`.
        simplify: shorten the path by greedy shortcuts (OMPL's own simplifier costs about ten
            times the solve here).
        seed: OMPL's random seed (set once per process, before its first use).
        range: longest tree edge (rad) of tree planners; short edges are cheap to check.
    """

    planner: str = "RRTConnect"
    time_budget_s: float = 1.0
    edge_resolution: float = 0.05
    simplify: bool = True
    seed: int = 0
    range: float = 1.0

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


def plan_joint_path(checker: MotionChecker, q_start: np.ndarray, q_goal: np.ndarray,
                    config: GlobalPlannerConfig = GlobalPlannerConfig(),
                    cancel: CancelToken | None = None) -> PathResult:
    """Plan from ``q_start`` to ``q_goal`` (rad) in this process.

    Raises:
        CancelledError: when ``cancel`` is set, checked between solves and by OMPL as it searches.
    """
    started = time.perf_counter()
    checks_before = checker.checks
    robot = checker.robot
    q_start, q_goal = np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)

    def done(ok: bool, path: np.ndarray, reason: str = "") -> PathResult:
        return PathResult(ok, path, reason, time.perf_counter() - started, checker.checks - checks_before)

    for label, q in (("start", q_start), ("goal", q_goal)):
        contacts = checker.contacts(q) if robot.within_limits(q) else []
        if not robot.within_limits(q) or contacts:
            why = f"'{contacts[0].body_a}' touches '{contacts[0].body_b}'" if contacts else "outside the joint limits"
            return done(False, np.zeros((0, robot.dof)), f"the {label} configuration is invalid: {why}")
    # A path is checked at the validation's resolution (5 mm of any link's travel), the straight one
    # too; one found at the edge resolution that grazes something between its checked states is
    # planned again, finer.
    fine = VALIDATION_RESOLUTION / VALIDATION_REACH
    if _segment_free(checker, q_start, q_goal, fine):
        return done(True, np.array([q_start, q_goal]))

    for resolution in (config.edge_resolution, max(fine, config.edge_resolution / 4), fine):
        path = _solve(checker, q_start, q_goal, config, resolution, cancel)
        check(cancel, "global planning")
        if path is None:
            return done(False, np.zeros((0, robot.dof)),
                        f"{config.planner} found no collision-free path within {config.time_budget_s:g} s")
        if all(_segment_free(checker, a, b, fine) for a, b in itertools.pairwise(path)):
            return done(True, path)
    return done(False, np.zeros((0, robot.dof)), f"{config.planner}'s paths graze obstacles between their "
                                                 "checked states, also at a finer edge resolution")


def _solve(checker: MotionChecker, q_start: np.ndarray, q_goal: np.ndarray, config: GlobalPlannerConfig,
           resolution: float, cancel: CancelToken | None = None) -> np.ndarray | None:
    """OMPL's path (simplified), its motions checked every ``resolution`` rad; None when none found."""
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
    info.setStateValidityCheckingResolution(resolution / space.getMaximumExtent())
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
    path = np.array([[solution.getState(k)[i] for i in range(robot.dof)] for k in range(solution.getStateCount())])
    return shortcut(path, checker, resolution) if config.simplify else path


def _segment_free(checker: MotionChecker, a: np.ndarray, b: np.ndarray, resolution: float) -> bool:
    steps = max(2, int(np.ceil(np.abs(b - a).max() / resolution)) + 1)
    return checker.first_invalid(a + np.linspace(0.0, 1.0, steps)[1:-1, None] * (b - a)) is None


def shortcut(path: np.ndarray, checker: MotionChecker, resolution: float) -> np.ndarray:
    """Greedy string pulling: from each kept state jump to the farthest state a straight
    collision-free segment reaches (segments checked every ``resolution`` rad)."""
    kept, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not _segment_free(checker, path[i], path[j], resolution):
            j -= 1
        kept.append(path[j])
        i = j
    return np.array(kept)
