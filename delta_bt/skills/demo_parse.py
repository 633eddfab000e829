"""Parsing a demonstration into object and end-effector trajectories (the paper's pipeline).

Per frame: stereo depth (the configured estimator) -> the object's points (classical segmentation
in the first frame, then the points near the tracked model) -> object pose tracking -> hand
keypoints made metric with the stereo depth -> the paper's wrist frame. Then: trajectories in the
action's reference frame (pick: the initial object pose; place: the final one; pour: the target
container's pose), ending where the skill does (a pick at the grasp, a place at the release),
subsampled every 2 cm or 5 degrees, and smoothed.

Hand scale correction: a hand detector gives pixel keypoints and wrist-relative 3D keypoints of
unknown scale. Each keypoint's pixel is back-projected with the depth map (median of a 5 x 5
window, pushed one finger radius further along the ray to the finger's axis); a scale and
translation then fit the detector's relative skeleton to those points (a median start, then
least squares over the keypoints within 8 mm of the fit: occluded keypoints read the occluder),
and the fitted skeleton is the metric hand.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from delta_bt import geometry as geo
from delta_bt.perception.cloud import depth_to_points
from delta_bt.perception.depth import PerceptionError, make_depth_estimator
from delta_bt.perception.pose import MeshPoseEstimator, PoseEstimate
from delta_bt.perception.segmentation import ClassicalSegmenter
from delta_bt.skills.smoothing import smooth, subsample
from delta_bt.world.demonstration import Demonstration, HandObservation
from delta_bt.world.hand import FINGERS, T_HAND_TOOL, WRIST, wrist_frame
from delta_bt.world.interfaces import StereoFrame
from delta_bt.world.objects import load_catalogue

FINGER_RADIUS = 0.008
SUPPORT_TOLERANCE = 0.015  # m: points this close to the table plane belong to it (3 sigma of the depth noise)
MAX_LOST_FRACTION = 0.2  # of the frames in which the object may be lost (its pose held)
HAND_CLEARANCE = 0.012  # m: points this close to the hand's bones belong to the hand
OUTLIER = 0.008  # m: keypoints farther from the fit are occluded (by fingers, the object)


def _along_bones(keypoints: np.ndarray, samples: int = 4) -> np.ndarray:
    """Points along the hand's bones (wrist to each finger's joints)."""
    out = [keypoints]
    for joints in FINGERS.values():
        chain = (WRIST, *joints)
        for a, b in itertools.pairwise(chain):
            s = np.linspace(0.0, 1.0, samples + 2)[1:-1, None]
            out.append(keypoints[a] + s * (keypoints[b] - keypoints[a]))
    return np.vstack(out)
REFERENCES = {"pick": "initial object pose", "place": "final object pose", "pour": "target container pose"}


@dataclass(frozen=True)
class ParseConfig:
    """Parser settings (m, rad)."""

    depth: str = "auto"  # "auto": the recorded camera depth when there is one, else "sgbm"
    subsample_distance: float = 0.02
    subsample_angle: float = np.radians(5.0)
    smooth_position: float = 0.003
    smooth_angle: float = np.radians(1.0)
    denoise_position: float = 0.01
    denoise_angle: float = np.radians(4.0)
    gate: float = 0.02


@dataclass(frozen=True, eq=False)
class ParsedDemo:
    """The result: kept times (s), ``T_ref_obj`` and ``T_ref_ee`` (K, 4, 4), and the per-frame
    estimates in the table frame (``object_poses``, ``hand_frames``; N, 4, 4)."""

    skill: str
    object: str
    reference: str
    times: np.ndarray
    T_ref_obj: np.ndarray
    T_ref_ee: np.ndarray
    object_poses: np.ndarray
    hand_frames: np.ndarray
    T_table_ref: np.ndarray
    parameters: dict = field(default_factory=dict)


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


def _measured(hand: HandObservation, depth: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame points of the keypoints whose pixels have depth, and their indices."""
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
        point = ray * float(np.median(window))
        measured.append(point + ray / np.linalg.norm(ray) * FINGER_RADIUS)
        used.append(k)
    return np.array(measured).reshape(-1, 3), np.array(used, dtype=int)


def metric_hand(hand: HandObservation, depth: np.ndarray, K: np.ndarray, T_table_cam: np.ndarray,
                ) -> np.ndarray | None:
    """21 keypoints (table frame, m) of a detected hand, scaled and placed with the depth map: a
    scale and translation of the detector's skeleton fitted to the measured keypoints, robustly
    started and refined by least squares over the keypoints within ``OUTLIER`` of the fit."""
    measured, used = _measured(hand, depth, K)
    if len(used) < 6:
        return None
    relative = hand.xyz[used]
    # Robust start (keypoints hidden behind the object or other fingers read the occluder's depth):
    # scale from the median ratio of pairwise distances, translation from the median offset.
    i, j = np.triu_indices(len(used), 1)
    ratio = np.linalg.norm(measured[i] - measured[j], axis=1) / np.maximum(
        np.linalg.norm(relative[i] - relative[j], axis=1), 1e-9)
    s = float(np.median(ratio))
    t = np.median(measured - s * relative, axis=0)
    for _ in range(5):  # then least squares on the consistent keypoints
        keep = np.linalg.norm(s * relative + t - measured, axis=1) < OUTLIER
        if keep.sum() < 6:
            break
        r0, m0 = relative[keep].mean(axis=0), measured[keep].mean(axis=0)
        s = float(np.sum((relative[keep] - r0) * (measured[keep] - m0)) / np.sum((relative[keep] - r0) ** 2))
        t = m0 - s * r0
    return geo.apply(T_table_cam, s * hand.xyz + t)


def parse_demonstration(directory, config: ParseConfig = ParseConfig(),
                        progress: Callable[[int, int], None] | None = None) -> ParsedDemo:
    """Parse the demonstration folder ``directory``."""
    demo = Demonstration(directory)
    catalogue = load_catalogue()
    meta = demo.meta
    if meta.object not in catalogue:
        raise PerceptionError(f"the demonstrated object '{meta.object}' is not in the mesh database; known: "
                              f"{', '.join(sorted(catalogue))}")
    model = catalogue[meta.object]
    depth_name = config.depth if config.depth != "auto" else ("raw" if demo.has_depth else "sgbm")
    estimator_depth = make_depth_estimator(depth_name)
    pose = MeshPoseEstimator(seed=0)
    rng = np.random.default_rng(0)
    K = demo.camera.K
    T_table_cam = demo.T_table_camera
    object_poses, hand_frames, container_pose, lost = [], [], None, []
    for i in range(len(demo)):
        left, right = demo.images(i)
        frame_cam = StereoFrame(left, right, np.eye(4), K, demo.camera.baseline, meta.timestamps[i], demo.depth(i))
        depth = estimator_depth.estimate(frame_cam)
        if T_table_cam is None:
            T_table_cam = geo.invert(geo.invert(fit_table_frame(depth_to_points(depth, K, np.eye(4), stride=4), rng)))
        frame = StereoFrame(left, right, T_table_cam, K, demo.camera.baseline, meta.timestamps[i])
        cloud = depth_to_points(depth, K, T_table_cam)
        cloud = cloud[cloud[:, 2] > SUPPORT_TOLERANCE]  # the table is not the object
        hand = demo.hands[i]
        keypoints = metric_hand(hand, depth, K, T_table_cam) if hand is not None else None
        if keypoints is not None:  # nor is the hand holding it
            cloud = cloud[cKDTree(_along_bones(keypoints)).query(cloud)[0] > HAND_CLEARANCE]
        if i == 0:
            # A held object's cluster includes the hand: accept a looser size match.
            mask = ClassicalSegmenter(support_z=0.0, centre_weight=0.0, max_cost=1.5, ambiguity_margin=0.0).mask(
                frame, depth, meta.object, model)
            if mask is None:
                raise PerceptionError(f"{directory}: the '{meta.object}' is not found in the first frame")
            points = depth_to_points(depth, K, T_table_cam, mask)
            points = points[points[:, 2] > SUPPORT_TOLERANCE]
            if keypoints is not None:
                points = points[cKDTree(_along_bones(keypoints)).query(points)[0] > HAND_CLEARANCE]
            support = 0.0 if meta.skill == "pick" else None
            estimate = pose.estimate(model, points, T_table_cam, support_z=support, depth=depth, K=K)
            if meta.skill == "pour":
                container_pose = _locate(catalogue[meta.target_object], frame, depth, pose, T_table_cam, K)
        else:
            samples = geo.apply(object_poses[-1], pose._model(model)[0])
            near = cKDTree(samples).query(cloud, distance_upper_bound=config.gate)[0] < config.gate
            estimate = pose.track(model, cloud[near], object_poses[-1], T_table_cam)
        if not estimate.ok:
            if i == 0:
                raise PerceptionError(f"{directory}: frame 0: {estimate.reason}")
            lost.append(i)  # the object is hidden (by the hand, or out of view): hold its last pose
            estimate = PoseEstimate(object_poses[-1], 0.0)
        object_poses.append(estimate.T_base_object)
        hand_frames.append(wrist_frame(keypoints) if keypoints is not None else
                           (hand_frames[-1] if hand_frames else np.full((4, 4), np.nan)))
        if progress is not None:
            progress(i + 1, len(demo))
    if len(lost) > MAX_LOST_FRACTION * len(demo):
        raise PerceptionError(f"{directory}: the object was lost in {len(lost)} of {len(demo)} frames "
                              f"(first: {lost[0]}); at most {MAX_LOST_FRACTION:.0%} may be")
    object_poses, hand_frames = np.array(object_poses), np.array(hand_frames)
    if np.isnan(hand_frames).any():
        raise PerceptionError(f"{directory}: no hand keypoints in the first frames; a hand detector is needed "
                              "(hand_keypoints.json)")
    # The detector's keypoints are noisy frame to frame: denoise the dense hand trajectory first.
    hand_frames = smooth(hand_frames, config.denoise_position, config.denoise_angle)
    T_ref = {"pick": object_poses[0], "place": object_poses[-1], "pour": container_pose}[meta.skill]
    inv = geo.invert(T_ref)
    T_ref_ee = np.einsum("ij,njk->nik", inv, hand_frames @ T_HAND_TOOL)
    T_ref_obj = np.einsum("ij,njk->nik", inv, object_poses)
    end = skill_end(meta.skill, object_poses)
    kept = subsample(T_ref_ee[:end + 1], config.subsample_distance, config.subsample_angle)
    return ParsedDemo(meta.skill, meta.object, REFERENCES[meta.skill], np.array(meta.timestamps)[kept],
                      T_ref_obj[kept], smooth(T_ref_ee[kept], config.smooth_position, config.smooth_angle),
                      object_poses, hand_frames, T_ref,
                      {"depth": depth_name, "subsample_m": config.subsample_distance,
                       "subsample_deg": round(float(np.degrees(config.subsample_angle)), 6),
                       "smooth_tolerance_m": config.smooth_position,
                       "smooth_tolerance_deg": round(float(np.degrees(config.smooth_angle)), 6),
                       "lost_frames": lost, "reference_object": meta.target_object or meta.object})


def skill_end(skill: str, object_poses: np.ndarray, moved: float = 0.005) -> int:
    """The frame a skill's trajectory ends at: a pick at the grasp (the last frame before the object
    starts to move), a place at the release (the first frame the object reaches its final pose),
    a pour at the end of the recording."""
    start, final = object_poses[0, :3, 3], object_poses[-1, :3, 3]
    if skill == "pick":
        moving = np.flatnonzero(np.linalg.norm(object_poses[:, :3, 3] - start, axis=1) > moved)
        return int(moving[0]) - 1 if len(moving) and moving[0] > 0 else len(object_poses) - 1
    if skill == "place":
        arrived = np.flatnonzero(np.linalg.norm(object_poses[:, :3, 3] - final, axis=1) <= moved)
        return int(arrived[0]) if len(arrived) else len(object_poses) - 1
    return len(object_poses) - 1


def _locate(model, frame: StereoFrame, depth: np.ndarray, pose: MeshPoseEstimator, T_table_cam: np.ndarray,
            K: np.ndarray) -> np.ndarray:
    mask = ClassicalSegmenter(support_z=0.0, centre_weight=0.0, ambiguity_margin=0.0).mask(frame, depth,
                                                                                           model.name, model)
    if mask is None:
        raise PerceptionError(f"the pour target '{model.name}' is not found in the first frame")
    estimate = pose.estimate(model, depth_to_points(depth, K, T_table_cam, mask), T_table_cam, support_z=0.0,
                             depth=depth, K=K)
    if not estimate.ok:
        raise PerceptionError(f"the pour target '{model.name}': {estimate.reason}")
    return estimate.T_base_object
