"""Simple joint paths: straight lines in joint space and tool-space lines through IK, timed within
the joint velocity limits. (No obstacle avoidance: callers choose collision-free waypoints.)"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.motion.ik import ToolIK
from delta_bt.types import JointTrajectory
from delta_bt.world.robot_config import Robot


def timed(robot: Robot, waypoints: np.ndarray, min_dt: float = 0.01, speed_fraction: float = 0.5) -> JointTrajectory:
    """Time joint waypoints (rad) so that no joint exceeds ``speed_fraction`` of its velocity limit
    and consecutive samples are at least ``min_dt`` (s) apart."""
    dq = np.abs(np.diff(waypoints, axis=0))
    dts = np.maximum(min_dt, (dq / (robot.velocity_limits * speed_fraction)).max(axis=1))
    return JointTrajectory(np.concatenate([[0.0], np.cumsum(dts)]), waypoints)


def joint_line(robot: Robot, q_from: np.ndarray, q_to: np.ndarray, samples: int = 20,
               speed_fraction: float = 0.5) -> JointTrajectory:
    """Straight joint-space motion from ``q_from`` to ``q_to`` (rad)."""
    s = np.linspace(0.0, 1.0, samples)[:, None]
    return timed(robot, q_from + s * (q_to - q_from), speed_fraction=speed_fraction)


def tool_line(ik: ToolIK, q_start: np.ndarray, T_goal: np.ndarray, speed: float = 0.05,
              step: float = 0.005, angle_step: float = 0.05) -> JointTrajectory:
    """Tool motion along the straight line (and slerp) from its pose at ``q_start`` to ``T_goal``,
    solved by IK every ``step`` (m) or ``angle_step`` (rad), at about ``speed`` (m/s) and within
    half the joint velocity limits."""
    T_start = ik.robot.tool_pose(q_start)
    distance, angle = geo.pose_distance(T_start, T_goal)
    n = max(2, int(np.ceil(max(distance / step, angle / angle_step))) + 1)
    qs = [np.asarray(q_start, dtype=float)]
    for s in np.linspace(0.0, 1.0, n)[1:]:
        qs.append(ik.solve(geo.interpolate(T_start, T_goal, s), qs[-1], iterations=60))
    return timed(ik.robot, np.array(qs), min_dt=max(distance / speed, 1e-3) / (n - 1))
