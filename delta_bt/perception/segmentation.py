"""Object segmentation (a registry).

* ``sim_open_vocab``: SIMULATION: the stand-in for GroundingDINO + SAM with a calibrated error
  model (:mod:`delta_bt.perception.sim_open_vocab`); the default.
* ``classical``: support-plane removal and Euclidean clustering of the point cloud; clusters are
  matched to requested objects by size (footprint and height) and, for opaque objects, colour
  (hue of the cluster's pixels) against the mesh database, preferring clusters near the image
  centre (LookFor aims the camera at the target); two near-equal fits are reported as ambiguous.
* ``open_vocab``: the adapter for open-vocabulary detection plus SAM-style masks
  (GroundingDINO/YOLO-World + SAM); it needs their weights and says so when they are absent.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from delta_bt import geometry as geo
from delta_bt.errors import UnknownNameError
from delta_bt.perception.cloud import depth_to_points
from delta_bt.perception.depth import PerceptionError
from delta_bt.world.collision_map import behind_fixtures, fixture_distance
from delta_bt.world.interfaces import StereoFrame
from delta_bt.world.objects import ObjectModel


class Segmenter(ABC):
    """Finds the pixels of a named object in the left image."""

    name = ""

    @abstractmethod
    def mask(self, frame: StereoFrame, depth: np.ndarray, target: str, model: ObjectModel,
             hidden: np.ndarray | None = None, roi: tuple[int, int, int, int] | None = None) -> np.ndarray | None:
        """Boolean mask (H, W) of ``target`` (mesh ``model``) in ``frame``'s left image, given the
        depth estimated from it, or None when it is not seen. ``hidden`` marks the pixels the robot
        knows are its own (what it holds): the target may be behind them. ``roi`` is a box prompt,
        (u0, v0, u1, v1) px, where the robot expects the target: only a detection mostly inside it
        (:func:`in_roi`) is taken."""


#: A detection lies inside a region of interest when at least this share of its pixels does.
ROI_SHARE = 0.5


def in_roi(mask: np.ndarray, roi: tuple[int, int, int, int] | None) -> bool:
    """Whether at least :data:`ROI_SHARE` of ``mask``'s pixels lie in the box ``roi`` (u0, v0, u1,
    v1; px, the ends excluded); always with no box."""
    if roi is None:
        return True
    u0, v0, u1, v1 = (int(x) for x in roi)
    inside = int(mask[max(v0, 0):max(v1, 0), max(u0, 0):max(u1, 0)].sum())
    return inside >= ROI_SHARE * max(int(mask.sum()), 1)


def width_misfit(width: float, model) -> float:
    """How far (a fraction of the body's diameter) a cluster ``width`` m across the view lies outside
    what ``model`` may show from some side (:meth:`ObjectModel.widths_seen`: a mug 80 mm across
    shows 80 mm with its handle towards the camera, 116 mm with it sideways)."""
    least, most = model.widths_seen()
    return max(least - width, width - most, 0.0) / least


def lateral_width(points: np.ndarray, eye: np.ndarray) -> float:
    """How wide (m) the ``points`` (base frame) spread across the camera's view from ``eye``: their
    horizontal extent perpendicular to the view's direction, between the 1st and 99th percentiles.
    This is the width the image shows; along the view a cluster's depth spreads, at its edges most,
    where the stereo depth bleeds into the background behind it."""
    view = points[:, :2].mean(axis=0) - eye[:2]
    across = np.array([-view[1], view[0]]) / max(float(np.linalg.norm(view)), 1e-9)
    spread = points[:, :2] @ across
    return float(np.percentile(spread, 99) - np.percentile(spread, 1))


def surface_tolerance(z: np.ndarray, fx: float, baseline: float, floor: float, disparity_px: float) -> np.ndarray:
    """How far (m) a point seen at depth ``z`` (m, along the optical axis) may lie from the known
    surface it shows and still be taken as that surface: ``disparity_px`` of stereo disparity's worth
    of depth there, z^2 / (fx * baseline) per px (the error of stereo depth grows with the square of
    the distance: 1 px is 4.5 mm at 0.3 m and 12.4 mm at 0.5 m with fx 320 px and a 63 mm baseline),
    never less than ``floor``. Without a baseline (a depth sensor that is not stereo), ``floor``."""
    z = np.asarray(z, dtype=float)
    if baseline <= 0 or fx <= 0:
        return np.full(z.shape, floor)
    return np.maximum(floor, disparity_px * z ** 2 / (fx * baseline))


#: The top of a cluster is hidden where the pixels just above it show a surface this much (m) nearer.
HIDING_GAP = 0.03


def top_hidden(depth: np.ndarray, pixels: np.ndarray, K: np.ndarray | None = None,
               T_base_cam: np.ndarray | None = None, fixtures: tuple = (), rows: int = 6) -> bool:
    """Whether something in front hides the top of the cluster at ``pixels`` (N, 2; row, column):
    in most of its columns, of the ``rows`` pixels just above its highest, one shows a surface
    :data:`HIDING_GAP` nearer than the cluster's median depth, or one's ray to that depth passes
    through a known box fixture (a shelf board across a bottle's top, too near the camera for stereo
    to read). Its height is then a lower bound of the object's."""
    z = float(np.nanmedian(depth[pixels[:, 0], pixels[:, 1]]))
    columns = np.unique(pixels[:, 1])
    tops = np.array([pixels[pixels[:, 1] == u, 0].min() for u in columns])
    hidden = np.zeros(len(columns), bool)
    for k, (u, top) in enumerate(zip(columns, tops, strict=True)):
        above = depth[max(0, top - rows):top, u]
        hidden[k] = bool(np.any(above[np.isfinite(above)] < z - HIDING_GAP))
    if K is not None and T_base_cam is not None and fixtures:
        v = np.maximum(tops - rows // 2, 0).astype(float)
        cam = np.column_stack([(columns - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, np.full(len(v), z)])
        hidden |= behind_fixtures(geo.apply(T_base_cam, cam), T_base_cam[:3, 3], fixtures)
    return len(columns) > 0 and hidden.mean() > 0.5


def fixture_hidden(silhouette: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray, axis: np.ndarray,
                   fixtures: tuple) -> np.ndarray:
    """The pixels of ``silhouette`` (bool) that a known box fixture hides: their rays, taken to the
    depth of ``axis`` (base frame, m: the object's axis at half its height), pass through one first
    (a shelf's top board across a bottle's top)."""
    rows, cols = np.nonzero(silhouette)
    out = np.zeros(silhouette.shape, bool)
    if len(rows) == 0 or not fixtures:
        return out
    z = float((np.asarray(axis, float) - T_base_cam[:3, 3]) @ T_base_cam[:3, 2])
    cam = np.column_stack([(cols - K[0, 2]) / K[0, 0] * z, (rows - K[1, 2]) / K[1, 1] * z, np.full(len(rows), z)])
    behind = behind_fixtures(geo.apply(T_base_cam, cam), T_base_cam[:3, 3], fixtures)
    out[rows[behind], cols[behind]] = True
    return out


class ClassicalSegmenter(Segmenter):
    """Support removal and clustering; the cluster whose size (and, for an opaque object, colour)
    best fits the target's mesh wins.

    Args:
        support_z: height (m) of the support surface in the base frame, when no ``fixtures`` are
            known (points within ``plane_tolerance`` of it, or below, are removed).
        fixtures: the known environment (:class:`delta_bt.world.scene.Fixture`): points within
            ``plane_tolerance`` of one are removed, and a cluster's height is measured from the
            fixture top below it.
        disparity_tolerance_px: and farther away, points within this much stereo disparity's worth
            of depth of a fixture (:func:`surface_tolerance`): 1 px is about three standard
            deviations of the learned stereo's error field (``config/perception.yaml``); a shelf's
            floor seen 0.5 m away would otherwise leave points 6-15 mm above it, which join a
            bottle's cluster at its foot and make it twice as wide as the bottle. Off (0) by
            default: at 1 px the grocery check measured 93 % against 87 %, but "Pick up the mug."
            in the chemical lab at variation 0 then failed (the hand backing away from a mug
            located where it stands), not yet understood.
        cluster_gap: largest gap (m) between points of one cluster.
    """

    name = "classical"

    def __init__(self, support_z: float = 0.0, plane_tolerance: float = 0.006, cluster_gap: float = 0.012,
                 stride: int = 2, ambiguity_margin: float = 0.03, centre_weight: float = 0.5,
                 max_cost: float = 0.6, fixtures: tuple = (), disparity_tolerance_px: float = 0.0,
                 seed: int = 0) -> None:
        self.max_cost = max_cost
        self.disparity_tolerance_px = disparity_tolerance_px
        self.support_z = support_z
        self.fixtures = tuple(fixtures)
        self.ambiguity_margin = ambiguity_margin
        self.centre_weight = centre_weight
        self.last_reason = ""
        self.plane_tolerance = plane_tolerance
        self.cluster_gap = cluster_gap
        self.stride = stride

    def _support_below(self, cluster: np.ndarray) -> float:
        """The height (m) of the surface the cluster stands on: the highest fixture top under its
        centre and below its bottom, else ``support_z``."""
        centre = cluster[:, :2].mean(axis=0)
        bottom = float(cluster[:, 2].min()) + 0.03
        tops = [f.top_z for f in self.fixtures if f.support and f.top_z <= bottom and f.over_top(centre)]
        return max(tops) if tops else self.support_z

    def _off_known(self, frame, points: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Which ``points`` (base frame; seen at depths ``z``) lie off the known fixtures (or above the
        support height when none are known) by more than their depth's tolerance
        (:func:`surface_tolerance`)."""
        tolerance = surface_tolerance(z, float(frame.K[0, 0]), float(frame.baseline), self.plane_tolerance,
                                      self.disparity_tolerance_px)
        if self.fixtures:
            return fixture_distance(points, self.fixtures) > tolerance
        return points[:, 2] > self.support_z + tolerance

    def candidates(self, frame, depth, target, model) -> list[tuple[float, np.ndarray]]:
        """Every cluster as (cost, mask), best first: how badly it fits ``model``'s size and colour."""
        h, w = depth.shape
        s = self.stride
        points = depth_to_points(depth, frame.K, frame.T_base_left, stride=s)
        v, u = np.mgrid[0:h:s, 0:w:s]
        valid = np.isfinite(depth[::s, ::s]) & (depth[::s, ::s] > 0)
        pixels = np.column_stack([v[valid], u[valid]])
        keep = self._off_known(frame, points, depth[::s, ::s][valid])
        points, pixels = points[keep], pixels[keep]
        if len(points) < 20:
            return []
        # Neighbouring samples lie stride * z / fx apart: never ask for a tighter gap than that allows.
        spacing = s * float(np.median(depth[::s, ::s][valid][keep])) / float(frame.K[0, 0])
        gap = max(self.cluster_gap, 2.5 * spacing)
        pairs = cKDTree(points).query_pairs(gap, output_type="ndarray")
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points), len(points)))
        count, labels = connected_components(graph, directed=False)
        out = []
        for label in range(count):
            members = labels == label
            if members.sum() < 30:
                continue
            cost = self._cost(frame, points[members], pixels[members], model, (h, w), depth)
            mask = np.zeros((h, w), dtype=bool)
            rows, cols = pixels[members][:, 0], pixels[members][:, 1]
            for dv in range(s):
                for du in range(s):
                    mask[np.minimum(rows + dv, h - 1), np.minimum(cols + du, w - 1)] = True
            out.append((float(cost), mask))
        return sorted(out, key=lambda c: c[0])

    def _cost(self, frame, cluster: np.ndarray, pixels: np.ndarray, model, shape: tuple[int, int],
              depth: np.ndarray | None = None) -> float:
        """How badly a cluster (base-frame points and their pixels) fits ``model``: its height (a
        lower bound only where something in front hides its top: :func:`top_hidden`), its width across
        the view, its place in the image and its colour."""
        h, w = shape
        # extent from the support, or of the cluster itself when it floats (held in a hand)
        support = self._support_below(cluster)
        bottom = support if cluster[:, 2].min() < support + 0.03 else cluster[:, 2].min()
        height = cluster[:, 2].max() - bottom
        short = height < model.height and depth is not None and top_hidden(depth, pixels, frame.K, frame.T_base_left,
                                                                           self.fixtures)
        width = lateral_width(cluster, frame.T_base_left[:3, 3])
        cost = (0.0 if short else abs(height - model.height) / model.height) + width_misfit(width, model)
        # LookFor points the camera at the target: prefer clusters near the image centre.
        centre = pixels.mean(axis=0)
        cost += self.centre_weight * float(np.hypot(centre[0] - h / 2, centre[1] - w / 2) / np.hypot(h, w))
        if not model.transparent:  # glass shows its background: its colour says little
            shade = frame.left[pixels[:, 0], pixels[:, 1]].astype(float).mean(axis=0) / 255.0
            wanted = np.asarray(model.spec.color[:3])
            cost += float(np.linalg.norm(shade / max(shade.max(), 1e-6) - wanted / max(wanted.max(), 1e-6)))
        return float(cost)

    def fit(self, frame, depth, region: np.ndarray, model) -> float | None:
        """The cost of the pixel ``region`` as an instance of ``model`` (None: too few depth points off
        the known fixtures)."""
        s = self.stride
        sampled = region[::s, ::s]
        points = depth_to_points(depth, frame.K, frame.T_base_left, region, stride=s)
        v, u = np.mgrid[0:depth.shape[0]:s, 0:depth.shape[1]:s]
        valid = np.isfinite(depth[::s, ::s]) & (depth[::s, ::s] > 0) & sampled
        pixels = np.column_stack([v[valid], u[valid]])
        keep = self._off_known(frame, points, depth[::s, ::s][valid])
        if keep.sum() < 30:
            return None
        return self._cost(frame, points[keep], pixels[keep], model, depth.shape, depth)

    def mask(self, frame, depth, target, model, hidden=None, roi=None):
        ranked = [c for c in self.candidates(frame, depth, target, model) if in_roi(c[1], roi)]
        self.last_reason = ""
        if not ranked or ranked[0][0] > self.max_cost:
            self.last_reason = f"no cluster of the size of '{target}' in view"
            return None
        if len(ranked) > 1 and ranked[1][0] - ranked[0][0] < self.ambiguity_margin:
            self.last_reason = f"ambiguous: two clusters fit '{target}' about equally well"
            return None
        return ranked[0][1]


class OpenVocabularySegmenter(Segmenter):
    """Open-vocabulary detection prompted by the object's name, then a SAM-style mask from the box.

    Args:
        detect: ``(rgb, text) -> [(box_xyxy, score), ...]`` (GroundingDINO, YOLO-World, ...).
        segment: ``(rgb, box_xyxy) -> mask`` (SAM, SAM 2, ...).
        min_score: detections below this score are ignored.
    """

    name = "open_vocab"

    def __init__(self, detect: Callable, segment: Callable, min_score: float = 0.3) -> None:
        self.detect, self.segment, self.min_score = detect, segment, min_score

    @classmethod
    def from_weights(cls, detector_weights: str | None = None,
                     sam_weights: str | None = None, seed: int = 0, fixtures: tuple = ()) -> OpenVocabularySegmenter:
        """Load the detector and SAM from weight files (not shipped with delta-bt)."""
        missing = [label for label, path in (("detector", detector_weights), ("SAM", sam_weights))
                   if not path or not Path(path).is_file()]
        if missing:
            raise PerceptionError(f"open-vocabulary segmentation needs the {' and '.join(missing)} weights "
                                  "(segmentation.detector_weights, segmentation.sam_weights): download them from "
                                  "their projects and give the file paths; offline, use 'sim_open_vocab' or "
                                  "'classical'")
        raise PerceptionError("loading GroundingDINO/SAM weights needs their packages (groundingdino, "
                              "segment-anything), which delta-bt does not install; wrap your models as the "
                              "detect and segment callables instead")

    def mask(self, frame, depth, target, model, hidden=None, roi=None):
        text = target.replace("_", " ")
        detections = [(box, score) for box, score in self.detect(frame.left, text) if score >= self.min_score
                      and (roi is None or (roi[0] <= (box[0] + box[2]) / 2 <= roi[2]
                                           and roi[1] <= (box[1] + box[3]) / 2 <= roi[3]))]
        if not detections:
            return None
        box, _ = max(detections, key=lambda d: d[1])
        mask = np.asarray(self.segment(frame.left, box), dtype=bool)
        if mask.shape != depth.shape:
            raise PerceptionError(f"the segmenter returned a {mask.shape} mask for a {depth.shape} image")
        return mask if mask.any() else None


def _sim_open_vocab(**options):
    from delta_bt.perception.sim_open_vocab import SimOpenVocabSegmenter

    return SimOpenVocabSegmenter(**options)


SEGMENTERS = {"sim_open_vocab": _sim_open_vocab, "classical": ClassicalSegmenter,
              "open_vocab": OpenVocabularySegmenter.from_weights}


def make_segmenter(name: str, **options: object) -> Segmenter:
    """The segmenter called ``name``."""
    if name not in SEGMENTERS:
        raise UnknownNameError("segmenter", name, list(SEGMENTERS))
    return SEGMENTERS[name](**options)
