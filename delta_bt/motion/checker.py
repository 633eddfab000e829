"""State validity for motion planning: joint limits, collisions of the arm, gripper, camera and
held object with the collision map and with the arm itself, and how far a held container tilts;
and the same for every state of a straight joint-space motion (:mod:`delta_bt.motion.swept`)."""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.motion.kinematics import PlacoKinematics
from delta_bt.motion.swept import motion_bounds, pair_masks, pair_steps, probes, reach_bounds, travel_step
from delta_bt.types import Contact
from delta_bt.world.collision import CollisionWorld
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot

HELD = "held"
#: The discrete checks' resolution: no point of the arm moves more than this (m) between checked
#: states (validation's, and a motion's near contact).
RESOLUTION = 0.005
#: Distance (m) from a joint axis to the farthest point of the arm beyond it: bounds how far
#: any point moves per radian, to turn the Cartesian resolution into a joint step.
REACH = 1.2
#: Spacing (rad of the largest joint's travel) of the single states checked before a segment is
#: certified: a blocked segment is usually found at one of them, at the cost of one check.
PROBE = 0.25
TARGET = "target"


class StateChecks:
    """Joint-limit, single-state and straight-motion checks, from a subclass's checks at the
    link poses of one state: ``_valid_at(poses)`` and ``_step_at(poses, delta)`` (how far along
    ``delta``, in its fraction, the arm moves from there before anything can touch; None where
    the state itself is invalid). Subclasses set ``robot``, ``width`` and ``kinematics``."""

    robot: Robot
    width: float
    kinematics: PlacoKinematics

    def _valid_at(self, poses: dict[str, np.ndarray]) -> bool:
        raise NotImplementedError

    def _step_at(self, poses: dict[str, np.ndarray], delta: np.ndarray) -> float | None:
        raise NotImplementedError

    def valid(self, q: np.ndarray) -> bool:
        """Within the joint limits, the held container within its carry tilt, and collision-free."""
        if not self.robot.within_limits(q):
            return False
        return self._valid_at(self.kinematics.link_poses(q, self.width))

    def first_invalid(self, Q: np.ndarray) -> int | None:
        """Index of the first invalid row of ``Q`` (N, dof)."""
        for k in range(len(Q)):
            if not self.valid(Q[k]):
                return k
        return None

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether every configuration on the straight joint line from ``a`` to ``b`` (rad) is valid.

        Conservative advancement (:mod:`delta_bt.motion.swept`) from both ends in turn: each
        checked state's clearances certify the stretch beyond it; where they certify less than the
        discrete resolution (``RESOLUTION`` of the farthest point's travel), the next state is
        that far on, as validation checks them. Valid when the two fronts meet.
        """
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if not (self.robot.within_limits(a) and self.robot.within_limits(b)):
            return False  # the limits are a box: the segment is within them when its ends are
        delta = b - a
        span = float(np.abs(delta).max())
        fine = RESOLUTION / REACH / span if span > 0 else 1.0
        for f in probes(span, PROBE):
            if not self.valid(a + f * delta):
                return False
        low, high, forward = 0.0, 1.0, True
        while low < high:
            q = a + (low if forward else high) * delta
            step = self._step_at(self.kinematics.link_poses(q, self.width), delta)
            if step is None:
                return False
            if forward:
                low += max(step, fine)
            else:
                high -= max(step, fine)
            forward = not forward
        return True


class MotionChecker(StateChecks):
    """Checks arm configurations (rad) against a collision map.

    Args:
        robot: the robot.
        cmap: obstacles (voxel boxes and fixtures).
        width: gripper opening (m) during the motion.
        held: the held object's model and ``T_tool_object``, if the gripper holds one.
        target: an object's mesh model and ``T_base_object`` to check against as a mesh.
        carry_tilt: the most (rad) the held object's axis may tilt from the vertical (a container
            carried with liquid in it); None: any tilt.
    """

    def __init__(self, robot: Robot, cmap: CollisionMap, width: float,
                 held: tuple[ObjectModel, np.ndarray] | None = None,
                 target: tuple[ObjectModel, np.ndarray] | None = None, carry_tilt: float | None = None) -> None:
        self.robot = robot
        self.cmap = cmap
        self.width = width
        self.held = held
        self.carry_tilt = carry_tilt if held is not None else None
        self.kinematics = PlacoKinematics(robot)
        models = ({HELD: held[0]} if held else {}) | ({TARGET: target[0]} if target else {})
        self.world = CollisionWorld(robot, cmap.as_fixtures(), models)
        if target is not None:
            self.world.set_object_pose(TARGET, target[1])
        if held is not None:
            self.world.attach(HELD, held[1])
        self.checks = 0
        bodies = self.world.moving_bodies()
        self._radii = np.array([r for _, _, r in bodies])
        self._reach = reach_bounds(robot.model, robot.config.arm_joints, bodies)
        self._pairs = np.array(self.world.self_pairs(), dtype=int).reshape(-1, 2)
        self._masks = pair_masks(self._reach, self._pairs)
        self._joints = [(robot.model.joint(j).child, robot.model.joint(j).axis) for j in robot.config.arm_joints]

    def contacts(self, q: np.ndarray, first_only: bool = True) -> list[Contact]:
        """Collisions at ``q``."""
        return self._contacts(self.kinematics.link_poses(q, self.width), first_only)

    def _contacts(self, poses: dict[str, np.ndarray], first_only: bool = True) -> list[Contact]:
        self.checks += 1
        return self.world.robot_contacts(poses, first_only)

    def held_tilt(self, q: np.ndarray) -> float:
        """How far (rad) the held object's axis is from the vertical at ``q`` (0 with nothing held)."""
        return self._tilt(self.kinematics.link_poses(q, self.width))

    def _tilt(self, poses: dict[str, np.ndarray]) -> float:
        if self.held is None:
            return 0.0
        return geo.tilt_angle((poses[self.robot.config.tool_frame] @ self.held[1])[:3, :3])

    def _valid_at(self, poses: dict[str, np.ndarray]) -> bool:
        if self.carry_tilt is not None and self._tilt(poses) > self.carry_tilt:
            return False
        return not self._contacts(poses)

    def _step_at(self, poses: dict[str, np.ndarray], delta: np.ndarray) -> float | None:
        margin = np.inf
        if self.carry_tilt is not None:
            margin = self.carry_tilt - self._tilt(poses)
            if margin < 0:
                return None
        self.checks += 1
        world, own, centres = self.world.clearances(poses)
        origins = np.array([poses[child][:3, 3] for child, _ in self._joints])
        axes = np.array([poses[child][:3, :3] @ axis for child, axis in self._joints])
        W, V = motion_bounds(centres, self._radii, origins, axes, self._reach, delta)
        tilt_rate = float(np.abs(delta).sum()) if self.carry_tilt is not None else 0.0
        linear, quadratic = W.sum(axis=1), V.sum(axis=1)
        steps = travel_step(world, linear, quadratic)
        exact = np.zeros(len(world), dtype=bool)
        while len(world):  # the world's distance made exact for the body that limits the step, until it stays it
            body = int(np.argmin(steps))
            if exact[body]:
                break
            world[body], exact[body] = self.world.refine(body), True
            steps[body] = travel_step(world[body:body + 1], linear[body:body + 1], quadratic[body:body + 1])[0]
        step = min(steps.min(initial=np.inf), pair_steps(own, W, V, self._pairs, self._masks).min(initial=np.inf),
                   margin / tilt_rate if tilt_rate > 0 else np.inf)
        if step <= 0 and self.world.robot_contacts(poses):
            return None
        return step
