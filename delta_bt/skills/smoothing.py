"""Subsampling and smoothing of demonstrated pose trajectories.

Subsampling keeps a pose whenever it has moved 2 cm or turned 5 degrees since the last kept one
(the paper's rule), plus the last pose. Smoothing solves, per coordinate, the sparse QP

    minimise sum_i |x_{i-1} - 2 x_i + x_{i+1}|^2   subject to   |x_i - x_hat_i| <= tolerance,

(least acceleration within a bounded deviation from the subsampled poses, endpoints fixed)
through qpsolvers with the clarabel solver; rotations are smoothed the same way in the tangent
space of the first kept rotation.
"""

from __future__ import annotations

import numpy as np
import qpsolvers
import scipy.sparse as sp

from delta_bt import geometry as geo


def subsample(T: np.ndarray, distance: float = 0.02, angle: float = np.radians(5.0)) -> np.ndarray:
    """Indices of the kept poses of ``T`` (N, 4, 4)."""
    kept = [0]
    for i in range(1, len(T)):
        d, a = geo.pose_distance(T[kept[-1]], T[i])
        if d >= distance or a >= angle:
            kept.append(i)
    if kept[-1] != len(T) - 1:
        kept.append(len(T) - 1)
    return np.array(kept)


def smooth_series(x: np.ndarray, tolerance: float) -> np.ndarray:
    """Least-acceleration series within ``tolerance`` of ``x`` (N,), endpoints kept exactly."""
    n = len(x)
    if n < 3:
        return x.copy()
    D = sp.diags([np.ones(n - 2), -2 * np.ones(n - 2), np.ones(n - 2)], [0, 1, 2], shape=(n - 2, n))
    P = (D.T @ D).tocsc() + sp.eye(n, format="csc") * 1e-9
    q = np.zeros(n)
    lower, upper = x - tolerance, x + tolerance
    lower[[0, -1]] = upper[[0, -1]] = x[[0, -1]]
    solution = qpsolvers.solve_qp(P, q, lb=lower, ub=upper, solver="clarabel")
    if solution is None:
        return x.copy()
    return np.clip(solution, lower, upper)


def smooth(T: np.ndarray, position_tolerance: float = 0.003, angle_tolerance: float = np.radians(1.0)) -> np.ndarray:
    """Smoothed copy of the poses ``T`` (N, 4, 4)."""
    out = np.array(T, dtype=float)
    for axis in range(3):
        out[:, axis, 3] = smooth_series(out[:, axis, 3], position_tolerance)
    R0 = out[0, :3, :3]
    rotvecs = np.array([geo.matrix_to_rotvec(R0.T @ R) for R in out[:, :3, :3]])
    for axis in range(3):
        rotvecs[:, axis] = smooth_series(rotvecs[:, axis], angle_tolerance / np.sqrt(3))
    for i, w in enumerate(rotvecs):
        out[i, :3, :3] = R0 @ geo.rotvec_to_matrix(w)
    return out
