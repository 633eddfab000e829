"""Following a demonstrated object through a recording: at rest on the table, or carried by the hand.

A skill demonstration moves one object with one hand. The object is either **at rest** (a pick's
object before the grasp, a place's after the release) or **held**, moving rigidly with the hand
(after the grasp, up to the release, through a whole pour). With ``R`` the rest pose (table frame),
``H_t`` the hand's pose in frame ``t`` and ``k`` the frame the hand holds the object at rest, the
grasp is ``G = H_k^-1 R`` and the object's pose in frame ``t`` is

* pick (``k`` = the last frame at rest): ``R`` for ``t <= k``, ``H_t G`` after;
* place (``k`` = the first frame at rest): ``H_t G`` for ``t < k``, ``R`` from then on;
* pour (always held): ``H_t G``, ``G`` from one estimate of the held object.

``k`` is chosen where the whole recording agrees best with this model: the sum over the frames of a
per-frame ``score(t, T_table_object)``. For a transparent object, whose depth (a learned stereo
network's on glass, mixed with the background seen through it) cannot be tracked point by point,
the score is how well the object's silhouette at that pose overlaps the image's transparent pixels
(intersection over union, outside the hand, which is in front); the outline of glass is more
certain than its depth (FoundationPose likewise tracks by rendering and comparing). For an opaque
object it is how near the pose lies to the one tracked from the depth.

The rigid-grasp model fixes the held object's pose to the hand's, whose keypoints are opaque and well
measured, so the object's track cannot drift; a grasp that slips in the hand is outside the model.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import cv2
import numpy as np

from delta_bt import geometry as geo
from delta_bt.perception.pose import silhouette
from delta_bt.skills.smoothing import whittaker_series
from delta_bt.world.hand import BONES, FINGER_RADIUS

#: How far (m) a pose may lie from the tracked one before an opaque object's score stops falling.
OPAQUE_SCORE_RANGE = 0.02
#: Search of a held object's grasp translation (m): (step, half-width) per pass, each axis of the hand frame.
GRASP_PASSES = ((0.01, 0.04), (0.004, 0.012), (0.001, 0.003))
#: Search of one frame's pose about its prediction: (rotation step, half-width) in rad and
#: (translation step, half-width) in m per pass.
OUTLINE_PASSES = ((np.radians(2.0), np.radians(6.0), 0.002, 0.006), (np.radians(0.5), np.radians(1.5), 0.0005, 0.0015))


def hand_pixels(keypoints_cam: np.ndarray, K: np.ndarray, shape: tuple[int, int], grow_px: int = 2,
                samples: int = 8) -> np.ndarray:
    """The pixels (bool, ``shape``) of a hand's bones, each a capsule of :data:`FINGER_RADIUS` around
    the segment between its keypoints (``keypoints_cam``: 21 x 3, m, the left camera's optical
    frame), grown by ``grow_px`` px (the detector's keypoints are a few pixels off)."""
    out = np.zeros(shape, np.uint8)
    k = np.asarray(keypoints_cam, dtype=float)
    s = np.linspace(0.0, 1.0, samples)[:, None, None]
    points = (k[BONES[:, 0]] + s * (k[BONES[:, 1]] - k[BONES[:, 0]])).reshape(-1, 3)
    points = points[points[:, 2] > 0.05]
    u = K[0, 0] * points[:, 0] / points[:, 2] + K[0, 2]
    v = K[1, 1] * points[:, 1] / points[:, 2] + K[1, 2]
    radius = np.ceil(K[0, 0] * FINGER_RADIUS / points[:, 2]).astype(int) + grow_px
    h, w = shape
    for ui, vi, r in zip(u, v, radius):
        if -r <= ui < w + r and -r <= vi < h + r:
            cv2.circle(out, (round(float(ui)), round(float(vi))), int(r), 1, -1)
    return out.astype(bool)


def held_glass(glass: np.ndarray, hand: np.ndarray, reach_px: int = 6, min_pixels: int = 200) -> np.ndarray | None:
    """The glass a hand holds: of the transparent pixels ``glass`` outside the ``hand``'s, the largest
    connected region within ``reach_px`` px of the hand (at least ``min_pixels``), or None."""
    _, labels, stats, _ = cv2.connectedComponentsWithStats((glass & ~hand).astype(np.uint8), connectivity=8)
    near = cv2.dilate(hand.astype(np.uint8), np.ones((2 * reach_px + 1,) * 2, np.uint8)).astype(bool)
    touching = [label for label in np.unique(labels[near & (labels > 0)])
                if stats[label, cv2.CC_STAT_AREA] >= min_pixels]
    if not touching:
        return None
    return labels == max(touching, key=lambda label: stats[label, cv2.CC_STAT_AREA])


def upright_in_hand(mask: np.ndarray, hand_origin: np.ndarray, K: np.ndarray, T_table_cam: np.ndarray,
                    height: float) -> np.ndarray:
    """A first guess ``T_table_object`` of an upright held object of ``height`` (m) whose image region
    is ``mask``: its centre on the ray through the region's centroid, as far from the camera as the
    hand's origin (``hand_origin``, table frame: the midpoint of the pinching fingertips, on the
    object), its base half the height below. Depth on glass in the air (nothing behind it but the
    room) says little; the hand that holds it is opaque."""
    rows, cols = np.nonzero(mask)
    ray = T_table_cam[:3, :3] @ np.array([(cols.mean() - K[0, 2]) / K[0, 0], (rows.mean() - K[1, 2]) / K[1, 1], 1.0])
    eye = T_table_cam[:3, 3]
    centre = eye + ray / np.linalg.norm(ray) * float(np.linalg.norm(np.asarray(hand_origin) - eye))
    return geo.transform(t=centre - (0.0, 0.0, height / 2))


def silhouette_score(samples: np.ndarray, mask: np.ndarray, hidden: np.ndarray, K: np.ndarray,
                     T_table_cam: np.ndarray) -> Callable[[np.ndarray], float]:
    """A frame's score of an object pose (``T_table_object`` -> [0, 1]): the intersection over union
    of its silhouette (the model's surface ``samples`` projected) with ``mask`` (the frame's pixels of
    the object's kind, e.g. transparent), both outside the ``hidden`` pixels (the hand in front)."""
    visible = mask & ~hidden
    shape = mask.shape

    def score(T_table_object: np.ndarray) -> float:
        seen = silhouette(samples, T_table_object, K, T_table_cam, shape, (0, 0, *shape)) & ~hidden
        union = int((seen | visible).sum())
        return float((seen & visible).sum() / union) if union else 0.0

    return score


def tracked_score(T_tracked: np.ndarray | None, scale: float = OPAQUE_SCORE_RANGE) -> Callable[[np.ndarray], float]:
    """A frame's score of an object pose against the pose tracked from the depth (``T_tracked``;
    None when the object was lost there, which scores every pose 0): 1 at it, falling linearly to 0
    at ``scale`` (m) from it and staying there (one bad frame cannot outweigh the rest)."""

    def score(T_table_object: np.ndarray) -> float:
        if T_tracked is None:
            return 0.0
        return 1.0 - min(float(np.linalg.norm(T_table_object[:3, 3] - T_tracked[:3, 3])) / scale, 1.0)

    return score


def rest_and_held(skill: str, T_rest: np.ndarray, hands: np.ndarray,
                  scores: Sequence[Callable[[np.ndarray], float]]) -> tuple[int, np.ndarray]:
    """``(k, T_table_object per frame)`` of a pick or place (see the module docstring): the frame
    ``k`` the object is at rest in the hand (a pick's last frame at rest, a place's first) that
    scores best over the recording, and the object's poses it implies. ``hands``: the hand's
    poses (N, 4, 4; table frame); ``scores``: one per frame."""
    n = len(hands)
    at_rest = np.array([scores[t](T_rest) for t in range(n)])
    best = (-np.inf, 0, None)
    for k in range(n):
        G = geo.invert(hands[k]) @ T_rest
        held = range(k + 1, n) if skill == "pick" else range(k)
        poses = np.repeat(T_rest[None], n, axis=0)
        for t in held:
            poses[t] = hands[t] @ G
        rest_frames = np.arange(k + 1) if skill == "pick" else np.arange(k, n)
        total = float(at_rest[rest_frames].sum()) + sum(scores[t](poses[t]) for t in held)
        if total > best[0]:
            best = (total, k, poses)
    return best[1], best[2]


def held_throughout(T_first: np.ndarray, hands: np.ndarray, scores: Sequence[Callable[[np.ndarray], float]],
                    passes: tuple[tuple[float, float], ...] = GRASP_PASSES) -> np.ndarray:
    """The object's poses (N, 4, 4) when the hand holds it through the whole recording (a pour): its
    grasp ``G = H_0^-1 T_first`` from the first frame's estimate ``T_first``, the grasp's translation
    then moved (in the passes of ``passes``: each axis of the grasp frame in turn, twice) to where the
    frames' ``scores`` sum highest; as the hand turns the object, its outline constrains every axis."""
    G = geo.invert(hands[0]) @ T_first

    def total(grasp: np.ndarray) -> float:
        return sum(score(H @ grasp) for H, score in zip(hands, scores))

    best, best_total = G, total(G)
    for step, half in passes:  # coordinate descent: each axis in turn, twice
        offsets = np.arange(-half, half + step / 2, step)
        for axis in (0, 1, 2) * 2:
            centre = best.copy()
            for offset in offsets:
                candidate = centre.copy()
                candidate[:3, 3] += centre[:3, axis] * offset
                value = total(candidate)
                if value > best_total:
                    best, best_total = candidate, value
    return np.array([H @ best for H in hands])


def refine_by_outline(T_table_object: np.ndarray, score: Callable[[np.ndarray], float], T_table_cam: np.ndarray,
                      centre_height: float, passes: tuple = OUTLINE_PASSES) -> np.ndarray:
    """One frame's object pose refined to its outline: turned about the table's three axes through
    its centre (``centre_height`` m above its origin, along its axis) and moved across the view (along
    the camera's x and y axes; along the view the outline hardly changes), one coordinate at a time,
    in the passes of ``passes``, to where the frame's ``score`` is highest. The hand's keypoints give a
    held object's rotation to a few degrees; its outline, seen whole, to a fraction of one."""
    best, best_score = T_table_object, score(T_table_object)
    for angle_step, angle_half, step, half in passes:
        for axis in range(5):
            centre = best.copy()
            pivot = centre[:3, 3] + centre[:3, 2] * centre_height
            if axis < 3:
                values = np.arange(-angle_half, angle_half + angle_step / 2, angle_step)
            else:
                values = np.arange(-half, half + step / 2, step)
            for value in values:
                if axis < 3:
                    R = geo.rotvec_to_matrix(np.eye(3)[axis] * value)
                    candidate = geo.transform(t=pivot) @ geo.transform(R) @ geo.transform(t=-pivot) @ centre
                else:
                    candidate = centre.copy()
                    candidate[:3, 3] += T_table_cam[:3, axis - 3] * value
                value_score = score(candidate)
                if value_score > best_score:
                    best, best_score = candidate, value_score
    return best


def fit_table_frame(points_cam: np.ndarray, rng: np.random.Generator, iterations: int = 200) -> np.ndarray:
    """``T_table_camera`` from the dominant plane of camera-frame points (RANSAC), z up towards the camera."""
    best, best_count = None, -1
    for _ in range(iterations):
        a, b, c = points_cam[rng.choice(len(points_cam), 3, replace=False)]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-9:
            continue
        n /= np.linalg.norm(n)
        count = int(np.sum(np.abs((points_cam - a) @ n) < 0.005))
        if count > best_count:
            best, best_count = (n, a), count
    n, a = best
    if n @ (-a) < 0:  # the camera (origin) is above the table
        n = -n
    x = np.cross([0.0, 1.0, 0.0], n)
    x /= np.linalg.norm(x)
    R_cam_table = np.column_stack([x, np.cross(n, x), n])
    origin = -(a @ n) * n * 0 + a - (a @ n) * n * 0  # a point on the plane
    T_cam_table = geo.transform(R_cam_table, origin)
    return geo.invert(T_cam_table)


def steady_spin(object_poses: np.ndarray, tool_frames: np.ndarray, weight: float) -> np.ndarray:
    """A held symmetric object's poses (N, 4, 4) with a spin about its own axis that tracking
    cannot see chosen to move with the object: each frame's rotation is the previous one's turned
    by the smallest rotation between their axes, then spun so that its x axis follows the hand's
    approach axis (the tool frames' z), smoothed over the frames (a Whittaker smoother of
    ``weight``: the hand's per-frame rotation is noisy, the object's spin is not)."""
    out = np.array(object_poses, dtype=float)
    for i in range(1, len(out)):
        out[i, :3, :3] = geo.rotation_between(out[i - 1, :3, 2], object_poses[i, :3, 2]) @ out[i - 1, :3, :3]
    approach = np.einsum("nji,nj->ni", out[:, :3, :3], tool_frames[:, :3, 2])  # in each object frame
    spin = whittaker_series(np.unwrap(np.arctan2(approach[:, 1], approach[:, 0])), weight)
    out[:, :3, :3] = np.array([R @ geo.rot_z(angle) for R, angle in zip(out[:, :3, :3], spin)])
    return out


def held_frames(skill: str, end: int, frames: int) -> np.ndarray:
    """Which of the ``frames`` the hand holds the object in (a mask): a pick's from the grasp on, a
    place's up to the release, all of a pour's (``end``: the end frame, see
    :data:`delta_bt.skills.demo_parse.REFERENCES`)."""
    index = np.arange(frames)
    return {"pick": index >= end, "place": index <= end, "pour": index >= 0}[skill]


def opaque_end(skill: str, object_poses: np.ndarray, hand_frames: np.ndarray, tracked: list) -> int:
    """An opaque object's end frame (see
    :data:`delta_bt.skills.demo_parse.REFERENCES`): where the tracked poses best fit the
    object at rest (the mean of its first three poses in a pick, its last three in a place), then
    moving with the hand (:func:`delta_bt.skills.demo_track.rest_and_held`); a pour's last frame."""
    if skill == "pour":
        return len(object_poses) - 1
    T_rest = geo.mean_pose(object_poses[:3] if skill == "pick" else object_poses[-3:])
    end, _ = rest_and_held(skill, T_rest, hand_frames, [tracked_score(T) for T in tracked])
    return end
