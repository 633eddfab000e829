"""What a robot and its camera offer the rest of delta-bt, real or simulated.

The kinematic simulator (``delta_bt.sim``) implements these; a driver for a real arm would too.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from delta_bt.types import ExecutionResult, GripperResult, JointTrajectory


class RobotInterface(ABC):
    """A single arm with a parallel gripper, commanded by joint trajectories."""

    @abstractmethod
    def joint_positions(self) -> np.ndarray:
        """Current arm joint positions (rad)."""

    @abstractmethod
    def gripper_width(self) -> float:
        """Current opening between the finger pads (m)."""

    @abstractmethod
    def execute(self, trajectory: JointTrajectory) -> ExecutionResult:
        """Run a joint trajectory to its end or until a safety stop; blocks until done."""

    @abstractmethod
    def open_gripper(self, width: float | None = None) -> GripperResult:
        """Open the fingers to ``width`` (m; fully when None), releasing any held object."""

    @abstractmethod
    def close_gripper(self) -> GripperResult:
        """Close the fingers until they stop on an object or meet."""


@dataclass(frozen=True, eq=False)
class StereoFrame:
    """One rectified stereo capture.

    ``left``/``right`` are HxWx3 uint8 RGB images; ``T_base_left`` the left optical frame's pose
    (4x4, base frame) at capture; ``K`` the 3x3 left intrinsics (px); ``baseline`` in m;
    ``stamp`` in s; ``depth`` the sensor's own depth map for the left image (m, NaN where it
    has none), when the camera computes one.
    """

    left: np.ndarray
    right: np.ndarray
    T_base_left: np.ndarray
    K: np.ndarray
    baseline: float
    stamp: float
    depth: np.ndarray | None = None


class CameraInterface(ABC):
    """An eye-in-hand rectified stereo camera."""

    @abstractmethod
    def capture(self) -> StereoFrame:
        """Take one stereo frame at the current arm configuration."""
