"""The last-inch motion planner: shaped candidate motions become a validated arm motion.

A skill's policy (:mod:`delta_bt.skills.grasping`, :mod:`delta_bt.skills.shaping`) shapes the
demonstration into candidate tool waypoints for the object at its estimated pose, perturbed and
turned in the order they are to be tried. For each candidate in turn: solve IK for its first
waypoint (nearest the current configuration), follow the waypoints from there with placo's QP IK
(stage 2, the last inch), time and validate them, then plan a collision-free joint path to that
first waypoint with OMPL (stage 1), time and validate it: the last inch first, as it fails more
often and costs less. The first candidate whose stages all succeed is the plan; every failed
attempt keeps its reason.
Nothing that fails validation is returned as executable.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from delta_bt import cancel
from delta_bt.cancel import CancelToken
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.ik import IKError, ToolIK
from delta_bt.motion.margins import transit_checker
from delta_bt.motion.timing import simplify_path, time_parameterize
from delta_bt.motion.tracking import Tracker, TrackingConfig, TrackingResult
from delta_bt.motion.validate import Violation, validate
from delta_bt.skills.shaping import Candidate
from delta_bt.types import JointTrajectory
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot

#: Joint-space tolerance (rad) when thinning the tracked path before timing it: 0.5 mrad keeps the
#: timed motion within about 0.5 mm of the tracked one (clearances in a tight shelf are a few mm).
FOLLOW_SIMPLIFY = 0.0005


@dataclass(frozen=True)
class Attempt:
    """One try at an object-pose offset: the stage that failed (or "ok") and why."""

    offset: tuple[float, float, float, float]
    stage: str
    reason: str
    #: The collision that failed a validation stage, if one did (its configuration and contact).
    collision: Violation | None = None


def _collision(problems: list[Violation]) -> Violation | None:
    return next((p for p in problems if p.kind == "collision"), None)


@dataclass(frozen=True)
class MotionPlan:
    """The validated motion, or the reasons of every failed attempt."""

    ok: bool
    approach: JointTrajectory | None = None
    follow: JointTrajectory | None = None
    waypoints: np.ndarray | None = None
    tracking: TrackingResult | None = None
    attempts: tuple[Attempt, ...] = ()
    plan_seconds: float = 0.0

    @property
    def collisions(self) -> list[Violation]:
        """The collisions that failed its attempts' validations, in order."""
        return [a.collision for a in self.attempts if a.collision is not None]

    @property
    def reason(self) -> str:
        """Why planning failed, or '': how many attempts failed at each stage, most first, each
        with the first such attempt's reason (:func:`summarise`)."""
        return "" if self.ok else summarise(self.attempts)


def summarise(attempts: tuple[Attempt, ...] | list[Attempt]) -> str:
    """One line for failed ``attempts``: "13 tries failed: 7 ik (why), 6 validate follow (why)",
    the stages in order of how many failed there (ties: the first to fail first), each with its
    first attempt's reason, whole."""
    failed = [a for a in attempts if a.stage != "ok"]
    if not failed:
        return ""
    stages: dict[str, list[Attempt]] = {}
    for a in failed:
        stages.setdefault(a.stage, []).append(a)
    order = sorted(stages, key=lambda st: -len(stages[st]))  # stable: ties keep the first to fail first
    parts = [f"{len(stages[st])} {st} ({stages[st][0].reason})" for st in order]
    tries = "1 try failed" if len(failed) == 1 else f"{len(failed)} tries failed"
    return f"{tries}: {', '.join(parts)}"


@dataclass
class LastInchPlanner:
    """Plans skill motions for one robot, collision map and gripper state.

    Args:
        robot: the robot.
        cmap: obstacles for the global stage.
        width: gripper opening (m) during the motion.
        follow_map: obstacles for the last inch (the target's own points removed for a grasp);
            defaults to ``cmap``.
        held: held object's model and ``T_tool_object``.
        transit_held: the held object grown by a safety margin: the global stage keeps it where
            it finds such a path (:func:`delta_bt.motion.margins.transit_checker`: exactly only
            near the obstacles the current or start configuration lies within the margin of).
        target: the manipulated object's mesh model and estimated pose ``T_base_object``: both
            stages are checked against it there (precisely, where voxels would be too coarse).
        carry_tilt: the most (rad) the held object may tilt from the vertical on the way to the
            last inch (a container carried with liquid); the last inch itself tilts it as shaped.
        cancel: the running skill's cancel token: planning stops (raising
            :class:`delta_bt.errors.CancelledError`) once it is set, mid-solve included.
    """

    robot: Robot
    cmap: CollisionMap
    width: float
    follow_map: CollisionMap | None = None
    held: tuple[ObjectModel, np.ndarray] | None = None
    transit_held: tuple[ObjectModel, np.ndarray] | None = None
    target: tuple[ObjectModel, np.ndarray] | None = None
    global_config: GlobalPlannerConfig = field(default_factory=GlobalPlannerConfig)
    tracking_config: TrackingConfig = field(default_factory=TrackingConfig)
    carry_tilt: float | None = None
    cancel: CancelToken | None = None

    def __post_init__(self) -> None:
        follow = self.follow_map if self.follow_map is not None else self.cmap
        self.ik = ToolIK(self.robot)
        # The global stage avoids the target too, as a mesh at its estimated pose (a grasp's map
        # has the target's own points removed).
        self.checker = MotionChecker(self.robot, self.cmap, self.width, self.held, target=self.target,
                                     carry_tilt=self.carry_tilt)
        self.follow_checker = MotionChecker(self.robot, follow, self.width, self.held, target=self.target)
        self.tracker = Tracker(self.robot, follow, self.tracking_config)
        # the held object's margin against everything, for each candidate's transit (built once)
        self.transit_plain = None if self.transit_held is None else MotionChecker(
            self.robot, self.cmap, self.width, self.transit_held, target=self.target, carry_tilt=self.carry_tilt)

    def plan(self, q_current: np.ndarray, candidates: Iterable[Candidate]) -> MotionPlan:
        """Plan the first of ``candidates`` (shaped tool waypoints, in the order to try them) whose
        global path, tracking and validation all succeed from ``q_current``."""
        attempts: list[Attempt] = []
        seconds = 0.0
        for candidate in candidates:
            cancel.check(self.cancel, "last-inch planning")
            waypoints, offset = candidate.waypoints, candidate.offset
            try:
                q_start = self.ik.solve(waypoints[0], q_current, accept=self.checker.valid, cancel=self.cancel)
            except IKError as exc:
                attempts.append(Attempt(offset, "ik", str(exc)))
                continue
            # The last inch first: it fails more often than the way to its start, and costs less.
            tracked = self.tracker.track(waypoints, q_start, self.width, cancel=self.cancel)
            if not tracked.ok:
                attempts.append(Attempt(offset, "tracking", tracked.reason))
                continue
            follow = time_parameterize(simplify_path(np.vstack([q_start, tracked.positions]), FOLLOW_SIMPLIFY),
                                       self.robot.velocity_limits, velocity_fraction=0.5)
            problems = validate(follow, self.follow_checker, q_start)
            if problems:
                attempts.append(Attempt(offset, "validate follow", "; ".join(p.detail for p in problems),
                                        _collision(problems)))
                continue
            keep = None if self.transit_held is None else transit_checker(
                self.robot, self.cmap, self.width, self.held, self.transit_held, (q_current, q_start),
                target=self.target, carry_tilt=self.carry_tilt, plain=self.transit_plain)
            path = plan_joint_path(self.checker, q_current, q_start, self.global_config, cancel=self.cancel, keep=keep)
            seconds += path.seconds
            if not path.ok:
                attempts.append(Attempt(offset, "global", path.reason))
                continue
            approach = time_parameterize(path.path, self.robot.velocity_limits)
            problems = validate(approach, self.checker, q_current)
            if problems:
                attempts.append(Attempt(offset, "validate approach", "; ".join(p.detail for p in problems),
                                        _collision(problems)))
                continue
            attempts.append(Attempt(offset, "ok", ""))
            return MotionPlan(True, approach, follow, waypoints, tracked, tuple(attempts), seconds)
        return MotionPlan(False, attempts=tuple(attempts), plan_seconds=seconds)
