"""Kinematic simulation of the arm, gripper and objects of a scene (SIMULATION, not physics).

The robot moves exactly as commanded; objects move only when held, released, poured from or
knocked over, following the rules of :mod:`delta_bt.sim.rules`. Executing a trajectory checks
joint position and velocity limits up front and collisions at every interpolated state (no joint
moving more than ``execution.max_step_rad`` between checks); a collision stops the arm at the
last collision-free state, is recorded, and an object hit is knocked over and stays so.
"""

from __future__ import annotations

import copy
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from delta_bt import geometry as geo
from delta_bt.errors import SimulationError, UnknownNameError
from delta_bt.sim import rules
from delta_bt.types import Contact, ExecutionResult, GripperResult, JointTrajectory
from delta_bt.world.collision import CollisionWorld
from delta_bt.world.interfaces import RobotInterface
from delta_bt.world.robot_config import Robot
from delta_bt.world.scene import PlacedObject, Scene

#: Interpolated states whose link poses are computed together (one batch of forward kinematics).
POSE_CHUNK = 64


@dataclass(frozen=True)
class SimEvent:
    """Something that happened in the simulation at ``time`` (s): ``kind`` is one of collision,
    knocked_over, grasp, grasp_failed, placed, toppled, pour, spill, stopped."""

    time: float
    kind: str
    detail: str


@dataclass
class SimState:
    """Everything that changes during a simulation; :meth:`KinematicSimulator.snapshot` copies it."""

    q: np.ndarray
    width: float
    objects: dict[str, PlacedObject]
    held: str | None = None
    T_tool_held: np.ndarray | None = None
    time: float = 0.0
    spilled_ml: float = 0.0
    events: list[SimEvent] = field(default_factory=list)


class KinematicSimulator(RobotInterface):
    """The simulated robot in a scene.

    Args:
        scene: the resolved scene (its objects are copied; the scene is never modified).
        robot: the robot (default: the scene's robot).
        sim_config: rule tolerances (default ``config/sim.yaml``).
        start: named start configuration of the arm.
    """

    def __init__(self, scene: Scene, robot: Robot | None = None, sim_config: rules.SimConfig | None = None,
                 start: str = "home") -> None:
        self.scene = scene
        self.robot = robot if robot is not None else Robot(scene.robot_dir)
        self.config = sim_config if sim_config is not None else rules.load_sim_config()
        objects = scene.copy_objects()
        self.collision = CollisionWorld(self.robot, scene.fixtures, {n: o.model for n, o in objects.items()})
        self.state = SimState(self.robot.named(start), self.robot.config.gripper.max_width, objects)
        self._poured: dict[str, float] = {}  # mL per receiver during the current execution
        self._lost = 0.0  # mL poured outside any opening during the current execution
        self._stop = threading.Event()  # set by stop(): the running execute() returns at its next state
        #: Real-time factor of execution (SIMULATION): 0 runs a trajectory as fast as it is computed,
        #: 1 at the trajectory's own speed (``delta-bt run --real-time``), so a stop lands mid-motion.
        self.pace = 0.0
        for name, obj in objects.items():
            self.collision.set_object_pose(name, obj.T_world_object)

    # -- observation ---------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        """Current arm joint positions (rad)."""
        return self.state.q.copy()

    def gripper_width(self) -> float:
        """Current finger opening (m)."""
        return self.state.width

    @property
    def held_object(self) -> str | None:
        """Name of the object in the gripper, if any."""
        return self.state.held

    @property
    def objects(self) -> dict[str, PlacedObject]:
        """The objects' current states (do not modify; use the robot commands)."""
        return self.state.objects

    @property
    def events(self) -> list[SimEvent]:
        """Everything that happened so far, in order."""
        return list(self.state.events)

    def object(self, name: str) -> PlacedObject:
        """Current state of object ``name``."""
        if name not in self.state.objects:
            raise UnknownNameError("object", name, list(self.state.objects))
        return self.state.objects[name]

    def tool_pose(self) -> np.ndarray:
        """``T_world_tool`` now."""
        return self.robot.tool_pose(self.state.q)

    def contacts(self, q: np.ndarray | None = None, width: float | None = None,
                 first_only: bool = True) -> list[Contact]:
        """Collisions of the robot (and held object) at ``q`` (rad) and ``width`` (m); default: now."""
        q = self.state.q if q is None else np.asarray(q, dtype=float)
        width = self.state.width if width is None else width
        return self.collision.robot_contacts(self.robot.link_poses(q, width), first_only)

    # -- state ---------------------------------------------------------------------------------
    def snapshot(self) -> SimState:
        """A deep copy of the simulation state, for :meth:`restore`."""
        return copy.deepcopy(self.state)

    def restore(self, snapshot: SimState) -> None:
        """Return to a state taken by :meth:`snapshot` (the snapshot stays reusable)."""
        self.collision.detach(np.eye(4))
        self.state = copy.deepcopy(snapshot)
        for name, obj in self.state.objects.items():
            self.collision.set_object_pose(name, obj.T_world_object)
        if self.state.held is not None:
            self.collision.attach(self.state.held, self.state.T_tool_held)

    def _event(self, kind: str, detail: str) -> None:
        self.state.events.append(SimEvent(round(self.state.time, 6), kind, detail))

    # -- arm -----------------------------------------------------------------------------------
    def execute(self, trajectory: JointTrajectory) -> ExecutionResult:
        """Run ``trajectory`` (linear interpolation between samples), stopping at a collision."""
        if trajectory.dof != self.robot.dof:
            raise SimulationError(f"trajectory has {trajectory.dof} joints, the arm has {self.robot.dof}")
        refusal = self._refusal(trajectory)
        if refusal:
            return ExecutionResult(False, refusal)
        limits = self.config.execution
        P, t = trajectory.positions, trajectory.times
        steps = np.maximum(1, np.ceil(np.abs(np.diff(P, axis=0)).max(axis=1) / limits.max_step_rad).astype(int))
        fractions = [np.arange(1, n + 1) / n for n in steps]
        Q = np.vstack([P[i] + f[:, None] * (P[i + 1] - P[i]) for i, f in enumerate(fractions)])
        times = np.concatenate([t[i] + f * (t[i + 1] - t[i]) for i, f in enumerate(fractions)])
        tool = self.robot.config.tool_frame
        start_time, started = self.state.time, time.perf_counter()
        self._poured, self._lost = {}, 0.0
        previous_t = t[0]
        try:
            for k in range(len(Q)):
                stopped = self._stop.is_set() or (self.pace > 0 and self._stop.wait(
                    max(0.0, started + float(times[k] - t[0]) / self.pace - time.perf_counter())))
                if stopped:
                    self._report_pours(self.state.held)
                    self._event("stopped", f"the arm was stopped at t = {previous_t - t[0]:.3f} s of the trajectory")
                    return ExecutionResult(False, "stopped", float(previous_t - t[0]))
                if k % POSE_CHUNK == 0:  # forward kinematics a chunk at a time: a stop never waits for all of it
                    poses = self.robot.link_poses_batch(Q[k:k + POSE_CHUNK], self.state.width)
                link_poses = {name: stack[k % POSE_CHUNK] for name, stack in poses.items()}
                contacts = self.collision.robot_contacts(link_poses)
                if contacts:
                    motion = link_poses[tool][:3, 3] - self.tool_pose()[:3, 3]  # the last state reached
                    self._report_pours(self.state.held)
                    self._on_collision(contacts[0], motion)
                    return ExecutionResult(False, f"collision between '{contacts[0].body_a}' and "
                                                  f"'{contacts[0].body_b}'", float(previous_t - t[0]), contacts[0])
                self._advance(Q[k], times[k], t[0], previous_t, start_time, link_poses[tool])
                previous_t = times[k]
        finally:
            self._stop.clear()
        self._report_pours(self.state.held)
        return ExecutionResult(True, "", trajectory.duration)

    def _advance(self, q: np.ndarray, t_k: float, t_0: float, previous_t: float, start_time: float,
                 T_tool: np.ndarray) -> None:
        """Move to the interpolated state ``q`` at trajectory time ``t_k`` (s), carrying (and pouring
        from) what is held."""
        dt = float(t_k - previous_t)
        self.state.q = q.copy()
        self.state.time = start_time + float(t_k - t_0)
        if self.state.held is not None:
            held = self.state.objects[self.state.held]
            held.T_world_object = T_tool @ self.state.T_tool_held
            self._pour(held, dt)

    def stop(self) -> None:
        """Stop the arm (from any thread): a running :meth:`execute` ends at the state it reached; a
        stop that comes while none runs ends the next one before it moves."""
        self._stop.set()

    def _refusal(self, trajectory: JointTrajectory) -> str:
        limits = self.config.execution
        P, t = trajectory.positions, trajectory.times
        deviation = float(np.abs(P[0] - self.state.q).max())
        if deviation > limits.start_tolerance:
            return (f"trajectory starts {deviation:.4f} rad from the current joint state "
                    f"(at most {limits.start_tolerance} rad)")
        names = self.robot.config.arm_joints
        for i, row in enumerate(P):
            if not self.robot.within_limits(row):
                j = int(np.argmax(np.maximum(self.robot.lower - row, row - self.robot.upper)))
                return (f"sample {i}: {names[j]} = {row[j]:.4f} rad is outside "
                        f"[{self.robot.lower[j]:.4f}, {self.robot.upper[j]:.4f}]")
        speed = np.abs(np.diff(P, axis=0)) / np.diff(t)[:, None]
        over = speed / self.robot.velocity_limits
        if over.max() > 1.0 + limits.velocity_tolerance:
            i, j = np.unravel_index(int(np.argmax(over)), over.shape)
            return (f"segment {i}: {names[j]} moves at {speed[i, j]:.3f} rad/s, above its "
                    f"{self.robot.velocity_limits[j]:.4f} rad/s limit")
        return ""

    def _on_collision(self, contact: Contact, motion: np.ndarray) -> None:
        self._event("collision", f"'{contact.body_a}' hit '{contact.body_b}' at "
                    f"({contact.point[0]:.3f}, {contact.point[1]:.3f}, {contact.point[2]:.3f})")
        for name in (contact.body_a, contact.body_b):
            obj = self.state.objects.get(name)
            if obj is None or name == self.state.held or not obj.upright:
                continue
            support = rules.support_below(obj.T_world_object[:2, 3], obj.T_world_object[2, 3] + 0.002,
                                          self.scene.fixtures, 0.0)
            surface = support.top_z if support is not None else self.config.place.floor_z
            self._topple(obj, rules.topple(obj, obj.T_world_object, motion, surface), "knocked_over",
                         f"'{name}' was knocked over")

    def _topple(self, obj: PlacedObject, T: np.ndarray, kind: str, detail: str) -> None:
        obj.T_world_object = T
        obj.upright = False
        obj.location = None
        self.collision.set_object_pose(obj.name, T)
        self._event(kind, detail)
        spilled = obj.liquid.take(obj.liquid.volume_ml)
        if spilled:
            self._spill(sum(spilled.values()), f"'{obj.name}' lost its liquid")

    def _spill(self, ml: float, detail: str) -> None:
        self.state.spilled_ml += ml
        self._event("spill", f"{ml:.2f} mL: {detail}")

    def _pour(self, source: PlacedObject, dt: float) -> float:
        rate = rules.flow_rate(source, source.T_world_object, self.config.pour)
        if rate <= 0.0 or dt <= 0.0:
            return 0.0
        taken = source.liquid.take(rate * dt)
        amount = sum(taken.values())
        spout = rules.spout_point(source, source.T_world_object)
        target_name = rules.receiver(spout, source.name, self.state.objects, self.config.pour)
        if target_name is None:
            self.state.spilled_ml += amount
            self._lost += amount
            return 0.0
        target = self.state.objects[target_name]
        room = max(0.0, target.model.capacity_ml - target.liquid.volume_ml)
        share = min(1.0, room / amount) if amount > 0 else 0.0
        target.liquid.add({c: v * share for c, v in taken.items()})
        if share < 1.0:
            self._spill(amount * (1.0 - share), f"'{target_name}' overflowed")
        self._poured[target_name] = self._poured.get(target_name, 0.0) + amount * share
        return amount * share

    def _report_pours(self, source: str | None) -> None:
        for target, ml in self._poured.items():
            self._event("pour", f"{ml:.2f} mL from '{source}' into '{target}'")
        if self._lost > 0.0:
            self._event("spill", f"{self._lost:.2f} mL poured from '{source}' outside any opening")
        self._poured, self._lost = {}, 0.0

    # -- gripper -------------------------------------------------------------------------------
    def close_gripper(self) -> GripperResult:
        """Close the fingers; hold the object between them if the grasp rule says it holds."""
        if self.state.held is not None:
            return GripperResult(self.state.width, True, "already holding")
        T_world_tool = self.tool_pose()
        checks = [rules.check_grasp(T_world_tool, self.state.width, obj, self.robot.config.gripper,
                                    self.config.grasp)
                  for obj in self.state.objects.values()]
        between = [(c, name) for c, name in zip(checks, self.state.objects) if c.between]
        if not between:
            self.state.width = 0.0
            return GripperResult(0.0, False, "closed on nothing")
        check, name = max(between, key=lambda item: (item[0].holds, item[0].width))
        self.state.width = check.width
        if not check.holds:
            self._event("grasp_failed", f"'{name}': {check.reason}")
            return GripperResult(check.width, False, check.reason)
        self.state.held, self.state.T_tool_held = name, check.T_tool_object
        self.state.objects[name].location = None
        self.collision.attach(name, check.T_tool_object)
        self._event("grasp", f"holding '{name}' at width {check.width * 1000:.1f} mm")
        return GripperResult(check.width, True)

    def open_gripper(self, width: float | None = None) -> GripperResult:
        """Release any held object (the place rule decides where it rests), then open to ``width`` (m)."""
        gripper = self.robot.config.gripper
        target = gripper.max_width if width is None else float(width)
        if not 0.0 <= target <= gripper.max_width:
            raise SimulationError(f"gripper width {target:.4f} m is outside [0, {gripper.max_width}]")
        released = self.state.held
        if released is not None:
            self._release()
        step = self.config.execution.gripper_step
        widths = np.arange(self.state.width, target, step if target > self.state.width else -step)[1:]
        for w in [*widths, target]:
            contacts = self.contacts(width=float(w), first_only=False)
            if target > self.state.width:  # opening fingers move away from what they just let go of
                contacts = [c for c in contacts if c.body_b != released]
            if contacts:
                self._event("collision", f"finger '{contacts[0].body_a}' blocked by '{contacts[0].body_b}'")
                return GripperResult(self.state.width, False,
                                     f"fingers blocked by '{contacts[0].body_b}' at {self.state.width * 1000:.0f} mm")
            self.state.width = float(w)
        return GripperResult(self.state.width, False)

    def _release(self) -> None:
        name, self.state.held = self.state.held, None
        obj = self.state.objects[name]
        self.state.T_tool_held = None
        outcome = rules.settle(obj, obj.T_world_object, self.scene.fixtures, self.config.place)
        self.collision.detach(outcome.T_world_object)
        if outcome.upright:
            blocking = self.collision.object_contacts(name, outcome.T_world_object)
            if blocking:
                outcome = rules.PlaceOutcome(
                    rules.topple(obj, outcome.T_world_object, obj.T_world_object[:3, 2], outcome.T_world_object[2, 3]),
                    outcome.support, False, f"it would interpenetrate '{blocking[0].body_b}'")
        if not outcome.upright:
            self._topple(obj, outcome.T_world_object, "toppled", f"'{name}' toppled: {outcome.reason}")
            return
        obj.T_world_object = outcome.T_world_object
        obj.upright = True
        self.collision.set_object_pose(name, outcome.T_world_object)
        obj.location = next((loc.name for loc in self.scene.locations.values()
                             if loc.fixture == outcome.support and loc.contains(outcome.T_world_object[:2, 3])), None)
        where = f"'{obj.location}'" if obj.location else f"'{outcome.support}'"
        self._event("placed", f"'{name}' stands on {where}")

    def liquid_color(self, name: str) -> str:
        """The colour of the liquid in object ``name`` ('' when empty)."""
        return self.object(name).liquid.color(self.scene.colors)

    def tilt_deg(self, name: str) -> float:
        """Tilt (deg) of object ``name``'s axis from vertical."""
        return float(np.degrees(geo.tilt_angle(self.object(name).T_world_object[:3, :3])))
