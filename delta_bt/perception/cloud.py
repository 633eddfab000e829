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
