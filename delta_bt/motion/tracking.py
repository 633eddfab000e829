"""Last-inch tracking: follow an aligned Cartesian trajectory with placo's QP inverse kinematics.

The QP has the tool pose task, joint position and velocity limits, and collision avoidance of
the robot's links against themselves and against the collision-map boxes and fixtures near the trajectory
(added to the robot model as fixed links, so placo's collision constraint keeps them apart at
``margin``). Accuracy adapts to the distance to the final waypoint (the schedule):

    tolerance(d) = tight + (loose - tight) * clip(d / tighten_distance, 0, 1)

far from the target a waypoint counts as reached within the loose tolerance (10 mm, 5 deg), so
collision avoidance and joint limits dominate; within ``tighten_distance`` (12 cm, about the
reach of the open fingers around an object) the tolerance
shrinks linearly to the tight one (2 mm, 0.5 deg) at the target, where the task weight is also
raised. Each waypoint reports its tracking error; with ``every_waypoint`` each must be reached
within its tolerance (a pour, whose whole path matters), otherwise only the final one.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import placo

from delta_bt import geometry as geo
from delta_bt.cancel import CancelToken, check
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.robot_config import Robot


@dataclass(frozen=True)
class TrackingConfig:
    """The QP settings and the accuracy schedule (m, rad, s)."""

    dt: float = 0.02
    loose_position: float = 0.01
    loose_orientation: float = np.radians(5.0)
    tight_position: float = 0.002
    tight_orientation: float = np.radians(0.5)
    tighten_distance: float = 0.12
    iterations_per_waypoint: int = 40
    final_iterations: int = 400
    margin: float = 0.003
    trigger: float = 0.05
    obstacle_radius: float = 0.35
    #: Fail as soon as any waypoint is missed (not only the final one): a pour must follow its path.
    every_waypoint: bool = False


@dataclass(frozen=True)
class TrackingResult:
    """Joint waypoints (N, dof) reached for each Cartesian waypoint and the errors (m, rad)."""

    ok: bool
    positions: np.ndarray
    position_errors: np.ndarray
    orientation_errors: np.ndarray
    reason: str = ""


def tolerance(distance: float, config: TrackingConfig) -> tuple[float, float]:
    """(position, orientation) tolerance at ``distance`` (m) from the final waypoint."""
    k = float(np.clip(distance / config.tighten_distance, 0.0, 1.0))
    return (config.tight_position + (config.loose_position - config.tight_position) * k,
            config.tight_orientation + (config.loose_orientation - config.tight_orientation) * k)


def _urdf_with_obstacles(robot: Robot, boxes: list[tuple[tuple, np.ndarray]]) -> tuple[str, list[tuple[str, str]]]:
    """The robot's URDF with each obstacle box (size, ``T_base_box``) as a fixed link."""
    tree = ET.parse(robot.urdf_path)
    root = tree.getroot()
    names = []
    for i, (size, T) in enumerate(boxes):
        name = f"obstacle_{i}"
        link = ET.SubElement(root, "link", name=name)
        collision = ET.SubElement(link, "collision")
        ET.SubElement(collision, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(ET.SubElement(collision, "geometry"), "box", size=" ".join(f"{v:.6f}" for v in size))
        joint = ET.SubElement(root, "joint", name=f"{name}_fixed", type="fixed")
        ET.SubElement(joint, "parent", link=robot.config.base_frame)
        ET.SubElement(joint, "child", link=name)
        ET.SubElement(joint, "origin", xyz=" ".join(f"{v:.6f}" for v in T[:3, 3]),
                      rpy=" ".join(f"{v:.6f}" for v in geo.matrix_to_rpy(T[:3, :3])))
        names.append(name)
    moving = sorted({s.link for s in robot.model.shapes} - {robot.config.base_frame, "shoulder_link"})
    pairs = [tuple(p) for p in robot.config.collision_pairs] + [(link, n) for n in names for link in moving]
    return ET.tostring(root, encoding="unicode"), pairs


@contextlib.contextmanager
def _quiet():
    """Silence C-level stdout and stderr."""
    saved = [os.dup(1), os.dup(2)]
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)


class Tracker:
    """Follows Cartesian tool trajectories near a collision map.

    Args:
        robot: the robot.
        cmap: the obstacles (only boxes within ``obstacle_radius`` of the trajectory are used).
        config: QP settings and schedule.
    """

    def __init__(self, robot: Robot, cmap: CollisionMap | None = None, config: TrackingConfig = TrackingConfig()):
        self.robot = robot
        self.cmap = cmap
        self.config = config

    def _solver(self, T_waypoints: np.ndarray, width: float):
        boxes = []
        if self.cmap is not None:
            pts = T_waypoints[:, :3, 3]
            candidates = [(b.size, geo.transform(t=b.center)) for b in self.cmap.boxes]
            # the known fixtures too (cylinders as their bounding boxes)
            candidates += [(f.box_size, f.T_world_fixture) for f in self.cmap.fixtures]
            for size, T in candidates:
                reach = self.config.obstacle_radius + float(np.linalg.norm(size)) / 2
                if np.min(np.linalg.norm(pts - T[:3, 3], axis=1)) < reach:
                    boxes.append((size, T))
        text, pairs = _urdf_with_obstacles(self.robot, boxes)
        with tempfile.TemporaryDirectory() as tmp:
            urdf, pairs_file = Path(tmp) / "robot.urdf", Path(tmp) / "pairs.json"
            urdf.write_text(text)
            pairs_file.write_text(json.dumps([list(p) for p in pairs]))
            with _quiet():  # placo lists the (expected) overlaps of adjacent links on load
                wrapper = placo.RobotWrapper(str(urdf))
            wrapper.load_collision_pairs(str(pairs_file))
        solver = placo.KinematicsSolver(wrapper)
        solver.mask_fbase(True)
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(True)
        solver.dt = self.config.dt
        for finger in self.robot.config.gripper.finger_joints:
            wrapper.set_joint(finger, width / 2.0)
            solver.mask_dof(finger)
        avoid = solver.add_avoid_self_collisions_constraint()
        avoid.self_collisions_margin = self.config.margin
        avoid.self_collisions_trigger = self.config.trigger
        task = solver.add_frame_task(self.robot.config.tool_frame, np.eye(4))
        solver.add_regularization_task(1e-6)
        return wrapper, solver, task

    def track(self, T_waypoints: np.ndarray, q_start: np.ndarray, width: float = 0.0,
              cancel: CancelToken | None = None) -> TrackingResult:
        """Follow ``T_waypoints`` (N, 4, 4; tool in the base frame) from ``q_start`` (rad); raises
        :class:`delta_bt.errors.CancelledError` at the next waypoint once ``cancel`` is set."""
        cfg = self.config
        T_waypoints = np.asarray(T_waypoints, dtype=float)
        wrapper, solver, task = self._solver(T_waypoints, width)
        names = self.robot.config.arm_joints
        for name, value in zip(names, q_start):
            wrapper.set_joint(name, float(value))
        final = T_waypoints[-1, :3, 3]
        reached, pos_err, rot_err = [], [], []
        for i, T in enumerate(T_waypoints):
            check(cancel, "tracking")
            last = i == len(T_waypoints) - 1
            tol_p, tol_r = tolerance(float(np.linalg.norm(T[:3, 3] - final)), cfg)
            weight = 1.0 + 9.0 * (1.0 - (tol_p - cfg.tight_position) / (cfg.loose_position - cfg.tight_position))
            task.configure("tool", "soft", weight, weight)
            task.T_world_frame = T
            err_p = err_r = np.inf
            for _ in range(cfg.final_iterations if last else cfg.iterations_per_waypoint):
                wrapper.update_kinematics()
                err_p, err_r = geo.pose_distance(wrapper.get_T_world_frame(self.robot.config.tool_frame), T)
                if err_p <= tol_p and err_r <= tol_r:
                    break
                try:
                    solver.solve(True)
                except RuntimeError as exc:  # the QP became infeasible (blocked by an obstacle)
                    return self._result(False, reached, pos_err, rot_err, f"waypoint {i}: QP failed ({exc})")
            wrapper.update_kinematics()
            err_p, err_r = geo.pose_distance(wrapper.get_T_world_frame(self.robot.config.tool_frame), T)
            # placo's limit constraint lets a joint overshoot by a hair: what is sent stays within them
            reached.append(np.clip([wrapper.get_joint(n) for n in names], self.robot.lower, self.robot.upper))
            pos_err.append(err_p)
            rot_err.append(err_r)
            if (last or cfg.every_waypoint) and (err_p > tol_p or err_r > tol_r):
                which = "final waypoint" if last else f"waypoint {i}"
                return self._result(False, reached, pos_err, rot_err,
                                    f"{which} missed by {err_p * 1000:.1f} mm, {np.degrees(err_r):.2f} deg "
                                    f"(tolerance {tol_p * 1000:.1f} mm, {np.degrees(tol_r):.2f} deg)")
        return self._result(True, reached, pos_err, rot_err, "")

    @staticmethod
    def _result(ok: bool, reached: list, pos_err: list, rot_err: list, reason: str) -> TrackingResult:
        return TrackingResult(ok, np.array(reached), np.array(pos_err), np.array(rot_err), reason)
