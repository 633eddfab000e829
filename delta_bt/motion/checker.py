"""State validity for motion planning: joint limits, collisions of the arm, gripper, camera and
held object with the collision map and with the arm itself, and how far a held container tilts."""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.motion.kinematics import PlacoKinematics
from delta_bt.types import Contact
from delta_bt.world.collision import CollisionWorld
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot

HELD = "held"
TARGET = "target"


class MotionChecker:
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

    def valid(self, q: np.ndarray) -> bool:
        """Within the joint limits, the held container within its carry tilt, and collision-free."""
        if not self.robot.within_limits(q):
            return False
        poses = self.kinematics.link_poses(q, self.width)
        if self.carry_tilt is not None and self._tilt(poses) > self.carry_tilt:
            return False
        return not self._contacts(poses)

    def first_invalid(self, Q: np.ndarray) -> int | None:
        """Index of the first invalid row of ``Q`` (N, dof)."""
        for k in range(len(Q)):
            if not self.valid(Q[k]):
                return k
        return None
