"""SIMULATION: the stand-in for open-vocabulary detection plus promptable segmentation
(GroundingDINO + SAM, the paper's segmentation), working from the frame and its estimated depth.

The detector's part, finding the instance the prompt names: for an opaque object, the classical
segmenter's ranking of the depth clusters off the known fixtures against the named object's
database model (size and colour; :class:`delta_bt.perception.segmentation.ClassicalSegmenter`); for
a glass object, the image's transparent regions (the learned-stereo stand-in's network finds them),
split where their depth or outline shows two objects, each sized in the image against the model
standing where the region meets a known support; either way, whether a proposal looks like glass
against whether the named object is glass. The segmenter's part: an opaque object's outline drawn
on the image (GrabCut from the cluster), a glass one's the region itself.
Its errors follow the error model of ``config/perception.yaml`` (``open_vocab``): a detection is
missed with a probability that is higher for glass; when a second instance fits the prompt nearly
as well it is returned instead with a small probability (a confusion between similar objects);
and the mask, closed and hole-filled as a promptable segmenter's masks are, loses a band of pixels
along a transparent object's edge (where the background shows through it) or bleeds a pixel or
two into the background at an opaque one.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage

from delta_bt.perception.segmentation import ClassicalSegmenter, Segmenter


@dataclass(frozen=True)
class SegmentationErrorModel:
    """See the module docstring and ``config/perception.yaml``."""

    miss_opaque: float
    miss_transparent: float
    confusion: float
    confusion_margin: float
    glass_erosion_px: int
    opaque_bleed_px: int


#: Cost of a cluster whose share of glass-looking pixels is wholly unlike the prompt's object.
GLASS_WEIGHT = 0.5
#: Transparent regions smaller than this (px) are not proposals.
MIN_REGION_PX = 150
#: A transparent region whose depth falls into parts this far apart (m) is also proposed part by part.
SPLIT_GAP = 0.03


def _disk(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def image_mask(rgb: np.ndarray, mask: np.ndarray, iterations: int = 3) -> np.ndarray:
    """``mask`` (a cluster's pixels, its edges smeared by the depth's) refined on the image itself, as
    a promptable segmenter draws an instance's outline from its pixels: GrabCut in the mask's box
    (20 px margin), the mask's eroded core certain foreground, its dilated ring probable."""
    rows, cols = np.nonzero(mask)
    if len(rows) < 20:
        return mask
    h, w = mask.shape
    top, left = max(0, rows.min() - 20), max(0, cols.min() - 20)
    bottom, right = min(h, rows.max() + 21), min(w, cols.max() + 21)
    crop = mask[top:bottom, left:right].astype(np.uint8)
    labels = np.full(crop.shape, cv2.GC_BGD, np.uint8)
    labels[cv2.dilate(crop, _disk(6)) > 0] = cv2.GC_PR_BGD
    labels[crop > 0] = cv2.GC_PR_FGD
    labels[cv2.erode(crop, _disk(4)) > 0] = cv2.GC_FGD
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    image = np.ascontiguousarray(rgb[top:bottom, left:right, ::-1])
    try:
        cv2.grabCut(image, labels, None, bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)
    except cv2.error:
        return mask
    out = np.zeros_like(mask)
    out[top:bottom, left:right] = (labels == cv2.GC_FGD) | (labels == cv2.GC_PR_FGD)
    return out


def promptable_mask(mask: np.ndarray, transparent: bool, model: SegmentationErrorModel) -> np.ndarray:
    """A cluster's pixels as a promptable segmenter returns the instance: closed over the gaps of the
    sampled depth, holes filled, then eroded at a transparent object's edge or grown at an opaque one's."""
    m = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, _disk(2))
    m = ndimage.binary_fill_holes(m).astype(np.uint8)
    if transparent and model.glass_erosion_px > 0:
        m = cv2.erode(m, _disk(model.glass_erosion_px))
    elif not transparent and model.opaque_bleed_px > 0:
        m = cv2.dilate(m, _disk(model.opaque_bleed_px))
    return m.astype(bool)


class SimOpenVocabSegmenter(Segmenter):
    """SIMULATION: GroundingDINO + SAM's role from the images (see the module docstring).

    Args:
        fixtures: the known environment (the detector is not prompted with it; its points are not
            objects).
        seed: the error model's seed.
        errors: the error model (default: ``config/perception.yaml``'s ``open_vocab``).
    """

    name = "sim_open_vocab"

    def __init__(self, fixtures: tuple = (), seed: int = 0, errors: SegmentationErrorModel | None = None) -> None:
        if errors is None:
            from delta_bt.perception.calibration import load_perception_config

            errors = load_perception_config().open_vocab
        self.errors = errors
        self.proposals = ClassicalSegmenter(fixtures=fixtures, ambiguity_margin=0.0)
        self.rng = np.random.default_rng(seed)
        self.last_reason = ""

    def mask(self, frame, depth, target, model, hidden=None):
        hidden = np.zeros(depth.shape, bool) if hidden is None else hidden
        ranked = self._ranked(frame, depth, target, model, hidden)
        self.last_reason = ""
        if not ranked or ranked[0][0] > self.proposals.max_cost:
            self.last_reason = f"'{target}' is not detected here (no instance of its size in view)"
            return None
        miss = self.errors.miss_transparent if model.transparent else self.errors.miss_opaque
        if self.rng.random() < miss:
            self.last_reason = f"'{target}' is not detected here (a missed detection)"
            return None
        chosen = ranked[0][1]
        if (len(ranked) > 1 and ranked[1][0] - ranked[0][0] < self.errors.confusion_margin
                and self.rng.random() < self.errors.confusion):
            chosen = ranked[1][1]  # a similar instance taken for the one the prompt names
        closed = ndimage.binary_fill_holes(cv2.morphologyEx(chosen.astype(np.uint8), cv2.MORPH_CLOSE, _disk(2)))
        outline = image_mask(frame.left, closed) if not model.transparent else closed
        mask = promptable_mask(outline, model.transparent, self.errors)
        return mask if mask.any() else None

    def _ranked(self, frame, depth, target, model, hidden) -> list[tuple[float, np.ndarray]]:
        """The clusters ranked by their fit to the prompt: size and colour, and whether they look
        like glass as the prompt's object is or is not (the image's transparency, as a detector sees
        it; the shared network of :mod:`delta_bt.perception.stereo_net`)."""
        from delta_bt.perception.stereo_net import transparency

        glass = (transparency(frame) > 0.5) & ~hidden  # not what the robot holds
        if model.transparent:  # glass: the image's transparent regions are the proposals
            ranked = self._glass_regions(frame, depth, glass, model, hidden)
        else:
            ranked = self.proposals.candidates(frame, depth, target, model)
        if not ranked:
            return ranked
        wanted = 1.0 if model.transparent else 0.0
        rescored = [(cost + GLASS_WEIGHT * abs(float(glass[mask].mean()) - wanted), mask) for cost, mask in ranked]
        return sorted(rescored, key=lambda c: c[0])

    def _glass_regions(self, frame, depth, glass, model, hidden) -> list[tuple[float, np.ndarray]]:
        """Each connected transparent region of the image, and its parts (:meth:`_split`), as (cost,
        mask): how badly its size in the image (box and area) fits ``model`` standing where the region meets a known
        support (:meth:`_misfit`), and its distance from the image's centre."""
        count, labels, stats, _ = cv2.connectedComponentsWithStats(glass.astype(np.uint8), connectivity=8)
        out = []
        h, w = glass.shape
        for label in range(1, count):
            if stats[label, cv2.CC_STAT_AREA] < MIN_REGION_PX:
                continue
            whole = labels == label
            for part in self._split(frame, depth, whole):
                standing = self._silhouette(frame, part, model, hidden)
                if standing is None:
                    continue
                silhouette, base = standing
                if _continues_below(part, whole, depth, frame.K, frame.T_base_left, base[:2],
                                    2 * model.footprint_radius):
                    continue  # the part's lowest pixels are not a foot: its own object goes on below
                # the part, and of it what the object standing at its foot would cover when the rest
                # lies behind: the front one of two glasses that overlap in the image
                behind = _in_front(part, silhouette, depth, frame.K, frame.T_base_left, base[:2],
                                   2 * model.footprint_radius)
                for region in (part, *behind):
                    cost = self._misfit(region, silhouette, hidden)
                    if cost is None:
                        continue
                    rows, cols = np.nonzero(region)
                    centre = (rows.mean() - h / 2, cols.mean() - w / 2)
                    cost += self.proposals.centre_weight * float(np.hypot(*centre) / np.hypot(h, w))
                    out.append((float(cost), region))
        return sorted(out, key=lambda c: c[0])

    @staticmethod
    def _split(frame, depth, region: np.ndarray) -> list[np.ndarray]:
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
        parts = [region, *_lobes(region)]
        for label in range(count):
            members = labels == label
            if count > 1 and members.mean() > 0.2:
                part = np.zeros(region.shape, np.uint8)
                part[v[members] * s, u[members] * s] = 1
                part = cv2.morphologyEx(cv2.dilate(part, np.ones((s, s), np.uint8)), cv2.MORPH_CLOSE, _disk(2))
                parts.append(part.astype(bool) & region)
        return parts

    @staticmethod
    def _misfit(region: np.ndarray, silhouette: np.ndarray, hidden: np.ndarray) -> float | None:
        """How unlike ``silhouette`` (the object standing where the region meets its support)
        ``region`` is: the relative differences of their boxes' widths and heights, and one less
        their intersection over union (a glass's rim alone spans its whole box; another glass behind
        a known one may fill a box of the right size where the silhouette is not). A region partly
        behind what the robot holds, or beside an object it knows, is compared with the part of the
        silhouette that could show, outside the ``hidden`` pixels. None for a region too small to
        judge, or a silhouette all hidden."""
        if region.sum() < MIN_REGION_PX:
            return None
        if (hidden & cv2.dilate(region.astype(np.uint8), _disk(3)).astype(bool)).any():
            silhouette = silhouette & ~hidden
            if silhouette.sum() < MIN_REGION_PX:
                return None
        sizes = []
        for m in (region, silhouette):
            rows, cols = np.nonzero(m)
            sizes.append(np.array([np.ptp(cols) + 1, np.ptp(rows) + 1], float))
        overlap = float((region & silhouette).sum() / (region | silhouette).sum())
        return float(np.abs((sizes[0] - sizes[1]) / sizes[1]).sum()) + 1.0 - overlap

    def _silhouette(self, frame, region: np.ndarray, model, hidden: np.ndarray) -> tuple | None:
        """(silhouette, base): the pixels ``model`` would cover (its projected hull) standing where
        ``region`` meets a known support (its foot, or when the foot is ``hidden`` its top:
        :func:`delta_bt.perception.footprint.standing_on_foot`), and its base centre (base frame, m); None
        when no support is under it.
        Glass shows its size in the image better than in its depth."""
        from delta_bt.perception.footprint import rim_radii, standing_on_foot
        from delta_bt.perception.own_view import hull_mask

        K, T = frame.K, frame.T_base_left
        foot_r, top_r = rim_radii(model)
        for f in sorted((f for f in self.proposals.fixtures if f.support), key=lambda f: -f.top_z):
            base = standing_on_foot(region, K, T, f.top_z, foot_r, model.height, hidden, top_r)
            if base is None or not f.over_top(base[:2]):
                continue
            cam = (np.asarray(model.mesh.vertices) + base - T[:3, 3]) @ T[:3, :3]
            silhouette = hull_mask(cam, K, region.shape)  # empty when it is all behind the camera
            return (silhouette, base) if silhouette.any() else None
        return None


def _in_front(region: np.ndarray, silhouette: np.ndarray, depth: np.ndarray, K: np.ndarray, T_base_cam: np.ndarray,
              axis: np.ndarray, gap: float) -> list[np.ndarray]:
    """``region`` within ``silhouette`` (an object standing at the region's foot, its axis at ``axis``:
    x, y in the base frame, m), as the one candidate, when the rest of the region lies behind it: its
    points (by ``depth``) at a median horizontal distance of at least ``gap`` (m) from the axis, farther
    than the object itself reaches. None when the rest is small or near the axis: the same object,
    taller than the silhouette (its points lie within its radius of its axis, however biased the
    depth is along the rays on glass)."""
    from delta_bt.perception.cloud import depth_to_points

    front, rest = region & silhouette, region & ~cv2.dilate(silhouette.astype(np.uint8), _disk(3)).astype(bool)
    if front.sum() < MIN_REGION_PX or rest.sum() < MIN_REGION_PX:
        return []
    points = depth_to_points(depth, K, T_base_cam, rest)
    if len(points) < 20:
        return []
    reach = float(np.median(np.linalg.norm(points[:, :2] - np.asarray(axis)[:2], axis=1)))
    return [front] if reach >= gap else []


def _continues_below(part: np.ndarray, region: np.ndarray, depth: np.ndarray, K: np.ndarray,
                     T_base_cam: np.ndarray, axis: np.ndarray, reach: float, rows: int = 6) -> bool:
    """Whether ``region`` (a connected transparent region) goes on just below ``part`` of it (the
    ``rows`` px under the part's lowest pixels, in its columns) with points (by ``depth``) at a median
    horizontal distance under ``reach`` (m) from the axis of the object standing at the part's foot
    (``axis``): the same object's lower part (a tube over its foot), so the part does not stand
    there. Pixels there that lie farther out are another object's, in front of the part's foot."""
    from delta_bt.perception.cloud import depth_to_points

    r, c = np.nonzero(part)
    if len(r) == 0 or part.sum() == region.sum():
        return False
    bottom = r.max()
    below = np.zeros_like(region)
    below[bottom + 1:bottom + 1 + rows, c.min():c.max() + 1] = True
    below &= region & ~part
    if below.sum() < 20:
        return False
    points = depth_to_points(depth, K, T_base_cam, below)
    if len(points) < 10:
        return False
    return float(np.median(np.linalg.norm(points[:, :2] - np.asarray(axis)[:2], axis=1))) < reach


def _lobes(region: np.ndarray, min_separation: int = 25) -> list[np.ndarray]:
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


