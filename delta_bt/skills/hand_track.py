"""The demonstrating hand's trajectory from its noisy per-frame fits (pure functions).

A hand detector's keypoints are noisy from frame to frame (a WiLoR-class detector: a few
millimetres and degrees), and the depth that makes them metric errs mostly along the camera's
view ray. Two rules give a steadier trajectory of the same motion:

* **Smoothing sized by the data.** Rotations, and the ranges along the camera's rays, are smoothed
  by Whittaker smoothers whose weight the data choose (restricted likelihood)
  (:func:`delta_bt.skills.smoothing.reml_whittaker`). The rays' directions are kept, as the pixels
  fix them. A free hand's rotation has the first-order penalty (a reach keeps its orientation);
  a held object's has the second (a pour turns at a steady rate); ranges have the first.
* **A held grip is rigid.** While the hand holds the object its grip does not change, so its 21
  keypoints move as one rigid body: the wrist frame of each frame is that of the recording's mean
  hand shape fitted to the frame's keypoints (:func:`rigid_grip`), not of three of them alone.
  Measured on the simulated recordings (seeds 1 and 3), the held hand's median rotation error
  falls from 2.5-5.0 to 1.0-2.1 degrees.
* **Two estimates of a held hand.** While the hand holds the object the two move as one, so the
  hand's pose is also the object's pose composed with the grasp. Each frame's two estimates are
  combined, weighted by the inverse variance of each one's scatter about its own smoothed track.
  Where they disagree by more than ``agree``, one of them is wrong: both take the one nearer the
  neighbouring frames where they agree.
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skills.smoothing import reml_whittaker
from delta_bt.world.hand import wrist_frame

AGREE = 0.01  # m: two estimates of one held hand farther apart than this disagree (one is wrong)
FREE_ROTATION_ORDER = 1
HELD_ROTATION_ORDER = 2
RANGE_ORDER = 2


def segments(mask: np.ndarray) -> list[np.ndarray]:
    """The runs of consecutive True entries of ``mask`` (N,), as index arrays."""
    index = np.flatnonzero(mask)
    return np.split(index, np.flatnonzero(np.diff(index) > 1) + 1) if len(index) else []


def _rotvecs(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The middle frame's rotation and every frame's rotation vector relative to it (N, 3)."""
    R0 = T[len(T) // 2, :3, :3]
    return R0, np.array([geo.matrix_to_rotvec(R0.T @ R) for R in T[:, :3, :3]])


def smooth_rotations(T: np.ndarray, order: int) -> np.ndarray:
    """``T`` (N, 4, 4; consecutive frames) with rotations smoothed (see the module docstring)."""
    out = np.array(T, dtype=float)
    R0, rotvecs = _rotvecs(out)
    for i, w in enumerate(reml_whittaker(rotvecs, order)):
        out[i, :3, :3] = R0 @ geo.rotvec_to_matrix(w)
    return out


def smooth_ranges(T: np.ndarray, eye: np.ndarray, order: int = RANGE_ORDER) -> np.ndarray:
    """``T`` (N, 4, 4) with positions smoothed along their rays from the camera at ``eye`` (3,):
    the ranges smoothed, the directions kept."""
    out = np.array(T, dtype=float)
    rays = out[:, :3, 3] - eye
    ranges = np.linalg.norm(rays, axis=1)
    out[:, :3, 3] = eye + rays / ranges[:, None] * reml_whittaker(ranges[:, None], order)
    return out


def scatter(T: np.ndarray) -> tuple[float, float]:
    """The frame-to-frame noise of poses ``T`` (N, 4, 4): the median distance (m) and angle (rad)
    of each frame from the second-order smoothed track."""
    positions = T[:, :3, 3]
    _, rotvecs = _rotvecs(T)
    return (float(np.median(np.linalg.norm(positions - reml_whittaker(positions, 2), axis=1))) + 1e-6,
            float(np.median(np.linalg.norm(rotvecs - reml_whittaker(rotvecs, 2), axis=1))) + 1e-6)


def arbitrate(A: np.ndarray, B: np.ndarray, agree: float = AGREE) -> tuple[np.ndarray, np.ndarray]:
    """Copies of two estimates (N, 4, 4) of the same consecutive poses where, in each frame where
    they lie more than ``agree`` (m) apart, both are the one nearer the mean of the two nearest
    frames where they agree (within two frames); a frame with no such neighbour is left."""
    A, B = np.array(A, dtype=float), np.array(B, dtype=float)
    apart = np.linalg.norm(A[:, :3, 3] - B[:, :3, 3], axis=1)
    middle = (A[:, :3, 3] + B[:, :3, 3]) / 2
    for i in np.flatnonzero(apart > agree):
        near = [j for j in (i - 1, i + 1, i - 2, i + 2) if 0 <= j < len(A) and apart[j] <= agree][:2]
        if not near:
            continue
        expected = middle[near].mean(axis=0)
        if np.linalg.norm(A[i, :3, 3] - expected) < np.linalg.norm(B[i, :3, 3] - expected):
            B[i] = A[i]
        else:
            A[i] = B[i]
    return A, B


def combine(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Two estimates (N, 4, 4) of the same consecutive poses combined frame by frame, each
    weighted by the inverse variance of its own :func:`scatter` (positions and rotations apart)."""
    (pa, ra), (pb, rb) = scatter(A), scatter(B)
    share_position = pb**2 / (pa**2 + pb**2)  # of A
    share_rotation = rb**2 / (ra**2 + rb**2)
    out = np.array(B, dtype=float)
    for i in range(len(A)):
        out[i, :3, 3] = share_position * A[i, :3, 3] + (1 - share_position) * B[i, :3, 3]
        out[i, :3, :3] = geo.interpolate(geo.transform(B[i, :3, :3]), geo.transform(A[i, :3, :3]),
                                         share_rotation)[:3, :3]
    return out


def rigid_grip(keypoints: np.ndarray, iterations: int = 3) -> np.ndarray:
    """The wrist frames (N, 4, 4) of a hand whose grip does not change over its frames' keypoints
    (N, 21, 3): the mean shape in the wrist frame (generalised Procrustes: each frame's keypoints
    brought into its current wrist frame and averaged) fitted to each frame's keypoints
    (:func:`delta_bt.geometry.fit_rigid`), carrying the mean shape's own wrist frame."""
    keypoints = np.asarray(keypoints, dtype=float)
    frames = np.array([wrist_frame(k) for k in keypoints])
    for _ in range(iterations):
        shape = np.mean([geo.apply(geo.invert(T), k) for T, k in zip(frames, keypoints)], axis=0)
        frames = np.array([geo.fit_rigid(shape, k) for k in keypoints]) @ wrist_frame(shape)
    return frames


def grasp_composed(object_poses: np.ndarray, hand_frames: np.ndarray, tracked: np.ndarray,
                   agree: float = AGREE) -> np.ndarray:
    """The held hand's poses as the object's composed with the mean grasp (over the ``tracked``
    frames whose grasp lies within ``agree`` of the median); the hand's own where the object was
    not tracked."""
    grasps = np.array([geo.invert(T_obj) @ T_hand for T_obj, T_hand in zip(object_poses, hand_frames)])
    median = np.median(grasps[tracked, :3, 3] if tracked.any() else grasps[:, :3, 3], axis=0)
    near = tracked & (np.linalg.norm(grasps[:, :3, 3] - median, axis=1) <= agree)
    hands = object_poses @ geo.mean_pose(grasps[near] if near.any() else grasps)
    hands[~tracked] = hand_frames[~tracked]
    return hands


def held_hand(object_poses: np.ndarray, hand_frames: np.ndarray, tracked: np.ndarray, eye: np.ndarray,
              agree: float = AGREE) -> np.ndarray:
    """The hand's poses (N, 4, 4) over consecutive frames where it holds the object: its own
    estimates ``hand_frames`` (from :func:`rigid_grip`) and :func:`grasp_composed` arbitrated,
    combined, then smoothed (rotations with the second-order penalty, ranges from the camera at
    ``eye``)."""
    if len(hand_frames) < 3:
        return np.array(hand_frames, dtype=float)
    A, B = arbitrate(grasp_composed(object_poses, hand_frames, tracked, agree), hand_frames, agree)
    return smooth_ranges(smooth_rotations(combine(A, B), HELD_ROTATION_ORDER), eye)


def free_hand(hand_frames: np.ndarray, free: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """``hand_frames`` (N, 4, 4) with each run of ``free`` frames (N,; the hand holds nothing)
    smoothed: rotations with the first-order penalty, ranges from the camera at ``eye``."""
    out = np.array(hand_frames, dtype=float)
    for run in segments(free):
        out[run] = smooth_ranges(smooth_rotations(out[run], FREE_ROTATION_ORDER), eye)
    return out
