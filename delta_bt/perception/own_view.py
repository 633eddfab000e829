"""The robot's own share of a stereo view: what an eye-in-hand camera sees of the object its gripper
holds, in both images, and the left pixels whose stereo match lands on it.

A held object hangs a few centimetres in front of the camera. Its outline in the left image is
known from its model and the grasp (:func:`hull_mask`), but it also hides part of the scene from
the *right* camera only: there, a scene pixel of the left image has no true match, and whatever the
matcher pairs it with on the held object gives a depth in mid-air, between the camera and the
scene. :func:`matched_on` finds those pixels from the depth itself, by the rectified-stereo
relation ``u_right = u_left - fx * baseline / z``.
"""

from __future__ import annotations

import cv2
import numpy as np

#: Vertices nearer the camera than this (m) along its axis are left out of a projection.
NEAR_PLANE = 0.02


def hull_mask(vertices_cam: np.ndarray, K: np.ndarray, shape: tuple[int, int], grow_px: int = 0,
              shift_x: float = 0.0) -> np.ndarray:
    """The pixels (bool, ``shape``) inside the convex hull of ``vertices_cam`` (N, 3; m, in the left
    optical frame) projected by ``K``, dilated by ``grow_px`` on each side; ``shift_x`` (m) moves the
    viewpoint along the optical x axis (the right camera of a rectified pair: ``baseline``)."""
    h, w = shape
    out = np.zeros((h, w), np.uint8)
    v = np.asarray(vertices_cam, dtype=float).reshape(-1, 3)
    v = v[v[:, 2] > NEAR_PLANE]
    if len(v):
        uv = np.column_stack([K[0, 0] * (v[:, 0] - shift_x) / v[:, 2] + K[0, 2], K[1, 1] * v[:, 1] / v[:, 2] + K[1, 2]])
        hull = cv2.convexHull(np.clip(uv, -4 * w, 4 * w).astype(np.int32))
        cv2.fillConvexPoly(out, hull, 1)
        if grow_px > 0:
            out = cv2.dilate(out, np.ones((2 * grow_px + 1, 2 * grow_px + 1), np.uint8))
    return out.astype(bool)


def matched_on(depth: np.ndarray, K: np.ndarray, baseline: float, right_mask: np.ndarray) -> np.ndarray:
    """The left pixels (bool) whose depth (m, NaN unknown) puts their match in the right image inside
    ``right_mask``: paired with something the robot knows is its own (or hidden behind it)."""
    h, w = depth.shape
    v, u = np.mgrid[0:h, 0:w]
    valid = np.isfinite(depth) & (depth > 0)
    disparity = np.where(valid, K[0, 0] * baseline / np.where(valid, depth, 1.0), 0.0)
    u_right = np.rint(u - disparity).astype(int)
    inside = valid & (u_right >= 0) & (u_right < w)
    out = np.zeros((h, w), bool)
    out[inside] = right_mask[v[inside], u_right[inside]]
    return out


def own_split(vertices_cam: np.ndarray, depth: np.ndarray, K: np.ndarray, baseline: float,
              grow_px: int) -> tuple[np.ndarray, np.ndarray]:
    """(the left pixels that are the held object's: its hull, ``grow_px`` wider; the left pixels
    whose match in the right image, by the view's ``depth`` (m), lands on it there: the left image
    sees the scene there, but their depth is a wrong match)."""
    left = hull_mask(vertices_cam, K, depth.shape, grow_px)
    right = hull_mask(vertices_cam, K, depth.shape, grow_px, shift_x=baseline)
    return left, matched_on(depth, K, baseline, right)


def own_pixels(vertices_cam: np.ndarray, depth: np.ndarray, K: np.ndarray, baseline: float,
               grow_px: int) -> np.ndarray:
    """The left pixels that are the held object's or whose stereo match lands on it (:func:`own_split`)."""
    left, matched = own_split(vertices_cam, depth, K, baseline, grow_px)
    return left | matched
