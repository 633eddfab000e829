"""Subsampling and smoothing of demonstrated pose trajectories.

Subsampling keeps a pose whenever it has moved 2 cm or turned 5 degrees since the last kept one
(the paper's rule), plus the last pose. Smoothing solves, per coordinate, the sparse QP

    minimise sum_i |x_{i-1} - 2 x_i + x_{i+1}|^2   subject to   |x_i - x_hat_i| <= tolerance,

(least acceleration within a bounded deviation from the subsampled poses, endpoints fixed)
through qpsolvers with the clarabel solver; rotations are smoothed the same way in the tangent
space of the first kept rotation. Before subsampling, the per-frame hand poses are smoothed by
:func:`reml_whittaker`, whose weight the data choose (see :mod:`delta_bt.skills.hand_track`).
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


#: The smoothing weights the data-sized smoother chooses among (log-spaced).
SMOOTHING_WEIGHTS = np.logspace(-1.0, 6.0, 57)


def reml_whittaker(Y: np.ndarray, order: int, weights: np.ndarray = SMOOTHING_WEIGHTS) -> np.ndarray:
    """A Whittaker smoother of the columns of ``Y`` (N, K; evenly spaced in time) whose weight the
    data choose: ``min |y - x|^2 + w |D_order y|^2`` for all columns at once, ``w`` the one of
    ``weights`` of the highest restricted likelihood (REML), reading the penalty as a Gaussian
    prior on the ``order``-th differences (Wood, 2011, J. R. Stat. Soc. B 73: REML chooses a
    smoothing weight more stably than cross-validation, which at a few dozen frames now and then
    hardly smooths). A noisy series about a slow motion is smoothed hard, a fast motion hardly.
    ``order`` 1 penalises change (a constant is unbiased), 2 the change of the rate (a steady
    motion is). Fewer than ``order + 3`` rows are returned as given.

    With ``D^T D = U diag(s) U^T`` and ``z = U^T y``, the fit is ``U diag(1 / (1 + w s)) z`` and,
    profiling the noise variance out, ``-2 log L = K (N - order) log sum(z^2 s / (s + 1/w)) + K
    sum_{s > 0} log(s + 1/w)`` up to a constant."""
    Y = np.asarray(Y, dtype=float)
    flat = Y.reshape(len(Y), -1)
    n, k = flat.shape
    if n < order + 3:
        return Y.copy()
    difference = np.diff(np.eye(n), n=order, axis=0)
    s, U = np.linalg.eigh(difference.T @ difference)
    s = np.where(np.arange(n) < order, 0.0, s)  # the null space: polynomials of degree < order
    energy = np.sum((U.T @ flat) ** 2, axis=1)
    mu = 1.0 / np.asarray(weights, dtype=float)[:, None]
    penalised = np.sum(energy * s / (s + mu), axis=1)
    score = k * (n - order) * np.log(np.maximum(penalised, 1e-300)) + k * np.sum(
        np.where(s > 0, np.log(s + mu), 0.0), axis=1)
    weight = float(np.asarray(weights)[int(np.argmin(score))])
    return (U @ ((U.T @ flat) / (1.0 + weight * s)[:, None])).reshape(Y.shape)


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
