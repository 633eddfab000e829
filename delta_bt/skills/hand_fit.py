"""Making a detected hand metric with the depth map: a scale and translation of the detector's skeleton.

A hand detector gives pixel keypoints and wrist-relative 3D keypoints of unknown scale. The
metric hand is ``s * xyz + t`` (camera frame), found by Gauss-Newton over two kinds of residual:

* **depth**: every pixel with depth in the hand's image box is a ray; its measured range is
  compared with the range at which the ray meets the hand model (a cylinder of
  ``FINGER_RADIUS`` per bone, flat-ended). Comparing ranges along the ray, not distances to the
  surface, keeps the stereo error (along the ray) unbiased, also at the fingers' silhouettes.
  Pixels farther than the gate from the model (the held object in front, the table behind) and
  surfaces seen edge-on are left out; the gate narrows from 15 to 8 mm.
* **reprojection**: the fitted keypoints projected into the image against the detected pixels
  (they fix the hand's extent in the image, which the depth alone leaves free: a smaller model
  simply meets fewer rays).

Both use Huber weights; a depth residual counts as a share of an observation, as neighbouring
pixels share their stereo error (:data:`DEPTH_PATCH_PX`). The start is robust: each keypoint's
pixel read with the depth map (the median of a 5 x 5 window, one finger radius further along the
ray), scale from the median ratio of pairwise distances, translation from the median offset. A
person's hand keeps its size through a recording, so :func:`fit_hand` also takes the scale as
given (the parser uses the median of the per-frame fits) and then fits the translation alone.
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.world.demonstration import HandObservation
from delta_bt.world.hand import BONES, FINGER_RADIUS

DEPTH_SIGMA = 0.004  # m: the stereo depth error at arm's length
#: Stereo depth errors are shared by neighbouring pixels (a matching window, a network's patches of
#: error), not independent per pixel: the depth residuals count as one observation per square of
#: this side (px). Counted per pixel, thousands of correlated rays outvote the 21 keypoints and
#: shrink the hand (rays the model misses cost nothing), which puts the fingertips too near the wrist.
DEPTH_PATCH_PX = 7
PIXEL_SIGMA = 2.0  # px: the detector's keypoint error
KEYPOINT_SIGMA = 0.003  # m: the detector's error of a wrist-relative 3D keypoint (WiLoR-class)
GATES = (0.015, 0.015, 0.015, 0.008)  # m, per iteration (the last repeats)
MIN_FACING = 0.3  # the cosine between a ray and the surface normal below which a hit is edge-on
BOX_MARGIN = 8  # px around the keypoints
SCALE_SIGMA = 0.03  # how far one frame's scale may stray from the recording's so far


def hand_rays(hand: HandObservation, depth: np.ndarray, K: np.ndarray, exclude: np.ndarray | None = None,
              ) -> tuple[np.ndarray, np.ndarray]:
    """Unit rays (N, 3; camera frame) and measured ranges (N,) of the pixels with depth in the hand's
    box, but for the ``exclude`` pixels (known not to be the hand, e.g. a held glass's)."""
    h, w = depth.shape
    u0, v0 = np.maximum(np.floor(hand.uv.min(axis=0)).astype(int) - BOX_MARGIN, 0)
    u1, v1 = np.minimum(np.ceil(hand.uv.max(axis=0)).astype(int) + BOX_MARGIN, (w - 1, h - 1))
    v, u = np.mgrid[v0:v1 + 1, u0:u1 + 1]
    z = depth[v, u]
    ok = np.isfinite(z) if exclude is None else np.isfinite(z) & ~exclude[v, u]
    rays = np.column_stack([(u[ok] - K[0, 2]) / K[0, 0], (v[ok] - K[1, 2]) / K[1, 1], np.ones(ok.sum())])
    points = rays * z[ok, None]
    ranges = np.linalg.norm(points, axis=1)
    return points / ranges[:, None], ranges


def cast(rays: np.ndarray, A: np.ndarray, B: np.ndarray, radius: float = FINGER_RADIUS,
         ) -> tuple[np.ndarray, np.ndarray]:
    """Where unit rays from the origin first meet flat-ended cylinders from ``A`` to ``B`` (M, 3):
    the range (N,; inf for a miss) and the outward surface normal there (N, 3)."""
    axis = B - A
    length = np.linalg.norm(axis, axis=1)
    a = axis / np.maximum(length, 1e-12)[:, None]
    ra = rays @ a.T  # (N, M): the rays' components along each axis
    A_a = np.sum(A * a, axis=1)
    across = A - A_a[:, None] * a  # each axis's point nearest the origin
    # |range * r_perp - across|^2 = radius^2, with |r_perp|^2 = 1 - ra^2 for unit rays
    qa = np.maximum(1.0 - ra**2, 1e-12)
    qb = rays @ across.T
    disc = qb**2 - qa * (np.sum(across**2, axis=1) - radius**2)[None]
    side = (qb - np.sqrt(np.maximum(disc, 0.0))) / qa
    along = side * ra - A_a[None]
    ranges = np.where((disc > 0) & (side > 0) & (along >= 0) & (along <= length[None]), side, np.inf)
    kind = np.zeros(ranges.shape, dtype=np.int8)
    for code, end, facing in ((1, A, ra > 0), (2, B, ra < 0)):  # the end discs, seen from outside
        cap = np.sum(end * a, axis=1)[None] / np.where(np.abs(ra) > 1e-9, ra, 1e-9)
        radial2 = cap**2 - 2 * cap * (rays @ end.T) + np.sum(end**2, axis=1)[None]
        cap = np.where(facing & (cap > 0) & (radial2 <= radius**2), cap, np.inf)
        kind = np.where(cap < ranges, code, kind)
        ranges = np.minimum(ranges, cap)
    bone = np.argmin(ranges, axis=1)
    rows = np.arange(len(rays))
    best, kind, a, A = ranges[rows, bone], kind[rows, bone], a[bone], A[bone]
    hit = np.where(np.isfinite(best), best, 0.0)[:, None] * rays - A
    radial = (hit - np.sum(hit * a, axis=1)[:, None] * a) / radius
    normal = np.select([kind[:, None] == 0, kind[:, None] == 1], [radial, -a], a)
    return best, normal


def start(hand: HandObservation, depth: np.ndarray, K: np.ndarray) -> tuple[float, np.ndarray] | None:
    """A robust first scale and translation, or None when fewer than 6 keypoints have depth."""
    h, w = depth.shape
    measured, used = [], []
    for k, (u, v) in enumerate(hand.uv):
        iu, iv = round(u), round(v)
        if not (2 <= iu < w - 2 and 2 <= iv < h - 2):
            continue
        window = depth[iv - 2:iv + 3, iu - 2:iu + 3]
        window = window[np.isfinite(window)]
        if len(window) < 5:
            continue
        ray = np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
        measured.append(ray * float(np.median(window)) + ray / np.linalg.norm(ray) * FINGER_RADIUS)
        used.append(k)
    if len(used) < 6:
        return None
    measured, relative = np.array(measured), hand.xyz[used]
    i, j = np.triu_indices(len(used), 1)
    ratio = np.linalg.norm(measured[i] - measured[j], axis=1) / np.maximum(
        np.linalg.norm(relative[i] - relative[j], axis=1), 1e-9)
    s = float(np.median(ratio))
    return s, np.median(measured - s * relative, axis=0)


def _huber(residual: np.ndarray, sigma: float) -> np.ndarray:
    return np.minimum(1.0, 1.5 * sigma / np.maximum(np.abs(residual), 1e-12)) / sigma**2


def normal_equations(hand: HandObservation, observed: tuple[np.ndarray, np.ndarray], K: np.ndarray, s: float,
                     t: np.ndarray, gate: float) -> tuple[np.ndarray, np.ndarray]:
    """The Gauss-Newton normal equations ``(H, g)`` (4 x 4, 4) in ``(s, t)`` at ``(s, t)``."""
    rays, measured = observed
    rel = hand.xyz
    ranges, normal = cast(rays, s * rel[BONES[:, 0]] + t, s * rel[BONES[:, 1]] + t)
    facing = -np.sum(normal * rays, axis=1)
    residual = ranges - measured
    keep = np.isfinite(ranges) & (facing > MIN_FACING) & (np.abs(residual) < gate)
    # A surface moved by d meets its ray at a range changed by n.d / (n.r); the hit point moves
    # with the scale as the detector's coordinates of that point.
    J_t = -normal[keep] / facing[keep, None]
    J_s = np.sum(J_t * (ranges[keep, None] * rays[keep] - t) / s, axis=1)
    keypoints = s * rel + t
    z = keypoints[:, 2]
    pixels = np.column_stack([K[0, 0] * keypoints[:, 0] / z + K[0, 2], K[1, 1] * keypoints[:, 1] / z + K[1, 2]])
    e = (pixels - hand.uv).ravel()
    P = np.zeros((len(rel), 2, 3))  # d(pixel)/d(point)
    P[:, 0, 0], P[:, 0, 2] = K[0, 0] / z, -K[0, 0] * keypoints[:, 0] / z**2
    P[:, 1, 1], P[:, 1, 2] = K[1, 1] / z, -K[1, 1] * keypoints[:, 1] / z**2
    J = np.vstack([np.column_stack([J_s, J_t]), np.column_stack([np.einsum("kij,kj->ki", P, rel).ravel(),
                                                                  P.reshape(-1, 3)])])
    r = np.concatenate([residual[keep], e])
    W = np.concatenate([_huber(residual[keep], DEPTH_SIGMA) / DEPTH_PATCH_PX**2, _huber(e, PIXEL_SIGMA)])
    return J.T @ (J * W[:, None]) + 1e-6 * np.eye(4), J.T @ (W * r)


def _gate(iteration: int) -> float:
    return GATES[min(iteration, len(GATES) - 1)]


def fit_hand(hand: HandObservation, observed: tuple[np.ndarray, np.ndarray], K: np.ndarray, s: float,
             t: np.ndarray, prior: float | None = None, iterations: int = 12) -> tuple[float, np.ndarray]:
    """Refine one frame's ``(s, t)`` from a start against ``observed`` (:func:`hand_rays`); a
    ``prior`` scale (the recording's so far) holds the scale within about ``SCALE_SIGMA`` of it."""
    t = np.asarray(t, dtype=float)
    for iteration in range(iterations):
        H, g = normal_equations(hand, observed, K, s, t, _gate(iteration))
        if prior is not None:
            H[0, 0] += 1.0 / SCALE_SIGMA**2
            g[0] += (s - prior) / SCALE_SIGMA**2
        step = -np.linalg.solve(H, g)
        s, t = s + float(step[0]), t + step[1:]
        if np.abs(step).max() < 1e-6:
            break
    return s, t


def fit_recording(frames: list[tuple[HandObservation, tuple[np.ndarray, np.ndarray], np.ndarray]], K: np.ndarray,
                  s: float, iterations: int = 8) -> tuple[float, list[np.ndarray]]:
    """One scale for a whole recording and a translation per frame, from a start ``s`` and the
    frames' ``(hand, observed, t)``: Gauss-Newton over all frames at once (each frame's
    translation eliminated by its Schur complement), so the scale draws on every frame."""
    ts = [np.asarray(t, dtype=float) for _, _, t in frames]
    gate = GATES[-1]
    for _ in range(iterations):
        systems = [normal_equations(hand, observed, K, s, t, gate) for (hand, observed, _), t in zip(frames, ts)]
        h = g = 0.0
        for H, grad in systems:
            solved = np.linalg.solve(H[1:, 1:], np.column_stack([H[1:, 0], grad[1:]]))
            h += H[0, 0] - H[0, 1:] @ solved[:, 0]
            g += grad[0] - H[0, 1:] @ solved[:, 1]
        ds = -g / h
        s += ds
        ts = [t - np.linalg.solve(H[1:, 1:], grad[1:] + H[1:, 0] * ds) for (H, grad), t in zip(systems, ts)]
        if abs(ds) < 1e-6:
            break
    return s, ts


def onto_rays(points_cam: np.ndarray, uv: np.ndarray, K: np.ndarray, point_sigma: float = KEYPOINT_SIGMA,
              pixel_sigma: float = PIXEL_SIGMA) -> np.ndarray:
    """The fitted keypoints (N, 3; m, camera frame) moved across their view rays towards the
    detected pixels ``uv`` (N, 2), by inverse-variance weighting: a fitted point carries the
    detector's 3D error (``point_sigma``, m), a detected pixel its 2D error (``pixel_sigma``, px,
    ``pixel_sigma * z / fx`` m across the ray at range z). Along the ray the point stays as fitted
    (the depth fixed it); across it the two estimates of the same joint are combined."""
    p = np.asarray(points_cam, dtype=float)
    z = p[:, 2]
    on_ray = np.column_stack([(uv[:, 0] - K[0, 2]) / K[0, 0] * z, (uv[:, 1] - K[1, 2]) / K[1, 1] * z, z])
    across = (pixel_sigma * z / K[0, 0]) ** 2
    weight = point_sigma**2 / (point_sigma**2 + across)  # of the pixel's estimate
    return p + weight[:, None] * (on_ray - p)


def along_bones(keypoints: np.ndarray, samples: int = 4) -> np.ndarray:
    """The keypoints (21, 3) and ``samples`` points evenly along each of the hand's bones between them."""
    s = np.linspace(0.0, 1.0, samples + 2)[1:-1, None, None]
    A, B = keypoints[BONES[:, 0]], keypoints[BONES[:, 1]]
    return np.vstack([keypoints, (A + s * (B - A)).reshape(-1, 3)])


def fit_frame(hand: HandObservation | None, depth: np.ndarray, K: np.ndarray, scales: list[float],
               exclude: np.ndarray | None = None) -> tuple | None:
    """``(hand, observed, (s, t))``: the frame's detected hand, its pixels (but for the ``exclude``
    ones) and its fit (its scale held near the median of the earlier frames' ``scales``); None
    without a hand."""
    first = start(hand, depth, K) if hand is not None else None
    if first is None:
        return None
    observed = hand_rays(hand, depth, K, exclude)
    prior = float(np.median(scales)) if scales else None
    return hand, observed, fit_hand(hand, observed, K, prior if prior is not None else first[0], first[1], prior)


def recording_keypoints(hands: list, K: np.ndarray, T_table_cam: np.ndarray) -> np.ndarray:
    """The metric keypoints (N, 21, 3; table frame) of the per-frame hand fits ``(hand, observed,
    (s, t))`` fitted again with one scale for the recording, then combined with the detected pixels
    (:func:`onto_rays`); a frame without a hand holds the previous one's."""
    found = [(hand, observed, t) for hand, observed, (_, t) in filter(None, hands)]
    scale, ts = fit_recording(found, K, float(np.median([fit[0] for _, _, fit in filter(None, hands)])))
    fitted = iter(ts)
    keypoints = []
    for entry in hands:
        if entry is None:
            keypoints.append(keypoints[-1])
            continue
        keypoints.append(geo.apply(T_table_cam, onto_rays(scale * entry[0].xyz + next(fitted), entry[0].uv, K)))
    return np.array(keypoints)
