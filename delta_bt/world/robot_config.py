"""The robot description delta-bt loads: ``config/robots/<name>/robot.yaml`` and ``camera.yaml``.

``Robot`` joins the YAML facts (arm joints, gripper, camera, named configurations, collision
pairs) to the URDF's kinematic tree and gives arm-level forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt.errors import RobotModelError, UnknownNameError
from delta_bt.world.robot_model import RobotModel


@dataclass(frozen=True)
class GripperConfig:
    """Two-finger parallel gripper. Widths are the opening between the finger pads (m)."""

    finger_joints: tuple[str, str]
    max_width: float
    pad_width: float
    pad_z_range: tuple[float, float]


@dataclass(frozen=True)
class CameraConfig:
    """Rectified stereo pair: pinhole intrinsics (px) of the left camera at ``width`` x ``height``,
    the baseline (m) to the right camera and the usable depth range (m)."""

    left_frame: str
    right_frame: str
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    baseline: float
    min_depth: float
    max_depth: float

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0 or self.fx <= 0 or self.fy <= 0 or self.baseline <= 0:
            raise ValueError("width, height, fx, fy and baseline must be positive")

    @property
    def K(self) -> np.ndarray:
        """3x3 intrinsic matrix (px)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def scaled(self, width: int, height: int) -> CameraConfig:
        """The same camera at another resolution (intrinsics scaled with the image)."""
        sx, sy = width / self.width, height / self.height
        return CameraConfig(self.left_frame, self.right_frame, width, height, self.fx * sx, self.fy * sy,
                            (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5, self.baseline,
                            self.min_depth, self.max_depth)


@dataclass(frozen=True)
class RobotConfig:
    """``robot.yaml``: which URDF, which frames and joints matter, and named configurations (rad)."""

    urdf: str
    camera: str
    base_frame: str
    flange_frame: str
    tool_frame: str
    arm_joints: tuple[str, ...]
    gripper: GripperConfig
    named_configurations: dict[str, tuple[float, ...]]
    collision_pairs: tuple[tuple[str, str], ...]


class Robot:
    """A loaded robot: URDF kinematics plus the facts of ``robot.yaml`` and ``camera.yaml``.

    Args:
        directory: folder holding ``robot.yaml`` (for example ``config/robots/kinova_gen3``).
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        yaml_path = self.directory / "robot.yaml"
        self.config = config.load(RobotConfig, yaml_path)
        self.camera = config.load(CameraConfig, self.directory / self.config.camera)
        self.model = RobotModel(self.directory / self.config.urdf)
        self._validate(yaml_path)
        joints = [self.model.joint(n) for n in self.config.arm_joints]
        self.lower = np.array([j.lower for j in joints])
        self.upper = np.array([j.upper for j in joints])
        self.velocity_limits = np.array([j.velocity for j in joints])

    def _validate(self, yaml_path: Path) -> None:
        for name in (*self.config.arm_joints, *self.config.gripper.finger_joints):
            if name not in self.model.joints or self.model.joints[name].kind == "fixed":
                raise RobotModelError(f"{yaml_path}: '{name}' is not a movable joint of {self.model.urdf_path}; "
                                      f"movable joints: {', '.join(self.model.movable)}")
        frames = (self.config.base_frame, self.config.flange_frame, self.config.tool_frame,
                  self.camera.left_frame, self.camera.right_frame)
        for frame in frames + tuple(n for pair in self.config.collision_pairs for n in pair):
            if frame not in self.model.links:
                raise RobotModelError(f"{yaml_path}: frame '{frame}' is not a link of {self.model.urdf_path}")
        for name, q in self.config.named_configurations.items():
            if len(q) != self.dof:
                raise RobotModelError(f"{yaml_path}: configuration '{name}' has {len(q)} values, "
                                      f"the arm has {self.dof} joints")

    @property
    def dof(self) -> int:
        """Number of arm joints."""
        return len(self.config.arm_joints)

    def named(self, name: str) -> np.ndarray:
        """A named arm configuration (rad), e.g. ``home``."""
        if name not in self.config.named_configurations:
            raise UnknownNameError("configuration", name, list(self.config.named_configurations))
        return np.array(self.config.named_configurations[name], dtype=float)

    def joint_map(self, q: np.ndarray, width: float = 0.0) -> dict[str, float]:
        """URDF joint positions for arm configuration ``q`` (rad) and gripper opening ``width`` (m)."""
        positions = dict(zip(self.config.arm_joints, (float(v) for v in q)))
        for finger in self.config.gripper.finger_joints:
            positions[finger] = width / 2.0
        return positions

    def link_poses(self, q: np.ndarray, width: float = 0.0) -> dict[str, np.ndarray]:
        """``T_base_link`` (4x4) of every link."""
        return self.model.forward_kinematics(self.joint_map(q, width))

    def link_poses_batch(self, Q: np.ndarray, widths: np.ndarray | float = 0.0) -> dict[str, np.ndarray]:
        """``T_base_link`` of every link for each row of ``Q`` (N, dof), as (N, 4, 4) arrays."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        positions = {name: Q[:, i] for i, name in enumerate(self.config.arm_joints)}
        half = np.broadcast_to(np.asarray(widths, dtype=float) / 2.0, (Q.shape[0],))
        for finger in self.config.gripper.finger_joints:
            positions[finger] = half
        return self.model.forward_kinematics_batch(positions, Q.shape[0])

    def tool_pose(self, q: np.ndarray) -> np.ndarray:
        """``T_base_tool`` for arm configuration ``q`` (rad)."""
        return self.link_poses(q)[self.config.tool_frame]

    def within_limits(self, q: np.ndarray, tol: float = 0.0) -> bool:
        """Whether ``q`` (rad) lies within the joint limits, widened by ``tol`` (rad)."""
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    @cached_property
    def urdf_path(self) -> Path:
        """Path of the URDF file."""
        return self.model.urdf_path


#: The robot every shipped scene uses unless it names another.
DEFAULT_ROBOT_DIR = config.CONFIG_ROOT / "robots" / "kinova_gen3"
