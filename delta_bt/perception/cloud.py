"""Depth image -> point cloud in the robot's base frame."""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo


def depth_to_points(depth: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray, mask: np.ndarray | None = None,
                    stride: int = 1) -> np.ndarray:
    """Base-frame points (N, 3; m) of the valid depth pixels (optionally within ``mask``),
    every ``stride``-th pixel in each direction."""
    h, w = depth.shape
    v, u = np.mgrid[0:h:stride, 0:w:stride]
    z = depth[::stride, ::stride]
    keep = np.isfinite(z) & (z > 0)
    if mask is not None:
        keep &= mask[::stride, ::stride]
    u, v, z = u[keep], v[keep], z[keep]
    local = np.column_stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z])
    return geo.apply(T_base_cam, local)


def veil_pixels(depth: np.ndarray, radius: int = 3, relative: float = 0.05, minimum: float = 0.02) -> np.ndarray:
    """The pixels (bool) within ``radius`` px of a depth step: a neighbour nearer or farther by more
    than ``relative`` of the depth (at least ``minimum``, m). Stereo smears the nearer side over such
    a step (edge bleeding); back-projected, those pixels hang as a veil between the two surfaces, where
    nothing is (what ROS's shadow-point filters remove). Pixels without depth are no steps."""
    import cv2

    valid = np.isfinite(depth) & (depth > 0)
    size = (2 * radius + 1, 2 * radius + 1)
    kernel = np.ones(size, np.uint8)
    near = cv2.erode(np.where(valid, depth, np.inf).astype(np.float32), kernel)  # the nearest neighbour
    far = cv2.dilate(np.where(valid, depth, -np.inf).astype(np.float32), kernel)  # the farthest
    step = np.maximum(relative * np.where(valid, depth, 0.0), minimum)
    return valid & (((depth - near) > step) | ((far - depth) > step))
