"""The geometry of glass proposals in an image (SIMULATION support for
:mod:`delta_bt.perception.sim_open_vocab`): how a transparent region, its parts and an object
standing at its foot relate in the image and in depth.
"""

from __future__ import annotations

import cv2
import numpy as np

#: Transparent regions smaller than this (px) are not proposals.
MIN_REGION_PX = 150
#: Weight of a glass proposal's relative depth misfit (:func:`depth_misfit`), and the depth
#: difference (m) it allows: the learned-stereo stand-in reads glass about 15 mm off (median), farther
#: where a glass shows a far background, its wall lies a radius before the axis.
DEPTH_WEIGHT, DEPTH_TOLERANCE = 1.0, 0.05
#: A transparent region whose depth falls into parts this far apart (m) is also proposed part by part.
SPLIT_GAP = 0.03


def disk(radius: int) -> np.ndarray:
    """A disk-shaped structuring element ``radius`` px wide each side."""
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def hull_area(vertices_cam: np.ndarray, K: np.ndarray) -> float:
    """The area (px) of the convex hull of ``vertices_cam`` projected by ``K``, in the image or not
    (inf when a vertex lies behind the camera)."""
    if (vertices_cam[:, 2] <= 0.02).any():
        return float("inf")
    uv = np.column_stack([K[0, 0] * vertices_cam[:, 0] / vertices_cam[:, 2],
                          K[1, 1] * vertices_cam[:, 1] / vertices_cam[:, 2]]).astype(np.float32)
    return float(cv2.contourArea(cv2.convexHull(uv)))


def depth_misfit(region: np.ndarray, depth: np.ndarray, T_base_cam: np.ndarray, base: np.ndarray,
                  height: float) -> float:
    """How far (relative, beyond :data:`DEPTH_TOLERANCE`) the region's median depth lies from the
    depth of the axis, at half its ``height``, of an object standing at ``base``: a glass's depth is
    uncertain by a few centimetres (its wall, the background seen through it), not by tens; 0
    without depth to judge by."""
    seen = depth[region]
    seen = seen[np.isfinite(seen)]
    if len(seen) < 30:
        return 0.0
    axis = (np.asarray(base, float) + [0.0, 0.0, height / 2] - T_base_cam[:3, 3]) @ T_base_cam[:3, 2]
    off = max(abs(float(np.median(seen)) - float(axis)) - DEPTH_TOLERANCE, 0.0)
    return DEPTH_WEIGHT * off / max(float(axis), 1e-6)


def in_front(region: np.ndarray, silhouette: np.ndarray, depth: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray,
              axis: np.ndarray, gap: float) -> list[np.ndarray]:
    """``region`` within ``silhouette`` (an object standing at the region's foot, its axis at ``axis``:
    x, y in the base frame, m), as the one candidate, when the rest of the region lies behind it: its
    points (by ``depth``) at a median horizontal distance of at least ``gap`` (m) from the axis, farther
    than the object itself reaches. None when the rest is small or near the axis: the same object,
    taller than the silhouette (its points lie within its radius of its axis, however biased the
    depth is along the rays on glass)."""
    from delta_bt.perception.cloud import depth_to_points

    front, rest = region & silhouette, region & ~cv2.dilate(silhouette.astype(np.uint8), disk(3)).astype(bool)
    if front.sum() < MIN_REGION_PX or rest.sum() < MIN_REGION_PX:
        return []
    points = depth_to_points(depth, K, T_base_cam, rest)
    if len(points) < 20:
        return []
    reach = float(np.median(np.linalg.norm(points[:, :2] - np.asarray(axis)[:2], axis=1)))
    return [front] if reach >= gap else []


def continues_past(part: np.ndarray, region: np.ndarray, depth: np.ndarray, K: np.ndarray,
                     T_base_cam: np.ndarray, axis: np.ndarray, reach: float, rows: int = 6,
                     above: bool = False) -> bool:
    """Whether ``region`` (a connected transparent region) goes on just below ``part`` of it (the
    ``rows`` px under the part's lowest pixels, in its columns; or ``above`` its highest) with points
    (by ``depth``) at a median horizontal distance under ``reach`` (m) from the axis of the object
    standing at the part's foot (``axis``): the same object's lower part (a tube over its foot), or
    its upper part, so the part is not a whole object standing there. Pixels there that lie farther
    out are another object's, in front of the part's foot or behind its top."""
    from delta_bt.perception.cloud import depth_to_points

    r, c = np.nonzero(part)
    if len(r) == 0 or part.sum() == region.sum():
        return False
    near = np.zeros_like(region)
    if above:
        near[max(0, r.min() - rows):r.min(), c.min():c.max() + 1] = True
    else:
        near[r.max() + 1:r.max() + 1 + rows, c.min():c.max() + 1] = True
    near &= region & ~part
    if near.sum() < 20:
        return False
    points = depth_to_points(depth, K, T_base_cam, near)
    if len(points) < 10:
        return False
    return float(np.median(np.linalg.norm(points[:, :2] - np.asarray(axis)[:2], axis=1))) < reach


def lobes(region: np.ndarray, min_separation: int = 25) -> list[np.ndarray]:
    """The lobes of a region where two objects overlap in the image (one glass in front of another):
    a watershed of its distance transform from its peaks at least ``min_separation`` px apart; none
    when it has one peak."""
    from scipy import ndimage as ndi

    inside = region.astype(np.uint8)
    distance = cv2.distanceTransform(inside, cv2.DIST_L2, 5)
    peaks = (distance == ndi.maximum_filter(distance, size=min_separation)) & (distance > 0.4 * distance.max())
    markers, count = ndi.label(cv2.dilate(peaks.astype(np.uint8), np.ones((3, 3), np.uint8)))
    if count < 2:
        return []
    markers = markers.astype(np.int32)
    markers[inside == 0] = count + 1  # the outside, its own basin
    image = cv2.cvtColor((255 * (distance / max(distance.max(), 1e-6))).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    cv2.watershed(255 - image, markers)
    return [(markers == k) & region for k in range(1, count + 1) if ((markers == k) & region).sum() > MIN_REGION_PX]


def split_by_depth(frame, depth: np.ndarray, region: np.ndarray) -> list[np.ndarray]:
    """``region`` and, when its depth falls into parts more than :data:`SPLIT_GAP` apart (one glass
    seen through or behind another), each large part as well."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    from delta_bt.perception.cloud import depth_to_points

    s = 2
    sampled = region[::s, ::s] & np.isfinite(depth[::s, ::s])
    points = depth_to_points(depth, frame.K, frame.T_base_left, region, stride=s)
    if len(points) < 40:
        return [region]
    pairs = cKDTree(points).query_pairs(SPLIT_GAP, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points),) * 2)
    count, labels = connected_components(graph, directed=False)
    v, u = np.nonzero(sampled)
    parts = [region, *lobes(region)]
    for label in range(count):
        members = labels == label
        if count > 1 and members.mean() > 0.2:
            part = np.zeros(region.shape, np.uint8)
            part[v[members] * s, u[members] * s] = 1
            part = cv2.morphologyEx(cv2.dilate(part, np.ones((s, s), np.uint8)), cv2.MORPH_CLOSE, disk(2))
            parts.append(part.astype(bool) & region)
    return parts
