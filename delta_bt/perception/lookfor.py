"""LookFor: from the current camera view, the named object's pose with a confidence, or why not.

Capture -> depth (the configured estimator) -> segmentation -> points -> 6D pose. The whole
view's point cloud comes back too, for the collision map (the paper builds it during LookFor,
when the camera sees the workspace best).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from delta_bt import geometry as geo
from delta_bt.perception.cloud import depth_to_points, veil_pixels
from delta_bt.perception.depth import DepthEstimator
from delta_bt.perception.pose import PoseEstimate
from delta_bt.perception.segmentation import Segmenter
from delta_bt.world.interfaces import CameraInterface
from delta_bt.world.objects import ObjectModel

#: Below this confidence a pose is reported as a failure ("low score").
MIN_CONFIDENCE = 0.5
#: Fewer mask pixels than this and the object counts as not visible.
MIN_PIXELS = 50


@dataclass(frozen=True)
class LookForResult:
    """The object's pose (``T_base_object``) and confidence, or the reason it was not found; the
    view's point cloud (base frame) and depth either way; ``others``: the cloud less the object's
    mask (the rest of the view; the whole cloud without a mask)."""

    name: str
    pose: np.ndarray | None
    confidence: float
    reason: str
    cloud: np.ndarray
    depth: np.ndarray
    mask: np.ndarray | None
    others: np.ndarray | None = None

    @property
    def found(self) -> bool:
        """Whether the pose is usable."""
        return self.pose is not None


def expected_box(model: ObjectModel, T_base_object: np.ndarray, radius: float, K: np.ndarray,
                 T_base_cam: np.ndarray, shape: tuple[int, int]) -> tuple[int, int, int, int]:
    """The pixel box (u0, v0, u1, v1) that covers ``model`` standing at ``T_base_object`` moved by up
    to ``radius`` (m) in any horizontal direction, in the image (``shape``) of the camera at
    ``T_base_cam`` with intrinsics ``K``, clipped to the image."""
    vertices = np.asarray(model.mesh.vertices)
    step = [geo.transform(t=[radius * np.cos(a), radius * np.sin(a), 0.0]) for a in np.linspace(0, 2 * np.pi, 9)[:-1]]
    cam = np.vstack([geo.apply(geo.invert(T_base_cam) @ S @ T_base_object, vertices) for S in step])
    cam = cam[cam[:, 2] > 1e-3]
    if not len(cam):
        return 0, 0, 0, 0
    u = K[0, 0] * cam[:, 0] / cam[:, 2] + K[0, 2]
    v = K[1, 1] * cam[:, 1] / cam[:, 2] + K[1, 2]
    h, w = shape
    return (int(np.clip(np.floor(u.min()), 0, w)), int(np.clip(np.floor(v.min()), 0, h)),
            int(np.clip(np.ceil(u.max()) + 1, 0, w)), int(np.clip(np.ceil(v.max()) + 1, 0, h)))


def look_for(camera: CameraInterface, name: str, model: ObjectModel, depth: DepthEstimator, segmenter: Segmenter,
             pose_estimator, support_z: float | None = None, min_confidence: float = MIN_CONFIDENCE,
             own=None, expect: tuple[np.ndarray, float] | None = None) -> LookForResult:
    """Find ``name`` (mesh ``model``) in the current view: one capture, its depth, the mask of
    ``name`` and its pose. ``own(frame, depth)`` gives (the pixels the robot knows hide the scene
    in the left image: the object it holds; the pixels whose depth it knows is wrong: those the held
    object hides from the right camera only), either None: both are left out of the depth (so of the
    cloud), the first also of the mask, where the object may stand behind them. ``expect`` = (pose, radius
    in m): where the robot expects the object, within that distance across the support; the
    segmenter is prompted with the box that covers it (:func:`expected_box`)."""
    frame = camera.capture()
    depth_map = depth.estimate(frame)
    ignore, depthless = own(frame, depth_map) if own is not None else (None, None)
    for drop in (ignore, depthless):  # the robot's own pixels are neither the object nor the scene
        if drop is not None:
            depth_map = np.where(drop, np.nan, depth_map)
    scene = np.where(veil_pixels(depth_map), np.nan, depth_map)  # the view's cloud: no veil at depth steps
    cloud = depth_to_points(scene, frame.K, frame.T_base_left, stride=2)
    roi = None if expect is None else expected_box(model, expect[0], expect[1], frame.K, frame.T_base_left,
                                                   depth_map.shape)
    mask = segmenter.mask(frame, depth_map, name, model, hidden=ignore, roi=roi)
    if mask is not None and ignore is not None:
        mask = mask & ~ignore
    if mask is None or mask.sum() < MIN_PIXELS:
        why = getattr(segmenter, "last_reason", "") or f"'{name}' is not visible from here"
        return LookForResult(name, None, 0.0, why, cloud, depth_map, mask)
    points = depth_to_points(depth_map, frame.K, frame.T_base_left, mask)
    estimate: PoseEstimate = pose_estimator.estimate(model, points, frame.T_base_left, support_z=support_z,
                                                     depth=depth_map, K=frame.K, mask=mask, hidden=ignore)
    others = depth_to_points(np.where(mask, np.nan, scene), frame.K, frame.T_base_left, stride=2)
    if not estimate.ok:
        return LookForResult(name, None, 0.0, estimate.reason, cloud, depth_map, mask, others)
    if estimate.confidence < min_confidence:
        return LookForResult(name, None, estimate.confidence,
                             f"low score: the best pose of '{name}' explains {estimate.confidence:.0%} of its points "
                             f"(at least {min_confidence:.0%} needed)", cloud, depth_map, mask, others)
    return LookForResult(name, estimate.T_base_object, estimate.confidence, "", cloud, depth_map, mask, others)


