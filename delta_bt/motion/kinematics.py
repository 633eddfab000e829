"""Fast forward kinematics through placo (pinocchio), for the many single-configuration queries
of motion planning. Agrees with :class:`delta_bt.world.robot_model.RobotModel` to 1e-6 m
(tests/world/test_robot_model.py)."""

from __future__ import annotations

import numpy as np
import placo

from delta_bt.world.robot_config import Robot


class PlacoKinematics:
    """``T_base_link`` of the links that carry collision shapes (and the tool), via placo."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.wrapper = placo.RobotWrapper(str(robot.urdf_path), placo.Flags.ignore_collisions)
        self.links = sorted({s.link for s in robot.model.shapes} | {robot.config.tool_frame})

    def link_poses(self, q: np.ndarray, width: float = 0.0) -> dict[str, np.ndarray]:
        """Poses (4x4) of the collision links and the tool at arm configuration ``q`` (rad)."""
        for name, value in zip(self.robot.config.arm_joints, q):
            self.wrapper.set_joint(name, float(value))
        for finger in self.robot.config.gripper.finger_joints:
            self.wrapper.set_joint(finger, width / 2.0)
        self.wrapper.update_kinematics()
        return {link: self.wrapper.get_T_world_frame(link) for link in self.links}
