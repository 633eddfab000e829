"""The robot's skills behind the tree's ``skill`` leaves: perception, retargeting and motion.

One :class:`RobotSkills` holds what the robot knows (the environment's fixtures and locations,
the saved object poses, the point cloud seen so far, what it holds) and turns each ground action
into work for a :class:`delta_bt.bt.behaviours.Skill` leaf:

* ``face(l)``: move the camera to a view of ``l`` (OMPL, validated);
* ``lookforat(l)``: add the view's point cloud to the collision map;
* ``lookfor(o)``: LookFor (depth -> segmentation -> 6D pose); saves the pose, adds the cloud;
* ``pick(o)``: the pick demonstration retargeted to the estimated pose (last-inch planner), grasp, lift;
* ``place(o, l)`` / ``placeback(o)`` / ``placeinfront(o, r)`` / ``placebetween(o, a, b)``: the place
  demonstration's object motion retargeted to the target pose with the robot's actual grasp,
  release, retreat;
* ``pour(s, d)``: the pour demonstration's object motion relative to the container;
* ``initpose()``: back to the home configuration (holding a container: to the home pose's place,
  the container upright, :func:`delta_bt.skills.carrying.upright_tool`).

The pick is in :mod:`delta_bt.bt.pick_skill`; the skills with an object in the gripper (place,
place back, place in front, place between, pour) in :mod:`delta_bt.bt.carry_skills`; looking for
an object (LookFor, glimpses, second views) in :mod:`delta_bt.bt.looking`; what the robot sees
and keeps of its views (the collision map, its own pixels and points) in
:mod:`delta_bt.bt.robot_view`; moving a neighbour out of a grasp's way in
:mod:`delta_bt.bt.making_room`. Their motions are shaped by the pure policies of
:mod:`delta_bt.skills` (grasping, shaping, placing, clearing) before the last-inch planner plans them.

Every trajectory is validated before it is sent to the robot (:mod:`delta_bt.motion.validate`).
"""

from __future__ import annotations

import threading

import numpy as np

from delta_bt import geometry as geo
from delta_bt.bt.carry_skills import TRANSIT_MARGIN, CarrySkills
from delta_bt.bt.looking import Looking
from delta_bt.bt.making_room import MakingRoom
from delta_bt.bt.memory import Memory
from delta_bt.bt.perception_stack import PerceptionStack
from delta_bt.bt.pick_skill import LIFTS, PICK_RETREATS, PickSkill
from delta_bt.bt.robot_view import RobotView
from delta_bt.bt.skill_table import SKILLS
from delta_bt.cancel import CancelToken
from delta_bt.errors import CancelledError
from delta_bt.motion.checker import MotionChecker, StateChecks
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.ik import IKError, ToolIK
from delta_bt.motion.margins import transit_checker
from delta_bt.motion.paths import tool_line
from delta_bt.motion.timing import time_parameterize
from delta_bt.motion.validate import validate
from delta_bt.skills.carrying import carry_tilt, upright_tool
from delta_bt.skills.mesh_db import padded
from delta_bt.skills.shaping import PerturbationSchedule
from delta_bt.skills.trajectory_db import TrajectoryDB
from delta_bt.types import GroundAction
from delta_bt.world.guarded_arm import GuardedArm
from delta_bt.world.interfaces import World
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot
from delta_bt.world.robot_state import HOME
from delta_bt.world.scene import Environment


class RobotSkills(RobotView, Looking, PickSkill, CarrySkills, MakingRoom):
    """Skills on a world's robot and camera, for a scene's environment.

    Args:
        world: the arm, gripper and camera (:mod:`delta_bt.world.interfaces`): all the skills see
            of the world, real or simulated.
        environment: the known fixtures, locations and object names (never an object's pose).
        perception: the depth estimator, segmenter, pose estimator and the object models chosen
            from the mesh database (:mod:`delta_bt.bt.perception_stack`).
    """

    def __init__(self, world: World, environment: Environment, perception: PerceptionStack,
                 db: TrajectoryDB | None = None, collision_checking: bool = True) -> None:
        self.arm, self.camera, self.env = GuardedArm(world.robot), world.camera, environment
        #: The running skill's cancel token (None between skills): the planners and trackers check it.
        self.cancel: CancelToken | None = None
        self.perception = perception
        self.models: dict[str, ObjectModel] = perception.models
        self.robot = Robot(environment.robot_dir)
        self.ik = ToolIK(self.robot)
        self.db = db if db is not None else TrajectoryDB.load()
        self.depth, self.pose, self.segmenter = perception.depth, perception.pose, perception.segmenter
        #: Without collision checking (the YODO baseline's adaptation) the motion planners see only the
        #: known fixtures, never the perceived point cloud.
        self.collision_checking = collision_checking
        self.memory = Memory()
        self.lock = threading.Lock()
        self.log: list[str] = []
        #: The latest motion, for viewers and logs (read-only to them): the collision map built last,
        #: (demonstrated, retargeted) tool waypoints (N, 4, 4; base frame, m) of the last skill
        #: motion planned (retargeted is None when planning failed), the last trajectory executed.
        self.last_map = None
        self.last_waypoints: tuple[np.ndarray, np.ndarray | None] | None = None
        self.last_trajectory = None
        #: The contact that failed the last motion: {"point", "bodies", "q", "width"} (JSON-ready), or None.
        self.last_contact: dict | None = None

    # -- helpers -------------------------------------------------------------------------------
    def _tool_pose(self) -> np.ndarray:
        """``T_base_tool`` now, from the arm's joint positions and the robot model."""
        return self.robot.tool_pose(self.arm.joint_positions())

    def _held(self, margin: float = 0.0):
        """The held object's model (grown by ``margin``, m) and its pose in the tool frame; None."""
        if self.memory.held is None:
            return None
        model = self.models[self.memory.held]
        return (padded(model, margin) if margin > 0 else model, self.memory.T_tool_held)

    def _carry_tilt(self) -> float | None:
        """How far (rad) a motion between skills may tilt what the gripper holds
        (:func:`delta_bt.skills.carrying.carry_tilt`: a container may hold liquid)."""
        if self.memory.held is None:
            return None
        T = self._tool_pose() @ self.memory.T_tool_held
        return carry_tilt(self.models[self.memory.held], geo.tilt_angle(T[:3, :3]))

    def _run(self, trajectory, checker, what: str) -> tuple[bool, str]:
        self.last_trajectory = trajectory
        problems = validate(trajectory, checker, self.arm.joint_positions())
        if problems:
            self._note_contact(problems)
            return False, f"{what}: not executed, invalid: {problems[0].detail}"
        result = self.arm.execute(trajectory)
        if result.contact is not None:  # the arm's own collision detection stopped it there
            self._remember_contact(result.contact, self.arm.joint_positions())
        return (True, "") if result.completed else (False, f"{what}: {result.reason}")

    def _note_contact(self, violations) -> None:
        """Keep the last collision among a validation's ``violations`` (or a plan's ``collisions``)."""
        violations = [v for v in violations if v.kind == "collision"]
        if violations and violations[-1].contact is not None:
            self._remember_contact(violations[-1].contact, violations[-1].q)

    def _remember_contact(self, contact, q) -> None:
        self.last_contact = {"point": [round(float(v), 4) for v in contact.point], "bodies": [contact.body_a,
                             contact.body_b], "q": None if q is None else [round(float(v), 5) for v in q],
                             "width": round(float(self.arm.gripper_width()), 5)}

    def _checkers(self, without: str | None = None) -> tuple[MotionChecker, ...]:
        """The checkers a move between views plans with, in turn: with an object in the gripper,
        first one that keeps it :data:`TRANSIT_MARGIN` clear of everything, then the exact one (the
        start or the goal may lie closer: just after a lift, a view under a board)."""
        cmap, width = self._map(without), self.arm.gripper_width()
        tilt = self._carry_tilt()
        exact = MotionChecker(self.robot, cmap, width, self._held(), carry_tilt=tilt)
        if self.memory.held is None:
            return (exact,)
        return MotionChecker(self.robot, cmap, width, self._held(TRANSIT_MARGIN), carry_tilt=tilt), exact

    def _keep(self, without: str | None, ends, checkers: tuple[MotionChecker, ...]) -> StateChecks | None:
        """Holding an object, the check that keeps it :data:`TRANSIT_MARGIN` clear of everything
        but what one of ``ends`` lies nearer (:func:`delta_bt.motion.margins.transit_checker`;
        ``checkers``: :meth:`_checkers`' for the same map, whose first is the margin's against all)."""
        if self.memory.held is None:
            return None
        return transit_checker(self.robot, self._map(without), self.arm.gripper_width(), self._held(),
                               self._held(TRANSIT_MARGIN), ends, carry_tilt=self._carry_tilt(), plain=checkers[0])

    def _move_to(self, T_tool: np.ndarray, what: str, without: str | None = None,
                 seed: np.ndarray | None = None) -> tuple[bool, str]:
        """Plan to the tool pose ``T_tool`` and move there (validated with the exact checker); the
        goal configuration is the IK solution nearest ``seed`` (default: the current one)."""
        q = self.arm.joint_positions()
        checkers = self._checkers(without)
        touched = self._touching(checkers[-1], q)
        if touched is not None:  # by the map, the hand stands in it: its estimate moved since the hand came
            ok, why = self._back_off(touched, f"{what}: back away from '{touched}'")
            if not ok:
                return False, why
            q, checkers = self.arm.joint_positions(), self._checkers(without)
        why = ""
        for checker in checkers:
            try:
                goal = self.ik.solve(T_tool, q if seed is None else seed, accept=checker.valid, cancel=self.cancel)
            except IKError as exc:
                why = str(exc)
                continue
            keep = self._keep(without, (q, goal), checkers) if checker is checkers[-1] else None
            path = plan_joint_path(checker, q, goal, GlobalPlannerConfig(time_budget_s=2.0), cancel=self.cancel,
                                   keep=keep)
            if path.ok:
                return self._run(time_parameterize(path.path, self.robot.velocity_limits), checkers[-1], what)
            why = path.reason
        return False, f"{what}: {why}"

    def _touching(self, checker: MotionChecker, q: np.ndarray) -> str | None:
        """The located object that the arm at ``q`` touches by ``checker``'s map (its hull at its
        believed pose), or None: no plan starts from inside an obstacle."""
        contacts = checker.contacts(q) if self.robot.within_limits(q) else []
        bodies = [b for c in contacts for b in (c.body_a, c.body_b) if b.startswith("object/")]
        return bodies[0].split("/")[1] if bodies else None

    def _back_off(self, name: str, what: str) -> tuple[bool, str]:
        """Back the hand out of where the map has ``name`` the way the fingers came in, or up
        (:data:`delta_bt.bt.pick_skill.PICK_RETREATS`, then :data:`delta_bt.bt.pick_skill.LIFTS`),
        ``name`` left out of the check: after a grasp that failed, or a look that placed the object
        again nearer the hand, the hand is where it was, only the estimate moved."""
        checker = MotionChecker(self.robot, self._map(without=name), self.arm.gripper_width(), self._held(),
                                carry_tilt=self._carry_tilt())
        return self._move_away(PICK_RETREATS + LIFTS, checker, what)

    # -- skills --------------------------------------------------------------------------------
    def work(self, action: GroundAction):
        """The work function of ``action``'s skill leaf."""
        def run(cancelled: CancelToken, attempt: int) -> tuple[bool, str]:
            with self.lock:
                # Cancelling stops the arm at once, wherever the skill is (a running execute returns),
                # and every later command of this work is refused.
                unbind = self.arm.bind(cancelled)
                self.cancel = cancelled
                try:
                    cancelled.check(str(action))
                    ok, reason = getattr(self, SKILLS[action.name][0])(action, attempt)
                except CancelledError as exc:
                    ok, reason = False, str(exc)
                finally:
                    unbind()
                    self.cancel = None
            if cancelled.is_set():
                ok, reason = False, f"{action}: cancelled ({reason or 'finished as it was halted'})"
            self.log.append(f"{action}: {'ok' if ok else reason}")
            return ok, reason
        return run

    def _face(self, action, attempt):
        location = action.args[0]
        if location == HOME:
            return self._initpose(action, attempt)
        return self._move_to(self._view_pose(location), f"face {location}")

    def _initpose(self, action, attempt):
        if self._carry_tilt() is not None:
            # The home pose's tool points down: it would hold a container on its side. Holding one,
            # the arm goes to the home pose's place with the container upright.
            # (the arm's posture near the home configuration's, from which the skills start)
            q_home = self.robot.named("home")
            return self._move_to(upright_tool(self.robot.tool_pose(q_home), self.memory.T_tool_held), "initpose",
                                 seed=q_home)
        checkers = self._checkers()
        q, q_home = self.arm.joint_positions(), self.robot.named("home")
        for checker in checkers:
            keep = self._keep(None, (q, q_home), checkers) if checker is checkers[-1] else None
            path = plan_joint_path(checker, q, q_home, GlobalPlannerConfig(time_budget_s=2.0), cancel=self.cancel,
                                   keep=keep)
            if path.ok:
                break
        checker = checkers[-1]
        if not path.ok:
            return False, f"initpose: {path.reason}"
        return self._run(time_parameterize(path.path, self.robot.velocity_limits), checker, "initpose")

    def _lookforat(self, action, attempt):
        ok, why = self._view(action.args[0])
        if not ok:
            return False, why
        self._look()
        return True, ""

    def _schedule(self, attempt: int) -> PerturbationSchedule:
        return PerturbationSchedule.for_attempt(attempt)

    def _move_away(self, moves, checker: MotionChecker, what: str) -> tuple[bool, str]:
        """The first free straight tool motion of ``moves``, (back along the tool axis, up) in m."""
        q, T_tool = self.arm.joint_positions(), self._tool_pose()
        reasons = []
        for back, up in moves:
            T_away = geo.transform(t=[0.0, 0.0, up]) @ T_tool @ geo.transform(t=[0.0, 0.0, -back])
            try:
                line = tool_line(self.ik, q, T_away)
            except IKError as exc:
                reasons.append(str(exc))
                continue
            problems = validate(line, checker, q)
            if not problems:
                return self._run(line, checker, what)
            reasons.append(problems[0].detail)
        return False, f"{what}: no free motion: {'; '.join(dict.fromkeys(reasons))}"
