"""The last-inch motion planner: a demonstrated trajectory becomes a validated arm motion.

For an estimated object pose: retarget the demonstration (``delta_bt.skills.retarget``), solve
IK for its first waypoint (nearest the current configuration), plan a collision-free joint path
there with OMPL (stage 1), follow the aligned waypoints with placo's QP IK (stage 2), time both
and validate both. When a stage fails, the object pose is perturbed by the next entry of the
perturbation schedule and everything is planned again; every failed attempt keeps its reason.
Nothing that fails validation is returned as executable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from delta_bt import cancel
from delta_bt import geometry as geo
from delta_bt.cancel import CancelToken
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.corridor import entry_turn, lateral_shift
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.ik import IKError, ToolIK
from delta_bt.motion.timing import simplify_path, time_parameterize
from delta_bt.motion.tracking import Tracker, TrackingConfig, TrackingResult
from delta_bt.motion.validate import Violation, validate
from delta_bt.skill_config import POLICIES
from delta_bt.skills.retarget import facing_base, facing_yaw, retarget, straighten
from delta_bt.types import JointTrajectory
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot

#: Joint-space tolerance (rad) when thinning the tracked path before timing it: 0.5 mrad keeps the
#: timed motion within about 0.5 mm of the tracked one (clearances in a tight shelf are a few mm).
FOLLOW_SIMPLIFY = 0.0005
#: Other sides (rad, about the object's axis from facing the base) a grasp, a pour or a place of a
#: symmetric object is tried from when every perturbation of the first fails; the most (rad) the
#: walls beside a grasp's entry turn it; what centring the fingers keeps between an inner face and
#: the object (m). Reasons in ``config/skills.yaml``: grasp.
GRASP_TURNS = tuple(np.radians(POLICIES.grasp.turns_deg))
ENTRY_MAX_TURN = np.radians(POLICIES.grasp.entry_max_turn_deg)
CORRIDOR_KEEP = POLICIES.grasp.corridor_keep


@dataclass(frozen=True)
class PerturbationSchedule:
    """Object-pose perturbations tried in order after the unperturbed pose: each translation
    magnitude (m) along ±x, ±y, ±z, then each yaw (rad) both ways, all within the bounds."""

    translations: tuple[float, ...] = (0.005, 0.01)
    rotations: tuple[float, ...] = (np.radians(3.0), np.radians(6.0))
    max_translation: float = 0.015
    max_rotation: float = np.radians(8.0)

    def offsets(self) -> list[tuple[float, float, float, float]]:
        """(dx, dy, dz, dyaw) in the object frame, the unperturbed pose first."""
        out = [(0.0, 0.0, 0.0, 0.0)]
        for d in self.translations:
            if d <= self.max_translation:
                for axis in range(3):
                    for sign in (1.0, -1.0):
                        offset = [0.0, 0.0, 0.0, 0.0]
                        offset[axis] = sign * d
                        out.append(tuple(offset))
        for r in self.rotations:
            if r <= self.max_rotation:
                out += [(0.0, 0.0, 0.0, r), (0.0, 0.0, 0.0, -r)]
        return out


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
        follow_map: obstacles for the last inch (the target's own points removed for a grasp);
            defaults to ``cmap``.
        width: gripper opening (m) during the motion.
        held: held object's model and ``T_tool_object``; a motion with one is aligned about the
            vertical only, so that the object stays as upright as demonstrated.
        transit_held: the held object grown by a safety margin: the global stage plans with it
            where the current and start configurations are clear by that margin and it finds a path
            (else with ``held``).
        target: the manipulated object's mesh model; the last inch is checked against it at its
            estimated pose (precisely, where voxels would be too coarse), and when it is
            rotationally symmetric its yaw is chosen to face the robot.
        grasp: the demonstration ends in a grasp of ``target``: a symmetric target's yaw makes the
            final tool axis point along the ray from the base (:func:`facing_base`) rather than
            the approach come from the current end effector, the last ``straight`` metres (after
            ``straight_gap`` to turn onto it) run along the grasp axis (:func:`straighten`), and
            the grasp shifts sideways to centre the open fingers between the obstacles
            (:func:`delta_bt.motion.corridor.lateral_shift`).
        face_base: turn a symmetric target so that the final tool axis points along the ray from
            the base (as for a grasp) rather than the approach come from the current end
            effector: a pour then rolls the wrist about that axis beside the container. The
            demonstration is then used as it is around the target, without the alignment.
        carry_tilt: the most (rad) the held object may tilt from the vertical on the way to the
            last inch (a container carried with liquid); the last inch itself tilts it as
            demonstrated.
        free_yaw: the frame's yaw about its own z is free (a place of a symmetric held object):
            when every perturbation fails, the whole motion is tried turned about the target by
            each of :data:`GRASP_TURNS`, as a grasp is (the hand may come from another side).
        align: rotate the demonstration about the target to start from the current end effector
            (the paper's alignment); ``False`` uses it as demonstrated about the target frame (a
            place, whose frame's yaw was chosen for the arm).
        cancel: the running skill's cancel token: planning stops (raising
            :class:`delta_bt.errors.CancelledError`) once it is set, mid-solve included.
    """

    robot: Robot
    cmap: CollisionMap
    width: float
    follow_map: CollisionMap | None = None
    held: tuple[ObjectModel, np.ndarray] | None = None
    transit_held: tuple[ObjectModel, np.ndarray] | None = None
    target: ObjectModel | None = None
    global_config: GlobalPlannerConfig = field(default_factory=GlobalPlannerConfig)
    tracking_config: TrackingConfig = field(default_factory=TrackingConfig)
    schedule: PerturbationSchedule = field(default_factory=PerturbationSchedule)
    grasp: bool = False
    face_base: bool = False
    straight: float = 0.12
    straight_gap: float = 0.03
    carry_tilt: float | None = None
    free_yaw: bool = False
    align: bool = True
    cancel: CancelToken | None = None

    def __post_init__(self) -> None:
        follow = self.follow_map if self.follow_map is not None else self.cmap
        self.ik = ToolIK(self.robot)
        self.checker = MotionChecker(self.robot, self.cmap, self.width, self.held, carry_tilt=self.carry_tilt)
        self._follow_map = follow
        self.tracker = Tracker(self.robot, follow, self.tracking_config)

    def _fingers(self) -> tuple[float, float]:
        """A finger's thickness along the closing axis and its pads' extent along the tool x (m)."""
        gripper = self.robot.config.gripper
        links = {self.robot.model.joints[j].child for j in gripper.finger_joints}
        fingers = [s for s in self.robot.model.shapes if s.link in links and s.kind == "box"]
        return max((s.dims[1] for s in fingers), default=0.0), gripper.pad_width

    def _entry_turn(self, T_grasp: np.ndarray) -> float:
        """The turn (rad) about the vertical through the grasp that lays its straight entry along
        the known walls beside it (:func:`delta_bt.motion.corridor.entry_turn`)."""
        thickness, pad = self._fingers()
        z = float(T_grasp[2, 3])
        return entry_turn(T_grasp, self._follow_map.fixtures, self.width, thickness, self.straight,
                          (z - pad / 2, z + pad / 2), ENTRY_MAX_TURN)

    def _centred(self, T_base_obj: np.ndarray, T_obj_grasp: np.ndarray) -> np.ndarray:
        """``T_base_obj`` moved along the grasp's closing axis so that the fingers centre in their corridor."""
        gripper = self.robot.config.gripper
        thickness, _ = self._fingers()
        T_grasp = T_base_obj @ T_obj_grasp
        z_lo, z_hi = gripper.pad_z_range
        limit = max(0.0, (self.width - 2 * self.target.footprint_radius) / 2 - CORRIDOR_KEEP)
        shift = lateral_shift(T_grasp, self._follow_map.as_fixtures(), self.width, thickness, gripper.pad_width / 2,
                              (z_lo - self.straight, z_hi), limit)
        return geo.transform(t=T_grasp[:3, 1] * shift) @ T_base_obj

    def plan(self, q_current: np.ndarray, T_base_obj: np.ndarray, T_obj_ee: np.ndarray,
             approach_from: np.ndarray | None = None) -> MotionPlan:
        """Plan the skill whose demonstration is ``T_obj_ee`` (N, 4, 4) for the object at ``T_base_obj``.

        The demonstration is aligned to start from the direction of the current end effector, or
        of the point ``approach_from`` (base frame, m) when given."""
        attempts: list[Attempt] = []
        seconds = 0.0
        T_current = self.robot.tool_pose(q_current)
        if approach_from is not None:
            T_current = geo.transform(T_current[:3, :3], approach_from)
        symmetric = self.target is not None and self.target.rotationally_symmetric
        # A symmetric object's yaw is free: face the demonstration towards the robot first, so
        # that the yaw perturbations below turn the grasp about the object's axis from there. So
        # is a grasp's of any object: it closes on the body, a solid of revolution for every object
        # of the catalogue (the demonstrated object's yaw says nothing about this one's), from any
        # side where the hand clears a handle, which the last inch checks against the mesh; and a
        # pour's, over a round opening.
        turnable = self.target is not None and (symmetric or self.grasp or self.face_base)
        if turnable:
            if self.grasp or self.face_base:
                T_base = facing_base(T_base_obj, T_obj_ee)
            else:
                T_base = facing_yaw(T_base_obj, T_obj_ee, T_current)
        else:
            T_base = T_base_obj
        sides = []
        if self.grasp and self.target is not None:
            # Between walls (a compartment's dividers) the straight entry runs along them.
            turn = self._entry_turn(T_base @ T_obj_ee[-1])
            if turn:
                sides.append((T_base @ geo.transform(geo.rot_z(turn)), self.schedule.offsets(), True))
        # Every perturbation about that, then (a grasp) the same grasp from other sides,
        # unperturbed: a neighbour may stand in the way of the first.
        sides.append((T_base, self.schedule.offsets() if not sides else [(0.0, 0.0, 0.0, 0.0)], not sides))
        if ((self.grasp or self.face_base) and turnable) or self.free_yaw:
            sides += [(T_base @ geo.transform(geo.rot_z(turn)), [(0.0, 0.0, 0.0, float(turn))], False)
                      for turn in GRASP_TURNS]
        tries = []
        for T_side, offsets, perturb in sides:
            if self.grasp and self.target is not None:
                T_side = self._centred(T_side, T_obj_ee[-1])
            tries += [(T_side @ geo.transform(geo.rot_z(o[3]), o[:3]) if perturb else T_side, o) for o in offsets]
        # The global stage avoids the target too, as a mesh at its estimated pose (a grasp's map
        # has the target's own points removed).
        checker = self.checker if self.target is None else MotionChecker(
            self.robot, self.cmap, self.width, self.held, target=(self.target, T_base_obj), carry_tilt=self.carry_tilt)
        target = None if self.target is None else (self.target, T_base_obj)
        transit = None if self.transit_held is None else MotionChecker(self.robot, self.cmap, self.width,
                                                                       self.transit_held, target=target,
                                                                       carry_tilt=self.carry_tilt)
        clear_now = transit is not None and transit.valid(q_current)
        for T_obj, offset in tries:
            cancel.check(self.cancel, "last-inch planning")
            if self.face_base or not self.align:  # used as demonstrated about the target, not aligned
                waypoints = np.einsum("ij,njk->nik", T_obj, T_obj_ee)
            else:
                waypoints = retarget(T_obj, T_obj_ee, T_current, about_vertical=self.held is not None)
            if self.grasp:
                waypoints = straighten(waypoints, self.straight, self.straight_gap)
            try:
                q_start = self.ik.solve(waypoints[0], q_current, accept=checker.valid, cancel=self.cancel)
            except IKError as exc:
                attempts.append(Attempt(offset, "ik", str(exc)))
                continue
            path = None
            if clear_now and transit.valid(q_start):  # with the margin where it finds a way, else exactly
                path = plan_joint_path(transit, q_current, q_start, self.global_config, cancel=self.cancel)
                seconds += path.seconds
            if path is None or not path.ok:
                path = plan_joint_path(checker, q_current, q_start, self.global_config, cancel=self.cancel)
                seconds += path.seconds
            if not path.ok:
                attempts.append(Attempt(offset, "global", path.reason))
                continue
            approach = time_parameterize(path.path, self.robot.velocity_limits)
            problems = validate(approach, checker, q_current)
            if problems:
                attempts.append(Attempt(offset, "validate approach", "; ".join(p.detail for p in problems),
                                        _collision(problems)))
                continue
            tracked = self.tracker.track(waypoints, q_start, self.width, cancel=self.cancel)
            if not tracked.ok:
                attempts.append(Attempt(offset, "tracking", tracked.reason))
                continue
            follow = time_parameterize(simplify_path(np.vstack([q_start, tracked.positions]), FOLLOW_SIMPLIFY),
                                       self.robot.velocity_limits, velocity_fraction=0.5)
            follow_checker = MotionChecker(self.robot, self._follow_map, self.width, self.held,
                                           target=(self.target, T_base_obj) if self.target else None)
            problems = validate(follow, follow_checker, q_start)
            if problems:
                attempts.append(Attempt(offset, "validate follow", "; ".join(p.detail for p in problems),
                                        _collision(problems)))
                continue
            attempts.append(Attempt(offset, "ok", ""))
            return MotionPlan(True, approach, follow, waypoints, tracked, tuple(attempts), seconds)
        return MotionPlan(False, attempts=tuple(attempts), plan_seconds=seconds)
