"""Object segmentation (a registry).

* ``oracle``: SIMULATION ONLY: the renderer's instance masks, by object name.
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
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from delta_bt.errors import UnknownNameError
from delta_bt.perception.cloud import depth_to_points
from delta_bt.perception.depth import PerceptionError
from delta_bt.world.interfaces import StereoFrame
from delta_bt.world.objects import ObjectModel


class Segmenter(ABC):
    """Finds the pixels of a named object in the left image."""

    name = ""

    @abstractmethod
    def mask(self, frame: StereoFrame, depth: np.ndarray, target: str, model: ObjectModel,
             truth: object | None = None) -> np.ndarray | None:
        """Boolean mask (H, W) of ``target``, or None when it is not seen."""


class OracleSegmenter(Segmenter):
    """SIMULATION ONLY: masks straight from the renderer."""

    name = "oracle"

    def __init__(self, object_names: list[str]) -> None:
        self.names = list(object_names)

    def mask(self, frame, depth, target, model, truth=None):
        if truth is None:
            raise PerceptionError("the oracle segmenter needs the simulator's render")
        if target not in self.names:
            raise UnknownNameError("object", target, self.names)
        mask = truth.instance == self.names.index(target)
        return mask if mask.any() else None


class ClassicalSegmenter(Segmenter):
    """Plane removal and clustering; the cluster whose size best fits the target's mesh wins.

    Args:
        support_z: height (m) of the support surface in the base frame (points within
            ``plane_tolerance`` of it, or below, are removed).
        cluster_gap: largest gap (m) between points of one cluster.
    """

    name = "classical"

    def __init__(self, support_z: float = 0.0, plane_tolerance: float = 0.006, cluster_gap: float = 0.012,
                 stride: int = 2, ambiguity_margin: float = 0.03, centre_weight: float = 0.5,
                 max_cost: float = 0.6) -> None:
        self.max_cost = max_cost
        self.support_z = support_z
        self.ambiguity_margin = ambiguity_margin
        self.centre_weight = centre_weight
        self.last_reason = ""
        self.plane_tolerance = plane_tolerance
        self.cluster_gap = cluster_gap
        self.stride = stride

    def mask(self, frame, depth, target, model, truth=None):
        h, w = depth.shape
        s = self.stride
        points = depth_to_points(depth, frame.K, frame.T_base_left, stride=s)
        v, u = np.mgrid[0:h:s, 0:w:s]
        valid = np.isfinite(depth[::s, ::s]) & (depth[::s, ::s] > 0)
        pixels = np.column_stack([v[valid], u[valid]])
        above = points[:, 2] > self.support_z + self.plane_tolerance
        points, pixels = points[above], pixels[above]
        if len(points) < 20:
            return None
        # Neighbouring samples lie stride * z / fx apart: never ask for a tighter gap than that allows.
        spacing = s * float(np.median(depth[::s, ::s][valid][above])) / float(frame.K[0, 0])
        gap = max(self.cluster_gap, 2.5 * spacing)
        pairs = cKDTree(points).query_pairs(gap, output_type="ndarray")
        from scipy.sparse import coo_matrix

        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points), len(points)))
        count, labels = connected_components(graph, directed=False)
        colours = frame.left[pixels[:, 0], pixels[:, 1]].astype(float) / 255.0
        wanted = np.asarray(model.spec.color[:3])
        best, best_cost, costs = None, np.inf, []
        for label in range(count):
            members = labels == label
            if members.sum() < 30:
                continue
            cluster = points[members]
            # extent from the support, or of the cluster itself when it floats (held in a hand)
            bottom = self.support_z if cluster[:, 2].min() < self.support_z + 0.03 else cluster[:, 2].min()
            height = cluster[:, 2].max() - bottom
            width = np.ptp(cluster[:, :2], axis=0).max()
            cost = abs(height - model.height) / model.height + abs(width - 2 * model.footprint_radius) / (
                2 * model.footprint_radius)
            # LookFor points the camera at the target: prefer clusters near the image centre.
            centre = pixels[members].mean(axis=0)
            cost += self.centre_weight * float(np.hypot(centre[0] - h / 2, centre[1] - w / 2) / np.hypot(h, w))
            if not model.transparent:  # glass shows its background: its colour says little
                shade = colours[members].mean(axis=0)
                cost += float(np.linalg.norm(shade / max(shade.max(), 1e-6) - wanted / max(wanted.max(), 1e-6)))
            costs.append(cost)
            if cost < best_cost:
                best, best_cost = members, cost
        self.last_reason = ""
        if best is None or best_cost > self.max_cost:
            self.last_reason = f"no cluster of the size of '{target}' in view"
            return None
        rivals = sorted(costs)[1:2]
        if rivals and rivals[0] - best_cost < self.ambiguity_margin:
            self.last_reason = f"ambiguous: two clusters fit '{target}' about equally well"
            return None
        mask = np.zeros((h, w), dtype=bool)
        rows, cols = pixels[best][:, 0], pixels[best][:, 1]
        for dv in range(s):
            for du in range(s):
                mask[np.minimum(rows + dv, h - 1), np.minimum(cols + du, w - 1)] = True
        return mask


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
                     sam_weights: str | None = None) -> OpenVocabularySegmenter:
        """Load the detector and SAM from weight files (not shipped with delta-bt)."""
        missing = [label for label, path in (("detector", detector_weights), ("SAM", sam_weights))
                   if not path or not Path(path).is_file()]
        if missing:
            raise PerceptionError(f"open-vocabulary segmentation needs the {' and '.join(missing)} weights "
                                  "(segmentation.detector_weights, segmentation.sam_weights): download them from "
                                  "their projects and give the file paths; offline, use 'classical' or 'oracle'")
        raise PerceptionError("loading GroundingDINO/SAM weights needs their packages (groundingdino, "
                              "segment-anything), which delta-bt does not install; wrap your models as the "
                              "detect and segment callables instead")

    def mask(self, frame, depth, target, model, truth=None):
        text = target.replace("_", " ")
        detections = [(box, score) for box, score in self.detect(frame.left, text) if score >= self.min_score]
        if not detections:
            return None
        box, _ = max(detections, key=lambda d: d[1])
        mask = np.asarray(self.segment(frame.left, box), dtype=bool)
        if mask.shape != depth.shape:
            raise PerceptionError(f"the segmenter returned a {mask.shape} mask for a {depth.shape} image")
        return mask if mask.any() else None


SEGMENTERS = {"oracle": OracleSegmenter, "classical": ClassicalSegmenter,
              "open_vocab": OpenVocabularySegmenter.from_weights}


def make_segmenter(name: str, **options: object) -> Segmenter:
    """The segmenter called ``name``."""
    if name not in SEGMENTERS:
        raise UnknownNameError("segmenter", name, list(SEGMENTERS))
    return SEGMENTERS[name](**options)
