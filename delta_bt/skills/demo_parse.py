"""Parsing a demonstration into object and end-effector trajectories (the paper's pipeline).

Per frame: stereo depth (by default the learned-stereo stand-in, as the paper parses with
FoundationStereo) -> hand keypoints made metric with the depth -> the object: an opaque one by
its depth (classical segmentation in the first frame, without the veil of depth steps, then the
points near the tracked model), a transparent one by its outline (the open-vocabulary segmenter's
mask where it rests on the table, then the image's transparent pixels in every frame: see
:mod:`delta_bt.skills.demo_track`) -> the paper's wrist frame. Then: trajectories in the
action's reference frame (pick: the initial object pose; place: the final one; pour: the target
container's pose), ending where the skill does (a pick at the grasp, its last frame at rest; a
place at the release, its first frame at rest: the frame where the recording best fits the object
at rest, then carried by the hand), subsampled every 2 cm or 5 degrees, and smoothed.

The hand is made metric by :mod:`delta_bt.skills.hand_fit`: per frame a scale and translation of
the detector's skeleton fitted to the depth map and the detected pixels (the scale held near the
earlier frames'); then, since a hand keeps its size, one scale for the whole recording and every
frame's translation are fitted together, and the keypoints are combined across their view rays
with the detected pixels. The detector's keypoints stay noisy from frame to frame (a few
millimetres and degrees), so (:mod:`delta_bt.skills.hand_track`): while the hand holds the object
(a pick from the grasp on, a place up to the release, a whole pour) its grip is rigid, so its
wrist frame is its mean shape's fitted to all 21 keypoints, and that pose is combined with the
object's (tracked, or refined to its outline) composed with the mean grasp; and the hand's
rotations and ranges along the camera's rays are smoothed by smoothers sized by the data.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from delta_bt import geometry as geo
from delta_bt.perception.cloud import depth_to_points, veil_pixels
from delta_bt.perception.depth import PerceptionError, SimLearnedStereo, make_depth_estimator
from delta_bt.perception.pose import MeshPoseEstimator, PoseEstimate
from delta_bt.perception.segmentation import ClassicalSegmenter
from delta_bt.perception.sim_open_vocab import SimOpenVocabSegmenter
from delta_bt.perception.stereo_net import transparency
from delta_bt.skills import hand_track
from delta_bt.skills.demo_track import (
    fit_table_frame,
    hand_pixels,
    held_frames,
    held_glass,
    held_throughout,
    opaque_end,
    refine_by_outline,
    rest_and_held,
    silhouette_score,
    steady_spin,
    upright_in_hand,
)
from delta_bt.skills.hand_fit import along_bones, fit_frame, recording_keypoints
from delta_bt.skills.smoothing import smooth, subsample
from delta_bt.world.demonstration import Demonstration
from delta_bt.world.hand import T_HAND_TOOL, wrist_frame
from delta_bt.world.interfaces import StereoFrame
from delta_bt.world.objects import load_catalogue
from delta_bt.world.scene import Fixture

SUPPORT_TOLERANCE = 0.015  # m: points this close to the table plane belong to it (3 sigma of the depth noise)
MAX_LOST_FRACTION = 0.2  # of the frames in which the object may be lost (its pose held)
HAND_CLEARANCE = 0.012  # m: points this close to the hand's bones belong to the hand
GLASS_PROBABILITY = SimLearnedStereo.GLASS_PROBABILITY  # a pixel is glass past this network probability
VEIL_PX = 2  # px: how far stereo smears a depth step (the learned-stereo model's edge bleeding)
#: px: the segmenter's support tolerance in disparity (:func:`delta_bt.perception.segmentation.surface_tolerance`):
#: none. The demonstration camera (fx 160 px, 0.74 m from the table) has 5 cm of depth per pixel of
#: disparity there, which would take the lower half of a mug; the parser removes the table itself
#: (SUPPORT_TOLERANCE).
DEMO_DISPARITY_PX = 0.0
HAND_GROW_PX = 4  # px: the hand's pixels around its fitted bones (keypoint noise and edge bleeding)
HELD_MAX_COST = 2.5  # the size-and-colour misfit a held object's cluster may have (a pick's on the table: 1.5)
#: The table, the support in the table frame (z = 0 its surface), as the segmenter knows fixtures.
TABLE = Fixture("table", "box", (4.0, 4.0, 0.02), geo.transform(t=(0.0, 0.0, -0.01)), (0.5, 0.5, 0.5, 1.0), True)


#: Each skill's reference frame. Its trajectory ends where the skill does: a pick at the grasp (its
#: last frame at rest), a place at the release (its first frame at rest), a pour at the last frame.
REFERENCES = {"pick": "initial object pose", "place": "final object pose", "pour": "target container pose"}


@dataclass(frozen=True)
class ParseConfig:
    """Parser settings (m, rad)."""

    #: The depth estimator: by default the paper's, learned stereo (FoundationStereo; its stand-in
    #: ``sim_learned_stereo`` here); "auto": the recorded camera depth when there is one, else "sgbm".
    depth: str = "sim_learned_stereo"
    subsample_distance: float = 0.02
    subsample_angle: float = np.radians(5.0)
    smooth_position: float = 0.001
    smooth_angle: float = np.radians(1.0)
    spin_weight: float = 20.0  # Whittaker weight of a held symmetric object's spin (see steady_spin)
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
    object_poses, hands, scales, container_pose, lost = [], [], [], None, []
    # a transparent object's, per frame: (frame, depth at a rest frame (the first, the last) else None,
    # the hand's pixels, the glass pixels)
    views = []
    for i in range(len(demo)):
        left, right = demo.images(i)
        frame_cam = StereoFrame(left, right, np.eye(4), K, demo.camera.baseline, meta.timestamps[i], demo.depth(i))
        depth = estimator_depth.estimate(frame_cam)
        if T_table_cam is None:
            T_table_cam = geo.invert(geo.invert(fit_table_frame(depth_to_points(depth, K, np.eye(4), stride=4), rng)))
        frame = StereoFrame(left, right, T_table_cam, K, demo.camera.baseline, meta.timestamps[i])
        cloud = depth_to_points(depth, K, T_table_cam)
        cloud = cloud[cloud[:, 2] > SUPPORT_TOLERANCE]  # the table is not the object
        # a held glass's pixels are not the hand's (the network tells them apart: the hand is opaque)
        glass = transparency(frame_cam) > GLASS_PROBABILITY if model.transparent else None
        hands.append(fit_frame(demo.hands[i], depth, K, scales, glass))
        keypoints = None
        if hands[-1] is not None:  # nor is the hand holding it
            hand, _, (s, t) = hands[-1]
            scales.append(s)
            keypoints = geo.apply(T_table_cam, s * hand.xyz + t)
            cloud = cloud[cKDTree(along_bones(keypoints)).query(cloud)[0] > HAND_CLEARANCE]
        if model.transparent:
            # Glass is followed by its outline, not its depth (see delta_bt.skills.demo_track).
            hidden = (hand_pixels(s * hand.xyz + t, K, depth.shape, HAND_GROW_PX) if keypoints is not None
                      else np.zeros(depth.shape, bool))  # the hand's pixels: in front of the object
            views.append((frame, depth if i in (0, len(demo) - 1) else None, hidden, glass))
        elif i == 0:
            estimate = _first_estimate(meta, model, frame, _without_veil(depth), pose, T_table_cam, K, keypoints)
            if not estimate.ok:
                raise PerceptionError(f"{directory}: frame 0: {estimate.reason}")
            object_poses.append(estimate.T_base_object)
        else:
            samples = geo.apply(object_poses[-1], pose._model(model)[0])
            near = cKDTree(samples).query(cloud, distance_upper_bound=config.gate)[0] < config.gate
            estimate = pose.track(model, cloud[near], object_poses[-1], T_table_cam)
            if not estimate.ok:
                lost.append(i)  # the object is hidden (by the hand, or out of view): hold its last pose
                estimate = PoseEstimate(object_poses[-1], 0.0)
            object_poses.append(estimate.T_base_object)
        if i == 0 and meta.skill == "pour":
            container_pose = _locate(catalogue[meta.target_object], frame, depth, pose, T_table_cam, K)
        if progress is not None:
            progress(i + 1, len(demo))
    if len(lost) > MAX_LOST_FRACTION * len(demo):
        raise PerceptionError(f"{directory}: the object was lost in {len(lost)} of {len(demo)} frames "
                              f"(first: {lost[0]}); at most {MAX_LOST_FRACTION:.0%} may be")
    if hands[0] is None and demo.hands[0] is None:
        raise PerceptionError(f"{directory}: no hand keypoints in the first frame; a hand detector is needed "
                              "(hand_keypoints.json)")
    if hands[0] is None:
        raise PerceptionError(f"{directory}: frame 0: fewer than 6 of the hand's keypoints have depth from the "
                              f"'{depth_name}' estimator; try another (raw, sgbm, completion)")
    keypoints = recording_keypoints(hands, K, T_table_cam)
    hand_frames = np.array([wrist_frame(k) for k in keypoints])
    if model.transparent:
        (object_poses, tracked_poses), end = _follow_glass(directory, meta, model, views, hand_frames, pose,
                                                           T_table_cam, K)
    else:
        object_poses = np.array(object_poses)
        tracked_poses = [None if i in lost else T for i, T in enumerate(object_poses)]
        end = opaque_end(meta.skill, object_poses, hand_frames, tracked_poses)
    # The detector's keypoints are noisy frame to frame. While the hand holds the object, the two
    # move as one: the hand's pose is also the tracked object's composed with the mean grasp (a
    # symmetric object's spin about its axis, which tracking cannot see, taken from the hand).
    held = held_frames(meta.skill, end, len(object_poses))
    grip = hand_track.rigid_grip(keypoints[held])  # a held grip does not change: the keypoints move as one
    if model.rotationally_symmetric:
        object_poses[held] = steady_spin(object_poses[held], grip @ T_HAND_TOOL, config.spin_weight)
    tracked = np.array([tracked_poses[i] is not None for i in np.flatnonzero(held)], bool)
    eye = T_table_cam[:3, 3]
    held_hand = hand_track.held_hand(object_poses[held], grip, tracked, eye)
    hand_frames = hand_track.free_hand(hand_frames, ~held, eye)
    hand_frames[held] = held_hand
    T_ref = {"pick": object_poses[0], "place": object_poses[-1], "pour": container_pose}[meta.skill]
    inv = geo.invert(T_ref)
    T_ref_ee = np.einsum("ij,njk->nik", inv, hand_frames @ T_HAND_TOOL)
    T_ref_obj = np.einsum("ij,njk->nik", inv, object_poses)
    kept = subsample(T_ref_ee[:end + 1], config.subsample_distance, config.subsample_angle)
    return ParsedDemo(meta.skill, meta.object, REFERENCES[meta.skill], np.array(meta.timestamps)[kept],
                      T_ref_obj[kept], smooth(T_ref_ee[kept], config.smooth_position, config.smooth_angle),
                      object_poses, hand_frames, T_ref,
                      {"depth": depth_name, "subsample_m": config.subsample_distance,
                       "subsample_deg": round(float(np.degrees(config.subsample_angle)), 6),
                       "smooth_tolerance_m": config.smooth_position,
                       "smooth_tolerance_deg": round(float(np.degrees(config.smooth_angle)), 6),
                       "lost_frames": lost, "reference_object": meta.target_object or meta.object})


def _without_veil(depth: np.ndarray) -> np.ndarray:
    """``depth`` (m) without the veil that stereo smears over depth steps
    (:func:`delta_bt.perception.cloud.veil_pixels`, :data:`VEIL_PX` wide), which would join the
    object's cluster to what lies behind it."""
    return np.where(veil_pixels(depth, radius=VEIL_PX), np.nan, depth)


def _first_estimate(meta, model, frame: StereoFrame, depth: np.ndarray, pose: MeshPoseEstimator,
                    T_table_cam: np.ndarray, K: np.ndarray, keypoints: np.ndarray | None) -> PoseEstimate:
    """An opaque object's pose in the first frame from its depth cluster (a held object's includes the
    hand: a looser size match), standing on the table in a pick."""
    held = meta.skill != "pick"  # in the air, in the hand: what is left of the hand widens its cluster
    mask = ClassicalSegmenter(support_z=0.0, centre_weight=0.0, max_cost=HELD_MAX_COST if held else 1.5,
                              ambiguity_margin=0.0, disparity_tolerance_px=DEMO_DISPARITY_PX).mask(
        frame, depth, meta.object, model)
    if mask is None:
        return PoseEstimate(None, 0.0, f"the '{meta.object}' is not found")
    points = depth_to_points(depth, K, T_table_cam, mask)
    points = points[points[:, 2] > SUPPORT_TOLERANCE]
    if keypoints is not None:
        points = points[cKDTree(along_bones(keypoints)).query(points)[0] > HAND_CLEARANCE]
    support = 0.0 if meta.skill == "pick" else None
    return pose.estimate(model, points, T_table_cam, support_z=support, depth=depth, K=K)


def _follow_glass(directory, meta, model, views: list, hand_frames: np.ndarray, pose: MeshPoseEstimator,
                  T_table_cam: np.ndarray, K: np.ndarray) -> tuple[tuple[np.ndarray, list], int]:
    """A transparent object's poses (N, 4, 4) with those refined to its outline (:func:`_outlined`),
    and the skill's end frame (see :data:`REFERENCES`), from its rest pose (the open-vocabulary
    segmenter's mask of it standing on the table: a pick's first frame, a place's last) or, in a
    pour, the first frame's estimate, and the hand (:mod:`delta_bt.skills.demo_track`)."""
    samples = pose._model(model)[0]
    scores = [silhouette_score(samples, glass, hidden, K, T_table_cam) for _, _, hidden, glass in views]
    if meta.skill == "pour":
        _, _, hidden, glass = views[0]
        mask = held_glass(glass, hidden)
        if mask is None:
            raise PerceptionError(f"{directory}: frame 0: no transparent region touches the hand")
        first = upright_in_hand(mask, hand_frames[0][:3, 3], K, T_table_cam, model.height)
        poses, end = held_throughout(first, hand_frames, scores), len(views) - 1
        return _outlined(poses, held_frames("pour", end, len(poses)), scores, T_table_cam, model), end
    rest = 0 if meta.skill == "pick" else len(views) - 1
    frame, depth, hidden, _ = views[rest]
    segmenter = SimOpenVocabSegmenter(fixtures=(TABLE,), seed=0)
    mask = segmenter.mask(frame, depth, meta.object, model, hidden=hidden)
    if mask is None:
        raise PerceptionError(f"{directory}: frame {rest}: {segmenter.last_reason}")
    mask &= ~hidden
    estimate = pose.estimate(model, depth_to_points(depth, K, T_table_cam, mask), T_table_cam, support_z=0.0,
                             depth=depth, K=K, mask=mask, hidden=~np.isfinite(depth))
    if not estimate.ok:
        raise PerceptionError(f"{directory}: frame {rest}: {estimate.reason}")
    end, poses = rest_and_held(meta.skill, estimate.T_base_object, hand_frames, scores)
    held = held_frames(meta.skill, end, len(poses)) & (np.arange(len(poses)) != end)
    return _outlined(poses, held, scores, T_table_cam, model), end


def _outlined(poses: np.ndarray, held: np.ndarray, scores: list, T_table_cam: np.ndarray, model
              ) -> tuple[np.ndarray, list]:
    """The ``held`` frames' poses refined to their outlines
    (:func:`delta_bt.skills.demo_track.refine_by_outline`): (the poses, per frame the refined pose
    or None), so that the hand takes its held pose from them as from an opaque object's track."""
    refined: list = [None] * len(poses)
    out = poses.copy()
    for t in np.flatnonzero(held):
        out[t] = refined[t] = refine_by_outline(poses[t], scores[t], T_table_cam, model.height / 2)
    return out, refined


def _locate(model, frame: StereoFrame, depth: np.ndarray, pose: MeshPoseEstimator, T_table_cam: np.ndarray,
            K: np.ndarray) -> np.ndarray:
    mask = ClassicalSegmenter(support_z=0.0, centre_weight=0.0, ambiguity_margin=0.0,
                              disparity_tolerance_px=DEMO_DISPARITY_PX).mask(frame, depth, model.name, model)
    if mask is None:
        raise PerceptionError(f"the pour target '{model.name}' is not found in the first frame")
    estimate = pose.estimate(model, depth_to_points(depth, K, T_table_cam, mask), T_table_cam, support_z=0.0,
                             depth=depth, K=K)
    if not estimate.ok:
        raise PerceptionError(f"the pour target '{model.name}': {estimate.reason}")
    return estimate.T_base_object
