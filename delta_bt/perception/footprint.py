"""Where an upright object stands, from its outline in one image: the circle of its footprint (or of
its top) on a known support plane, fitted to the mask's lower (or upper) edge. :func:`rim_radii`
gives an object's two circles.

The lowest image row of a standing object touches its footprint's circle at one point, but an
ellipse's bottom is flat: which of its pixels are lowest is decided by a pixel or two of the mask's
edge, and a learned segmenter's edge is that uncertain (more so on glass). The whole lower arc, a
few dozen columns of it, places the circle far better (:func:`fit_arc`).
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo

#: The arc fit's search over the support plane: (step, half-width) in m of each pass.
ARC_PASSES = ((0.002, 0.016), (0.0005, 0.002))
#: Columns used: the middle part of the circle's width in the image, where its arc is not steep.
ARC_SPAN = 0.7
#: A column's residual counts at most this much (px): columns the mask's edge does not follow
#: (something in front, a spout) do not drag the fit.
ARC_CLIP_PX = 2.0
#: Points sampled on the circle.
ARC_SAMPLES = 360


def rim_radii(model) -> tuple[float, float]:
    """The radii (m) of ``model``'s foot and of its top rim: the circles :func:`standing_on_foot`
    fits (a graduated cylinder's 80 mm foot carries a 40 mm tube; a wine glass's bowl is wider than
    its foot), just inside its ends."""
    inset = min(0.002, model.height / 4)
    return float(model.outer_radius_at(inset)), float(model.outer_radius_at(model.height - inset))


def _line_foot(u: float, row: float, K: np.ndarray, T_base_cam: np.ndarray, z: float, radius: float,
               side: float) -> np.ndarray | None:
    """The circle centre (x, y) of ``radius`` on the plane ``z`` whose projection touches image row
    ``row`` at column ``u``: the row meets the plane along a line, the circle touches it where the
    ray through (u, row) does, and its centre lies ``radius`` from the line, perpendicular to it,
    away from the camera (``side`` 1) or towards it (-1). None when the ray misses the plane."""
    R, origin = T_base_cam[:3, :3], T_base_cam[:3, 3]
    ray = R @ np.array([(u - K[0, 2]) / K[0, 0], (row - K[1, 2]) / K[1, 1], 1.0])
    if ray[2] >= -1e-6 or origin[2] <= z:
        return None
    edge = origin + ray * (z - origin[2]) / ray[2]
    # the row's rays span a plane through the camera (the ray and the image's x axis); its
    # horizontal direction is the line's on the support plane
    along = ray[2] * R[:, 0] - R[2, 0] * ray
    normal = np.array([-along[1], along[0]])
    normal /= max(np.linalg.norm(normal), 1e-9)
    if normal @ (edge[:2] - origin[:2]) < 0:
        normal = -normal
    return edge[:2] + side * normal * radius


def _projected_circles(centres: np.ndarray, z: float, radius: float, K: np.ndarray, T_base_cam: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The image coordinates (u, v; each M x :data:`ARC_SAMPLES`, px) of points on the circles of
    ``radius`` on the plane ``z`` about each of ``centres`` (M, 2; m)."""
    a = np.linspace(0.0, 2 * np.pi, ARC_SAMPLES, endpoint=False)
    ring = np.column_stack([radius * np.cos(a), radius * np.sin(a)])
    points = np.concatenate([centres[:, None, :] + ring[None], np.full((len(centres), len(a), 1), z)], axis=2)
    cam = geo.apply(geo.invert(T_base_cam), points.reshape(-1, 3)).reshape(len(centres), len(a), 3)
    return K[0, 0] * cam[..., 0] / cam[..., 2] + K[0, 2], K[1, 1] * cam[..., 1] / cam[..., 2] + K[1, 2]


def circle_arcs(centres: np.ndarray, z: float, radius: float, K: np.ndarray, T_base_cam: np.ndarray,
                columns: np.ndarray, side: float) -> np.ndarray:
    """For each candidate centre (M, 2; m) the row (M, C; px) of its circle's lower (``side`` 1) or
    upper (-1) arc at each of ``columns``; NaN where the circle does not reach the column."""
    u, v = _projected_circles(centres, z, radius, K, T_base_cam)
    # the closed polygon's edges crossing each column, interpolated; the extreme crossing is the arc's
    u0, v0, u1, v1 = u, v, np.roll(u, -1, axis=1), np.roll(v, -1, axis=1)
    out = np.full((len(centres), len(columns)), np.nan)
    for k, c in enumerate(columns):
        crosses = (u0 - c) * (u1 - c) <= 0
        t = np.where(crosses, (c - u0) / np.where(u1 != u0, u1 - u0, 1.0), np.nan)
        rows = v0 + t * (v1 - v0)
        reached = crosses.any(axis=1)
        rows = np.where(crosses, rows, -np.inf if side > 0 else np.inf)
        extreme = rows.max(axis=1) if side > 0 else rows.min(axis=1)
        out[reached, k] = extreme[reached]
    return out


def fit_arc(mask: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray, z: float, radius: float,
            start: np.ndarray, side: float = 1.0) -> np.ndarray:
    """``start`` (x, y; m) moved over the plane ``z`` until the circle of ``radius`` there follows
    the mask's lowest pixel of each column (``side`` 1: the footprint's near arc; -1: the top rim's
    far arc, its highest pixels) over the middle :data:`ARC_SPAN` of its width, in the passes of
    :data:`ARC_PASSES`, each column's residual clipped at :data:`ARC_CLIP_PX`."""
    rows, cols = np.nonzero(mask)
    edge = np.full(mask.shape[1], np.nan)
    if side > 0:
        np.fmax.at(edge, cols, rows.astype(float))
    else:
        np.fmin.at(edge, cols, rows.astype(float))
    best = np.asarray(start, float)[:2]
    for step, half in ARC_PASSES:
        offsets = np.arange(-half, half + step / 2, step)
        grid = best + np.stack(np.meshgrid(offsets, offsets, indexing="ij"), axis=-1).reshape(-1, 2)
        # the columns the start's circle spans, their middle part
        u = _projected_circles(best[None], z, radius, K, T_base_cam)[0][0]
        left, right = max(0.0, float(u.min())), min(mask.shape[1] - 1.0, float(u.max()))
        if right - left < 5:
            return best
        middle = 0.5 * (left + right)
        width = ARC_SPAN * 0.5 * (right - left)
        columns = np.arange(int(np.ceil(middle - width)), int(middle + width) + 1)
        columns = columns[np.isfinite(edge[columns])]
        if len(columns) < 5:
            return best
        arcs = circle_arcs(grid, z, radius, K, T_base_cam, columns, side)
        residual = np.minimum(np.abs(arcs - edge[columns]), ARC_CLIP_PX)
        residual = np.where(np.isfinite(residual), residual, ARC_CLIP_PX)
        best = grid[int(np.argmin(residual.mean(axis=1)))]
    return best


def standing_on_foot(mask: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray, support_z: float,
                     radius: float, height: float | None = None, hidden: np.ndarray | None = None,
                     top_radius: float | None = None, from_top: bool | None = None) -> np.ndarray | None:
    """The base centre (m) of an object of footprint ``radius`` standing on the plane ``z = support_z``,
    from its mask: the circle touching the mask's lowest row where its lowest pixels are
    (:func:`_line_foot`), then fitted to the mask's whole lower arc (:func:`fit_arc`). When the foot
    is ``hidden`` (the pixels just below the mask's bottom are, e.g. behind a held object), the top's
    circle (``top_radius``, default ``radius``) at ``support_z + height`` is fitted to the mask's
    upper arc instead; ``from_top`` True or False asks for the one or the other. None when the ray
    misses the plane."""
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        return None
    bottom, top = rows.max(), rows.min()
    u_bottom = float(np.median(cols[rows >= bottom - 2]))
    covered = hidden is not None and bottom + 3 < mask.shape[0] and bool(
        hidden[bottom + 1:bottom + 4, int(u_bottom)].any())
    if from_top is not None:
        covered = from_top
    if covered and height is not None:
        row, u, z, side = top, float(np.median(cols[rows <= top + 2])), support_z + height, -1.0
        radius = radius if top_radius is None else top_radius
    else:
        row, u, z, side = bottom, u_bottom, support_z, 1.0
    start = _line_foot(u, row, K, T_base_cam, z, radius, side)
    if start is None:
        return None
    centre = fit_arc(mask, K, T_base_cam, z, radius, start, side)
    return np.array([centre[0], centre[1], support_z])
