"""Inverse kinematics of the tool frame with placo's QP solver.

Each solve runs placo's kinematics solver from a seed with joint and velocity limits (the
velocity limits keep each iteration small, so the answer stays on the seed's branch); when the
seed does not converge, seeded random restarts are tried and the converged configuration
nearest the seed is returned.
"""

from __future__ import annotations

import numpy as np
import placo

from delta_bt import geometry as geo
from delta_bt.cancel import CancelToken, check
from delta_bt.errors import DeltaBTError
from delta_bt.world.robot_config import Robot

#: Convergence: position (m) and orientation (rad) error of a solution.
POSITION_TOLERANCE = 1e-4
ORIENTATION_TOLERANCE = 1e-3


class IKError(DeltaBTError):
    """No configuration reaches the requested tool pose."""


class ToolIK:
    """Arm configurations (rad) that put the robot's tool frame at a pose in the base frame.

    Args:
        robot: the loaded robot.
        restarts: random restarts tried when the seed does not converge.
        seed: seed of the restarts' random generator (results are deterministic).
    """

    def __init__(self, robot: Robot, restarts: int = 24, seed: int = 0) -> None:
        self.robot = robot
        self.restarts = restarts
        self.seed = seed
        self.wrapper = placo.RobotWrapper(str(robot.urdf_path), placo.Flags.ignore_collisions)
        self.solver = placo.KinematicsSolver(self.wrapper)
        self.solver.mask_fbase(True)
        self.solver.enable_joint_limits(True)
        self.solver.enable_velocity_limits(True)
        self.solver.dt = 0.05
        for finger in robot.config.gripper.finger_joints:
            self.solver.mask_dof(finger)
        self.task = self.solver.add_frame_task(robot.config.tool_frame, np.eye(4))
        self.task.configure("tool", "soft", 1.0, 1.0)
        self.solver.add_regularization_task(1e-6)

    def _descend(self, T_base_tool: np.ndarray, start: np.ndarray, iterations: int) -> tuple[np.ndarray, bool]:
        for name, value in zip(self.robot.config.arm_joints, start):
            self.wrapper.set_joint(name, float(value))
        self.task.T_world_frame = T_base_tool
        for _ in range(iterations):
            self.wrapper.update_kinematics()
            self.solver.solve(True)
        self.wrapper.update_kinematics()
        q = np.array([self.wrapper.get_joint(n) for n in self.robot.config.arm_joints])
        # placo's limit constraint lets a joint overshoot by a hair; the answer must be within them
        q = np.clip(q, self.robot.lower, self.robot.upper)
        err_t, err_r = geo.pose_distance(self.robot.tool_pose(q), T_base_tool)
        return q, err_t < POSITION_TOLERANCE and err_r < ORIENTATION_TOLERANCE

    def solve(self, T_base_tool: np.ndarray, seed: np.ndarray, iterations: int = 300, accept=None,
              cancel: CancelToken | None = None) -> np.ndarray:
        """A configuration (rad) reaching ``T_base_tool``, nearest ``seed`` among those found.

        With ``accept`` (a configuration -> bool, e.g. a collision check), only configurations it
        accepts are answers: the restarts look for another branch when the seed's is rejected.

        Raises:
            IKError: when neither the seed nor any restart converges (to an accepted configuration).
            CancelledError: when ``cancel`` is set, checked before each restart.
        """
        q, ok = self._descend(T_base_tool, np.asarray(seed, dtype=float), iterations)
        if ok and (accept is None or accept(q)):
            return q
        rng = np.random.default_rng(self.seed)
        found, rejected = [], 0
        # The robot's named configurations first (well inside the limits, the arm's usual
        # branches), then random ones.
        starts = [self.robot.named(name) for name in self.robot.config.named_configurations]
        starts += [rng.uniform(self.robot.lower / 2, self.robot.upper / 2) for _ in range(self.restarts)]
        for start in starts:
            check(cancel, "inverse kinematics")
            q, ok = self._descend(T_base_tool, start, iterations)
            if ok and (accept is None or accept(q)):
                found.append(q)
            rejected += bool(ok and accept is not None and not accept(q))
        if not found:
            x, y, z = T_base_tool[:3, 3]
            why = f", {rejected} rejected" if rejected else ""
            raise IKError(f"no arm configuration reaches the tool pose at ({x:.3f}, {y:.3f}, {z:.3f}) m "
                          f"(seed, named configurations and {self.restarts} restarts tried{why})")
        return min(found, key=lambda c: float(np.abs(c - seed).sum()))
