"""An object's position on its support from several views' estimates (pure geometry).

A single view places an object well across the view (its outline's columns) and less well along
it: where its foot is hidden its range comes from its outline's top and the model's height, or for
glass from a depth that mixes in the background. Views from different directions each fix the
position across their own view; together they fix it in the plane (a triangulation of bearings).
"""

from __future__ import annotations

import numpy as np

#: How much an estimate's position along its own view counts against one across it (a weight on
#: the squared distance): where its foot is hidden, a view's range error is ten or more times its
#: lateral error (up to 25 mm against 1-2 mm, a glass seen past what the robot holds).
ALONG_WEIGHT = 0.01


def fuse_bearings(positions: np.ndarray, eyes: np.ndarray, along_weight: float = ALONG_WEIGHT) -> np.ndarray:
    """The point (x, y; m) nearest, in the weighted least-squares sense, to each estimate
    ``positions[i]`` (N, 2) across the horizontal view from ``eyes[i]`` (N, 2) to it and along it
    (``along_weight`` times less), each view weighted by the inverse square of its range (an
    outline's error across the view is a pixel or two: in metres it grows with the range). One
    estimate is returned as it is; views from one direction add nothing across each other, and their
    weighted mean along the view is kept."""
    positions, eyes = np.asarray(positions, float), np.asarray(eyes, float)
    A, b = np.zeros((2, 2)), np.zeros(2)
    for p, eye in zip(positions, eyes):
        ray = p - eye
        length = max(float(np.linalg.norm(ray)), 1e-9)
        ray /= length
        across = np.array([-ray[1], ray[0]])
        W = (np.outer(across, across) + along_weight * np.outer(ray, ray)) / length**2
        A += W
        b += W @ p
    return np.linalg.solve(A, b)


def bearings_agree(positions: np.ndarray, eyes: np.ndarray, within: float,
                   along_weight: float = ALONG_WEIGHT) -> bool:
    """Whether the views' estimates ``positions`` (N, 2; from ``eyes``) are of one object: their
    fused position (:func:`fuse_bearings`) lies within ``within`` (m) of every one. Each may be a few
    centimetres off along its own view, so the estimates themselves may lie farther apart than
    that; another object seen from the second view is far from where the bearings cross."""
    fused = fuse_bearings(positions, eyes, along_weight)
    return bool(np.all(np.linalg.norm(np.asarray(positions, float) - fused, axis=1) <= within))


def turned_about(T: np.ndarray, centre: np.ndarray, angle: float) -> np.ndarray:
    """The pose ``T`` (4 x 4) turned by ``angle`` (rad) about the vertical axis through ``centre``
    (x, y): a camera so turned about an object keeps it where it was in its image."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    M = np.eye(4)
    M[:3, :3] = R
    pivot = np.array([centre[0], centre[1], 0.0])
    M[:3, 3] = pivot - R @ pivot
    return M @ T
