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
import scipy.sparse.linalg as spla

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


def whittaker_series(x: np.ndarray, weight: float) -> np.ndarray:
    """The penalised least-squares fit to ``x`` (N,): minimise ``|y - x|^2 + weight |D2 y|^2``
    (a Whittaker smoother: unbiased where ``x`` is linear, it removes noise from frame to frame)."""
    n = len(x)
    if n < 3 or weight <= 0:
        return x.copy()
    D = sp.diags([np.ones(n - 2), -2 * np.ones(n - 2), np.ones(n - 2)], [0, 1, 2], shape=(n - 2, n))
    return spla.spsolve((sp.eye(n) + weight * (D.T @ D)).tocsc(), x)


def _per_coordinate(T: np.ndarray, position, rotation) -> np.ndarray:
    """``T`` (N, 4, 4) with ``position`` applied to each position coordinate's series and ``rotation``
    to each coordinate of the rotations' vectors relative to the first."""
    out = np.array(T, dtype=float)
    for axis in range(3):
        out[:, axis, 3] = position(out[:, axis, 3])
    R0 = out[0, :3, :3]
    rotvecs = np.array([geo.matrix_to_rotvec(R0.T @ R) for R in out[:, :3, :3]])
    for axis in range(3):
        rotvecs[:, axis] = rotation(rotvecs[:, axis])
    for i, w in enumerate(rotvecs):
        out[i, :3, :3] = R0 @ geo.rotvec_to_matrix(w)
    return out


def smooth(T: np.ndarray, position_tolerance: float = 0.003, angle_tolerance: float = np.radians(1.0)) -> np.ndarray:
    """Smoothed copy of the poses ``T`` (N, 4, 4): least acceleration within the tolerances."""
    return _per_coordinate(T, lambda x: smooth_series(x, position_tolerance),
                           lambda x: smooth_series(x, angle_tolerance / np.sqrt(3)))


def denoise(T: np.ndarray, position_weight: float, angle_weight: float) -> np.ndarray:
    """Denoised copy of the poses ``T`` (N, 4, 4; evenly spaced in time): a Whittaker smoother of
    these weights on each coordinate."""
    return _per_coordinate(T, lambda x: whittaker_series(x, position_weight),
                           lambda x: whittaker_series(x, angle_weight))
