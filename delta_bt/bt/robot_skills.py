"""The robot's skills behind the tree's ``skill`` leaves: perception, retargeting and motion.

One :class:`RobotSkills` holds what the robot knows (the environment's fixtures and locations,
the saved object poses, the point cloud seen so far, what it holds) and turns each ground action
into work for a :class:`delta_bt.bt.behaviours.Skill` leaf:

* ``face(l)``: move the camera to a view of ``l`` (OMPL, validated);
* ``lookforat(l)``: add the view's point cloud to the collision map;
* ``lookfor(o)``: LookFor (depth -> segmentation -> 6D pose); saves the pose, adds the cloud;
* ``pick(o)``: the pick demonstration retargeted to the estimated pose (last-inch planner), grasp, lift;
* ``place(o, l)`` / ``placeback(o)`` / ``placeinfront(o, r)``: the place demonstration's object
  motion retargeted to the target pose with the robot's actual grasp, release, retreat;
* ``pour(s, d)``: the pour demonstration's object motion relative to the container;
* ``initpose()``: back to the home configuration.

The skills with an object in the gripper (place, place back, place in front, pour) are in
:mod:`delta_bt.bt.carry_skills`.

Every trajectory is validated before it is sent to the robot (:mod:`delta_bt.motion.validate`).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from delta_bt import geometry as geo
from delta_bt.bt.carry_skills import CarrySkills
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.ik import IKError, ToolIK
from delta_bt.motion.last_inch import LastInchPlanner, PerturbationSchedule
from delta_bt.motion.paths import tool_line
from delta_bt.motion.timing import time_parameterize
from delta_bt.motion.validate import validate
from delta_bt.perception.depth import make_depth_estimator
from delta_bt.perception.lookfor import look_for
from delta_bt.perception.pose import make_pose_estimator
from delta_bt.perception.segmentation import OracleSegmenter
from delta_bt.skills.trajectory_db import TrajectoryDB
from delta_bt.types import GroundAction
from delta_bt.world.collision_map import build_map, remove_cylinder
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot
from delta_bt.world.robot_state import HOME
from delta_bt.world.scene import Fixture, Scene

#: Views: the camera looks at a location from this far back (m, horizontally towards the robot) and up.
VIEW_BACK, VIEW_UP = 0.3, 0.3
#: Opening beyond the object's diameter when approaching a grasp (m): 4 mm each side, twice the
#: last-inch tracking tolerance (2 mm) and ten times the median pose error. The 10 mm fingers must
#: also fit between the object and a tight shelf's divider (12.5-19.5 mm).
GRASP_CLEARANCE = 0.008
#: Straight tool motions tried in turn, (back along the tool axis, up) in m, the first free one is
#: made (:meth:`RobotSkills._move_away`): the lift after a grasp (as high as a shelf board above
#: allows), then back out of a compartment when there is room.
LIFTS = ((0.0, 0.05), (0.0, 0.03), (0.0, 0.015))
PICK_RETREATS = ((0.12, 0.0), (0.06, 0.0))
#: Points within this distance (m) of the tool or the wrist are the robot's own gripper.
SELF_RADIUS = 0.09
#: Cloud points within this distance (m) of a known fixture belong to it (3 sigma of the depth noise).
FIXTURE_TOLERANCE = 0.012


@dataclass
class Memory:
    """What the robot has seen: saved object poses, the accumulated point cloud, its grasp."""

    poses: dict[str, np.ndarray] = field(default_factory=dict)
    cloud: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    held: str | None = None
    T_tool_held: np.ndarray | None = None
    picked_from: dict[str, np.ndarray] = field(default_factory=dict)


class RobotSkills(CarrySkills):
    """Skills on a robot and camera (here the simulator's), for a scene's environment.

    Args:
        sim: the robot and camera (a :class:`delta_bt.sim.simulator.KinematicSimulator`).
        camera: its camera (a :class:`delta_bt.sim.renderer.SimCamera`; its ground truth feeds the
            simulation-only perception stages of the default simulated stack).
        scene: the environment (fixtures and locations are known; object poses are not used).
        models: object name -> mesh model (from the mesh database, by mesh selection).
    """

    def __init__(self, sim, camera, scene: Scene, models: dict[str, ObjectModel], db: TrajectoryDB | None = None,
                 depth: str = "sim_learned_stereo", pose: str = "default", collision_checking: bool = True) -> None:
        self.sim, self.camera, self.scene, self.models = sim, camera, scene, models
        self.robot: Robot = sim.robot
        self.ik = ToolIK(self.robot)
        self.db = db if db is not None else TrajectoryDB.load()
        self.depth = make_depth_estimator(depth)
        self.pose = make_pose_estimator(pose)
        self.segmenter = OracleSegmenter(list(sim.objects))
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

    # -- helpers -------------------------------------------------------------------------------
    def _map(self, without: str | None = None):
        """The collision map: the known fixtures, each object the robot has located as its hull (a
        cylinder of its widest radius, where 2 cm voxels would close the gaps between bottles) and
        voxels of the other points seen. ``without`` (a grasp's target, a pour's container) is left
        out altogether: the planners check it as its mesh."""
        fixtures = list(self.scene.fixtures.values())
        cloud = self._unknown(self.memory.cloud) if self.collision_checking else np.zeros((0, 3))
        for name, T in self.memory.poses.items() if self.collision_checking else ():
            model = self.models[name]
            apart = name in (without, self.memory.held)  # not an obstacle here
            cloud = remove_cylinder(cloud, T[:2, 3], model.footprint_radius + (0.015 if apart else FIXTURE_TOLERANCE),
                                    (T[2, 3] - 0.01, T[2, 3] + model.height + 0.02))
            if not apart:
                fixtures.append(Fixture(f"object/{name}", "cylinder", (model.footprint_radius, model.height),
                                        T @ geo.transform(t=[0.0, 0.0, model.height / 2]), (0.6, 0.6, 0.9, 0.5),
                                        False))
        self.last_map = build_map(cloud, 0.02, tuple(fixtures))
        return self.last_map

    def _unknown(self, cloud: np.ndarray) -> np.ndarray:
        """The points not on a known fixture (those are in the map exactly, as primitives)."""
        keep = np.ones(len(cloud), dtype=bool)
        for f in self.scene.fixtures.values():
            local = geo.apply(geo.invert(f.T_world_fixture), cloud)
            if f.kind == "box":
                outside = np.maximum(np.abs(local) - np.asarray(f.dims) / 2, 0.0)
                distance = np.linalg.norm(outside, axis=1)
            else:
                radial = np.maximum(np.hypot(local[:, 0], local[:, 1]) - f.dims[0], 0.0)
                distance = np.hypot(radial, np.maximum(np.abs(local[:, 2]) - f.dims[1] / 2, 0.0))
            keep &= distance > FIXTURE_TOLERANCE
        return cloud[keep]

    def _held(self):
        if self.memory.held is None:
            return None
        return (self.models[self.memory.held], self.memory.T_tool_held)

    def _run(self, trajectory, checker, what: str) -> tuple[bool, str]:
        self.last_trajectory = trajectory
        problems = validate(trajectory, checker, self.sim.joint_positions())
        if problems:
            return False, f"{what}: not executed, invalid: {problems[0].detail}"
        result = self.sim.execute(trajectory)
        return (True, "") if result.completed else (False, f"{what}: {result.reason}")

    def _move_to(self, T_tool: np.ndarray, what: str, without: str | None = None) -> tuple[bool, str]:
        q = self.sim.joint_positions()
        checker = MotionChecker(self.robot, self._map(without), self.sim.gripper_width(), self._held())
        try:
            goal = self.ik.solve(T_tool, q, accept=checker.valid)
        except IKError as exc:
            return False, f"{what}: {exc}"
        path = plan_joint_path(checker, q, goal, GlobalPlannerConfig(time_budget_s=2.0))
        if not path.ok:
            return False, f"{what}: {path.reason}"
        return self._run(time_parameterize(path.path, self.robot.velocity_limits), checker, what)

    def _view_pose(self, location: str) -> np.ndarray:
        loc = self.scene.locations[location]
        target = np.array([loc.center[0], loc.center[1], loc.surface_z + 0.08])
        toward = target[:2] / max(np.linalg.norm(target[:2]), 1e-9)
        eye = target - np.array([*toward * VIEW_BACK, -VIEW_UP])
        R = geo.look_at(eye, target)[:3, :3]
        # camera's optical frame -> tool frame (the camera looks along the tool's z)
        T_tool_cam = geo.invert(self.robot.tool_pose(np.zeros(self.robot.dof))) @ self.robot.link_poses(
            np.zeros(self.robot.dof))[self.robot.camera.left_frame]
        return geo.transform(R, eye) @ geo.invert(T_tool_cam)

    def _not_self(self, cloud: np.ndarray) -> np.ndarray:
        """The view's points without the robot's own gripper and the object it holds (the wrist
        camera sees both)."""
        T_tool = self.sim.tool_pose()
        keep = np.linalg.norm(cloud - T_tool[:3, 3], axis=1) > SELF_RADIUS
        keep &= np.linalg.norm(cloud - (T_tool @ [0.0, 0.0, -0.1, 1.0])[:3], axis=1) > SELF_RADIUS
        if self.memory.held is not None:
            model = self.models[self.memory.held]
            local = geo.apply(geo.invert(T_tool @ self.memory.T_tool_held), cloud)
            inside = (np.hypot(local[:, 0], local[:, 1]) < model.footprint_radius + 0.02) & (
                local[:, 2] > -0.02) & (local[:, 2] < model.height + 0.02)
            keep &= ~inside
        return cloud[keep]

    def _add_view(self, cloud: np.ndarray) -> None:
        self.memory.cloud = np.vstack([self.memory.cloud, self._not_self(cloud)])

    def _look(self):
        frame = self.camera.capture()
        truth = self.camera.last_left
        depth = self.depth.estimate(frame, truth.transparent, truth)
        from delta_bt.perception.cloud import depth_to_points

        self._add_view(depth_to_points(depth, frame.K, frame.T_base_left, stride=2))

    # -- skills --------------------------------------------------------------------------------
    def work(self, action: GroundAction):
        """The work function of ``action``'s skill leaf."""
        def run(cancelled: threading.Event, attempt: int) -> tuple[bool, str]:
            with self.lock:
                ok, reason = getattr(self, f"_{action.name}")(action, attempt)
            self.log.append(f"{action}: {'ok' if ok else reason}")
            return ok, reason
        return run

    def _face(self, action, attempt):
        location = action.args[0]
        if location == HOME:
            return self._initpose(action, attempt)
        return self._move_to(self._view_pose(location), f"face {location}")

    def _initpose(self, action, attempt):
        checker = MotionChecker(self.robot, self._map(), self.sim.gripper_width(), self._held())
        path = plan_joint_path(checker, self.sim.joint_positions(), self.robot.named("home"),
                               GlobalPlannerConfig(time_budget_s=2.0))
        if not path.ok:
            return False, f"initpose: {path.reason}"
        return self._run(time_parameterize(path.path, self.robot.velocity_limits), checker, "initpose")

    def _view(self, location: str) -> tuple[bool, str]:
        """Bring the camera back to its view of ``location`` if manipulation moved it away
        (eye in hand: the planner's ``facing`` holds, the camera's pose may not)."""
        T = self._view_pose(location)
        d, a = geo.pose_distance(self.sim.tool_pose(), T)
        if d < 0.02 and a < np.radians(5.0):
            return True, ""
        return self._move_to(T, f"view {location}")

    def _lookforat(self, action, attempt):
        ok, why = self._view(action.args[0])
        if not ok:
            return False, why
        self._look()
        return True, ""

    def _lookfor(self, action, attempt):
        name = action.args[0]
        ok, why = self._view(action.args[1])
        if not ok:
            return False, why
        result = look_for(self.camera, name, self.models[name], self.depth, self.segmenter, self.pose,
                          lambda: self.camera.last_left)
        self._add_view(result.cloud)
        if not result.found:
            return False, f"lookfor {name}: {result.reason}"
        self.memory.poses[name] = result.pose
        return True, ""

    def _schedule(self, attempt: int) -> PerturbationSchedule:
        return PerturbationSchedule() if attempt == 0 else PerturbationSchedule(
            translations=(0.005 * (attempt + 1),), rotations=(np.radians(3.0 * (attempt + 1)),))

    def _pick(self, action, attempt):
        name = action.args[0]
        model, T_obj = self.models[name], self.memory.poses[name]
        width = min(self.robot.config.gripper.max_width, 2 * model.footprint_radius + GRASP_CLEARANCE)
        if self.sim.open_gripper(width).reason:
            return False, "pick: cannot open the gripper"
        planner = LastInchPlanner(self.robot, self._map(without=name), width, follow_map=self._map(without=name),
                                  target=model, schedule=self._schedule(attempt), grasp=True)
        demo = self._grasp_at_band(self.db.get("pick"), model)
        plan = planner.plan(self.sim.joint_positions(), T_obj, demo)
        self.last_waypoints = (T_obj @ demo, plan.waypoints)
        if not plan.ok:
            return False, f"pick {name}: {plan.reason[:300]}"
        for trajectory, checker_map, what in ((plan.approach, self._map(without=name), "approach"),
                                              (plan.follow, self._map(without=name), "last inch")):
            checker = MotionChecker(self.robot, checker_map, width, target=(model, T_obj))
            ok, why = self._run(trajectory, checker, f"pick {name}: {what}")
            if not ok:
                return False, why
        grasp = self.sim.close_gripper()
        if grasp.held_object != name:
            return False, f"pick {name}: grasp failed: {grasp.reason}"
        self.memory.held = name
        self.memory.T_tool_held = geo.invert(self.sim.tool_pose()) @ T_obj
        self.memory.picked_from[name] = T_obj.copy()
        checker = MotionChecker(self.robot, self._map(without=name), self.sim.gripper_width(), self._held())
        ok, why = self._move_away(LIFTS, checker, f"pick {name}: lift")
        if ok:  # out the way the fingers came in, when the space behind allows (a shelf compartment)
            self._move_away(PICK_RETREATS, checker, f"pick {name}: retreat")
        # The object has left its place: forget its points in the map.
        self.memory.cloud = remove_cylinder(self.memory.cloud, T_obj[:2, 3], model.footprint_radius + 0.015,
                                            (T_obj[2, 3] - 0.01, T_obj[2, 3] + model.height + 0.02))
        return ok, why

    @staticmethod
    def _grasp_at_band(entry, model: ObjectModel) -> np.ndarray:
        """The pick demonstration shifted along the object's axis so that its grasp lands in the middle
        of this object's grasp band (the demonstrated object's grasp height does not transfer), and
        for a symmetric object sideways and in roll so that the fingers close level about the axis:
        the parsed grasp's sideways offset (a few mm) and roll (a degree or two) are demonstration
        error, and the fingers have only millimetres to spare in a tight shelf."""
        T = entry.T_ref_ee.copy()
        lo, hi = model.spec.grasp_band
        T[:, 2, 3] += (lo + hi) / 2 - T[-1, 2, 3]
        if model.rotationally_symmetric:
            approach = T[-1, :2, 2] / max(np.linalg.norm(T[-1, :2, 2]), 1e-9)
            offset = T[-1, :2, 3]
            T[:, :2, 3] -= offset - approach * float(offset @ approach)
            # Level the closing axis (the tool's y) too: a parsed roll of a degree or two tilts the
            # fingers across the whole height of a bottle.
            z = T[-1, :3, 2]
            y = np.cross([0.0, 0.0, 1.0], z)
            if np.linalg.norm(y) > 1e-6:
                y = y / np.linalg.norm(y) * np.sign(float(y @ T[-1, :3, 1]) or 1.0)
                R_level = np.column_stack([np.cross(y, z), y, z])
                T[:, :3, :3] = T[:, :3, :3] @ (T[-1, :3, :3].T @ R_level)
        return T

    def _move_away(self, moves, checker: MotionChecker, what: str) -> tuple[bool, str]:
        """The first free straight tool motion of ``moves``, (back along the tool axis, up) in m."""
        q, T_tool = self.sim.joint_positions(), self.sim.tool_pose()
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
        return False, f"{what}: no free motion: {'; '.join(reasons)[:300]}"
