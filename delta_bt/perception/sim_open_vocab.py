"""SIMULATION: the stand-in for open-vocabulary detection plus promptable segmentation
(GroundingDINO + SAM, the paper's segmentation), working from the frame and its estimated depth.

The detector's part, finding the instance the prompt names: for an opaque object, the classical
segmenter's ranking of the depth clusters off the known fixtures against the named object's
database model (size and colour; :class:`delta_bt.perception.segmentation.ClassicalSegmenter`),
and where none fits (no depth where what the hand holds hides the scene from the right camera)
the image's regions of the body's colour, sized as a glass region is; for
a glass object, the image's transparent regions (the learned-stereo stand-in's network finds them),
split where their depth or outline shows two objects, each sized in the image against the model
standing where the region meets a known support; either way, whether a proposal looks like glass
against whether the named object is glass; and among the proposals that fit, the prompt's colour
words ("red cup": the glass whose liquid shows red; :mod:`delta_bt.perception.colour_cue`). The
segmenter's part: an opaque object's outline drawn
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

from delta_bt.perception.glass_regions import (
    MIN_REGION_PX,
    continues_past,
    depth_misfit,
    disk,
    hull_area,
    in_front,
    split_by_depth,
)
from delta_bt.perception.outline import image_mask
from delta_bt.perception.segmentation import ClassicalSegmenter, Segmenter, in_roi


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
#: A glass's outline in the transparency network's pixels falls this many pixels (each side) inside
#: or outside its silhouette without counting as a misfit: its edges refract the background.
EDGE_TOLERANCE_PX = 3
#: A region is also judged as the top of a glass whose foot it lacks only when at least this share
#: of the rest of that glass's silhouette is hidden (behind what the robot holds): else the network
#: would have seen the rest.
HIDDEN_REST = 0.5
#: A glass standing where a region meets its support is judged only when at least this share of its
#: silhouette lies in the image (a region at the image's edge fits the corner of a large one).
IN_VIEW = 0.5


#: Cost of an accepted proposal that shows none of the prompt's colour words, where another shows
#: them: a detector's text matching reads "red" in "red cup" (:mod:`delta_bt.perception.colour_cue`).
COLOUR_WEIGHT = 0.5
#: The prompt's colour counts only where some accepted proposal shows it on this many pixels (a
#: glass's liquid seen at 0.5 m covers hundreds; an empty glass shows no hue).
MIN_COLOUR_PX = 60

#: How many of the best-fitting opaque clusters are outlined on the image and scored again there.
OUTLINED = 4

def promptable_mask(mask: np.ndarray, transparent: bool, model: SegmentationErrorModel) -> np.ndarray:
    """A cluster's pixels as a promptable segmenter returns the instance: closed over the gaps of the
    sampled depth, holes filled, then eroded at a transparent object's edge or grown at an opaque one's."""
    m = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, disk(2))
    m = ndimage.binary_fill_holes(m).astype(np.uint8)
    if transparent and model.glass_erosion_px > 0:
        m = cv2.erode(m, disk(model.glass_erosion_px))
    elif not transparent and model.opaque_bleed_px > 0:
        m = cv2.dilate(m, disk(model.opaque_bleed_px))
    return m.astype(bool)


class SimOpenVocabSegmenter(Segmenter):
    """SIMULATION: GroundingDINO + SAM's role from the images (see the module docstring).

    Args:
        fixtures: the known environment (the detector is not prompted with it; its points are not
            objects).
        seed: the error model's seed.
        errors: the error model (default: ``config/perception.yaml``'s ``open_vocab``).
        image_proposals: where no depth cluster fits an opaque object, propose it from the image's
            colours (:meth:`_body_regions`). Off by default: measured on grocery only (30/30 at
            seeds 2000-2029), not yet on the other scenes' sampled instructions.
    """

    name = "sim_open_vocab"

    def __init__(self, fixtures: tuple = (), seed: int = 0, errors: SegmentationErrorModel | None = None,
                 image_proposals: bool = False) -> None:
        self.image_proposals = image_proposals
        if errors is None:
            from delta_bt.perception.calibration import load_perception_config

            errors = load_perception_config().open_vocab
        self.errors = errors
        self.proposals = ClassicalSegmenter(fixtures=fixtures, ambiguity_margin=0.0)
        self.rng = np.random.default_rng(seed)
        self.last_reason = ""
        from delta_bt.world.liquids import load_color_table

        self.colours = load_color_table().colors  # the colour words a prompt may hold

    def mask(self, frame, depth, target, model, hidden=None, roi=None):
        hidden = np.zeros(depth.shape, bool) if hidden is None else hidden
        from delta_bt.perception.colour_cue import prompt_pixels

        named = prompt_pixels(frame.left, target, self.colours)  # what shows the prompt's colour words
        ranked = [c for c in self._ranked(frame, depth, target, model, hidden, named) if in_roi(c[1], roi)]
        self.last_reason = ""
        if not ranked or ranked[0][0] > self.proposals.max_cost:
            where = "where it was expected" if roi is not None else "in view"
            self.last_reason = f"'{target}' is not detected here (no instance of its size {where})"
            return None
        ranked = self._by_colour(named, ranked)
        miss = self.errors.miss_transparent if model.transparent else self.errors.miss_opaque
        if self.rng.random() < miss:
            self.last_reason = f"'{target}' is not detected here (a missed detection)"
            return None
        chosen = ranked[0][1]
        if (len(ranked) > 1 and ranked[1][0] - ranked[0][0] < self.errors.confusion_margin
                and self.rng.random() < self.errors.confusion):
            chosen = ranked[1][1]  # a similar instance taken for the one the prompt names
        mask = promptable_mask(chosen, model.transparent, self.errors)
        return mask if mask.any() else None

    def _by_colour(self, named: np.ndarray | None, ranked: list[tuple[float, np.ndarray]]
                   ) -> list[tuple[float, np.ndarray]]:
        """``ranked`` with the proposals whose fit is accepted (at most the maximum cost) ranked
        again by the prompt's colour words as well (``named``: the pixels that show them,
        :func:`delta_bt.perception.colour_cue.prompt_pixels`): each costs :data:`COLOUR_WEIGHT` times the
        share of the colour's pixels that it lacks against the proposal holding most of them (two
        proposals of one glass, both around its liquid, cost the same; another glass, without
        that liquid, the whole weight). Unchanged when the prompt names no colour or no accepted
        proposal shows it (:data:`MIN_COLOUR_PX`: a poured-out glass is still found by its
        shape). The colour re-ranks; it never makes a misfit acceptable."""
        accepted = [c for c in ranked if c[0] <= self.proposals.max_cost]
        if named is None or not accepted:
            return ranked
        counts = [float((mask & named).sum()) for _, mask in accepted]
        best = max(counts)
        if best < MIN_COLOUR_PX:
            return ranked
        rescored = sorted(((cost + COLOUR_WEIGHT * (1.0 - count / best), mask)
                           for (cost, mask), count in zip(accepted, counts)), key=lambda c: c[0])
        return rescored + ranked[len(accepted):]

    def _ranked(self, frame, depth, target, model, hidden, named=None) -> list[tuple[float, np.ndarray]]:
        """The clusters ranked by their fit to the prompt: size and colour, and whether they look
        like glass as the prompt's object is or is not (the image's transparency, as a detector sees
        it; the shared network of :mod:`delta_bt.perception.stereo_net`)."""
        from delta_bt.perception.stereo_net import transparency

        glass = (transparency(frame) > 0.5) & ~hidden  # not what the robot holds
        if model.transparent:  # glass: the image's transparent regions are the proposals
            ranked = self._glass_regions(frame, depth, glass, model, hidden, named)
        else:  # an opaque one is not made of glass: clusters of the pixels that do not look like it
            # (a bottle set down in front of a glass one touches it in depth, the glass's depth
            # spreading along the view, but not in the image's colours)
            ranked = self._outlined(frame, depth, self.proposals.candidates(
                frame, np.where(glass, np.nan, depth), target, model), model)
        wanted = 1.0 if model.transparent else 0.0
        rescored = sorted(((cost + GLASS_WEIGHT * abs(float(glass[mask].mean()) - wanted), mask)
                           for cost, mask in ranked), key=lambda c: c[0])
        if self.image_proposals and not model.transparent and (not rescored
                                                                or rescored[0][0] > self.proposals.max_cost):
            rescored = sorted(rescored + self._body_regions(frame, glass, model, hidden), key=lambda c: c[0])
        return rescored

    def _body_regions(self, frame, glass: np.ndarray, model, hidden: np.ndarray) -> list[tuple[float, np.ndarray]]:
        """An opaque object's proposals from the image alone, where no depth cluster fits it (stereo
        gives no depth where what the hand holds hides the scene from the right camera): each
        connected region of the pixels that show the body's colour
        (:func:`delta_bt.perception.colour_cue.body_pixels`), neither glass nor the robot's own,
        sized in the image against the model standing where the region meets a known support, as
        a glass region is (:meth:`_silhouettes`, :meth:`_misfit`), less the pixels a known fixture
        hides there (:func:`delta_bt.perception.segmentation.fixture_hidden`), plus its distance from
        the image's centre. Empty for a body without a hue (a white mug)."""
        from delta_bt.perception.colour_cue import body_pixels
        from delta_bt.perception.segmentation import fixture_hidden

        shows = body_pixels(frame.left, model.spec.color[:3])
        if shows is None:
            return []
        shows = cv2.morphologyEx((shows & ~glass & ~hidden).astype(np.uint8), cv2.MORPH_CLOSE, disk(2))
        count, labels, stats, _ = cv2.connectedComponentsWithStats(shows, connectivity=8)
        h, w = shows.shape
        out = []
        for label in range(1, count):
            if stats[label, cv2.CC_STAT_AREA] < MIN_REGION_PX:
                continue
            region = ndimage.binary_fill_holes(labels == label)
            for silhouette, base in self._silhouettes(frame, region, model, hidden):
                axis = np.asarray(base, float) + [0.0, 0.0, model.height / 2]
                behind = hidden | fixture_hidden(silhouette, frame.K, frame.T_base_left, axis, self.proposals.fixtures)
                cost = self._misfit(region, silhouette, behind)
                if cost is None:
                    continue
                rows, cols = np.nonzero(region)
                centre = (rows.mean() - h / 2, cols.mean() - w / 2)
                cost += self.proposals.centre_weight * float(np.hypot(*centre) / np.hypot(h, w))
                out.append((float(cost), region))
        return out

    def _outlined(self, frame, depth, ranked, model) -> list[tuple[float, np.ndarray]]:
        """The opaque clusters as the segmenter outlines them on the image (:func:`image_mask`), the
        best :data:`OUTLINED` of them scored by the better of their cluster's and their outline's
        fits: a cluster of depth points carries the background pixels that the depth's edges bleed
        into (at a bottle's foot, a patch of the support a centimetre up), the outline drawn on the
        image's colours does not (but may spread past a low-contrast object)."""
        unknown = ~np.isfinite(depth)
        out = []
        for k, (cost, cluster) in enumerate(ranked):
            if k < OUTLINED:  # the rest stay clusters (the chosen mask is closed as a promptable one)
                closed = ndimage.binary_fill_holes(cv2.morphologyEx(cluster.astype(np.uint8), cv2.MORPH_CLOSE,
                                                                    disk(2)))
                outline = image_mask(frame.left, closed, unknown=unknown)
                refit = self.proposals.fit(frame, depth, outline, model) if outline.any() else None
                if refit is not None:  # a low-contrast object's outline may spread: the better fit
                    cost = min(cost, refit)
                cluster = outline if outline.any() else closed
            out.append((cost, cluster))
        return out

    def _glass_regions(self, frame, depth, glass, model, hidden, named: np.ndarray | None = None
                       ) -> list[tuple[float, np.ndarray]]:
        """Each connected transparent region of the image, and its parts
        (:func:`delta_bt.perception.glass_regions.split_by_depth`), as (cost, mask): how badly its
        size in the image (box and area) fits ``model`` standing where the region meets a known
        support (:meth:`_misfit`), and its distance from the image's centre. Where the prompt names
        a colour (``named``: the pixels that show it), also the part of each region that the glass would cover
        standing under a liquid of that colour seen in it (:meth:`_liquid_standing`): a detector
        prompted "red cup" boxes the red it sees, where two glasses overlap in the image too."""
        count, labels, stats, _ = cv2.connectedComponentsWithStats(glass.astype(np.uint8), connectivity=8)
        out = []
        h, w = glass.shape
        for label in range(1, count):
            if stats[label, cv2.CC_STAT_AREA] < MIN_REGION_PX:
                continue
            whole = labels == label
            hypotheses = [(part, standing, False) for part in split_by_depth(frame, depth, whole)
                          for standing in self._silhouettes(frame, part, model, hidden)]
            hypotheses += [(whole & standing[0], standing, True)
                           for standing in self._liquid_standing(frame, whole, model, named)]
            for part, (silhouette, base), by_liquid in hypotheses:
                if not by_liquid and any(continues_past(part, whole, depth, frame.K, frame.T_base_left, base[:2],
                                                        2 * model.footprint_radius, above=up) for up in (False, True)):
                    continue  # the part's lowest pixels are not a foot (or its top not a top): its object goes on
                # the part, and of it what the object standing at its foot would cover when the rest
                # lies behind: the front one of two glasses that overlap in the image
                behind = [] if by_liquid else in_front(part, silhouette, depth, frame.K, frame.T_base_left,
                                                       base[:2], 2 * model.footprint_radius)
                for region in (part, *behind):
                    cost = self._misfit(region, silhouette, hidden)
                    if cost is None:
                        continue
                    cost += depth_misfit(region, depth, frame.T_base_left, base, model.height)
                    rows, cols = np.nonzero(region)
                    centre = (rows.mean() - h / 2, cols.mean() - w / 2)
                    cost += self.proposals.centre_weight * float(np.hypot(*centre) / np.hypot(h, w))
                    out.append((float(cost), region))
        return sorted(out, key=lambda c: c[0])

    def _liquid_standing(self, frame, region: np.ndarray, model, named: np.ndarray | None) -> list[tuple]:
        """[(silhouette, base)]: the pixels ``model`` (a container) would cover standing on a known
        support where the liquid of the prompt's colours (``named``: the pixels that show them) is
        seen in ``region``: the largest
        patch of the region's pixels that show them all is the liquid, seen from above mostly
        (its sides, through a grazing wall, are dark); the glass around it is the region's part
        above the patch's lowest row, across the patch's columns, and its top edge the glass's rim
        (:func:`delta_bt.perception.footprint.standing_on_foot` from the top: where two glasses
        overlap in the image, the one behind shows its rim, not its foot). Empty without colours,
        a patch of at least :data:`MIN_REGION_PX`, or a support under it."""
        from delta_bt.perception.footprint import rim_radii, standing_on_foot
        from delta_bt.perception.own_view import hull_mask

        if named is None or not model.has_opening:
            return []
        shows = cv2.morphologyEx((named & region).astype(np.uint8), cv2.MORPH_CLOSE, disk(2))
        count, labels, stats, _ = cv2.connectedComponentsWithStats(shows, connectivity=8)
        if count < 2:
            return []
        largest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        if stats[largest, cv2.CC_STAT_AREA] < MIN_REGION_PX:
            return []
        rows, cols = np.nonzero(labels == largest)
        part = region.copy()
        part[rows.max() + 1:] = False
        part[:, :cols.min()] = False
        part[:, cols.max() + 1:] = False
        pieces, _ = ndimage.label(part)
        under = pieces[rows, cols]
        if not under.any():
            return []
        part = pieces == np.bincount(under[under > 0]).argmax()  # the glass around the liquid, not one above it
        K, T = frame.K, frame.T_base_left
        foot_r, top_r = rim_radii(model)
        for f in sorted((f for f in self.proposals.fixtures if f.support), key=lambda f: -f.top_z):
            base = standing_on_foot(part, K, T, f.top_z, foot_r, model.height, None, top_r, from_top=True)
            if base is None or not f.over_top(base[:2]):
                continue
            cam = (np.asarray(model.mesh.vertices) + base - T[:3, 3]) @ T[:3, :3]
            silhouette = hull_mask(cam, K, region.shape)
            return [(silhouette, base)] if silhouette.sum() >= IN_VIEW * hull_area(cam, K) else []
        return []

    @staticmethod
    def _misfit(region: np.ndarray, silhouette: np.ndarray, hidden: np.ndarray) -> float | None:
        """How unlike ``silhouette`` (the object standing where the region meets its support)
        ``region`` is: the relative differences of their boxes' widths and heights (beyond
        :data:`EDGE_TOLERANCE_PX` on each side), and one less
        their intersection over union (a glass's rim alone spans its whole box; another glass behind
        a known one may fill a box of the right size where the silhouette is not). A region partly
        behind what the robot holds, or beside an object it knows, is compared with the part of the
        silhouette that could show, outside the ``hidden`` pixels. None for a region too small to
        judge, or a silhouette all hidden."""
        if region.sum() < MIN_REGION_PX:
            return None
        if (hidden & cv2.dilate(region.astype(np.uint8), disk(3)).astype(bool)).any():
            silhouette = silhouette & ~hidden
            if silhouette.sum() < MIN_REGION_PX:
                return None
        sizes = []
        for m in (region, silhouette):
            rows, cols = np.nonzero(m)
            sizes.append(np.array([np.ptp(cols) + 1, np.ptp(rows) + 1], float))
        overlap = float((region & silhouette).sum() / (region | silhouette).sum())
        off = np.maximum(np.abs(sizes[0] - sizes[1]) - 2 * EDGE_TOLERANCE_PX, 0.0)
        return float((off / sizes[1]).sum()) + 1.0 - overlap

    def _silhouettes(self, frame, region: np.ndarray, model, hidden: np.ndarray) -> list[tuple]:
        """[(silhouette, base)]: the pixels ``model`` would cover (its projected hull) standing where
        ``region`` meets a known support, and its base centre (base frame, m): from the region's foot,
        or when the foot is ``hidden`` its top (:func:`delta_bt.perception.footprint.standing_on_foot`);
        and from its top as well where the image shows it and the rest of that glass would be hidden
        (:data:`HIDDEN_REST`): the network sees the upper part only of a glass behind what the robot
        holds. Empty when no support is under it.
        Glass shows its size in the image better than in its depth."""
        from delta_bt.perception.footprint import rim_radii, standing_on_foot
        from delta_bt.perception.own_view import hull_mask

        K, T = frame.K, frame.T_base_left
        foot_r, top_r = rim_radii(model)
        top_seen = not region[0].any()  # the region does not run off the image's top
        for f in sorted((f for f in self.proposals.fixtures if f.support), key=lambda f: -f.top_z):
            ways = (None, True) if top_seen else (None,)
            bases = [standing_on_foot(region, K, T, f.top_z, foot_r, model.height, hidden, top_r, from_top=way)
                     for way in ways]
            if bases[0] is None or not f.over_top(bases[0][:2]):
                continue
            out = []
            for k, base in enumerate(bases):
                if base is None or (out and np.linalg.norm(base[:2] - out[0][1][:2]) < 0.005):
                    continue  # the same place twice
                cam = (np.asarray(model.mesh.vertices) + base - T[:3, 3]) @ T[:3, :3]
                silhouette = hull_mask(cam, K, region.shape)  # empty when it is all behind the camera
                if silhouette.sum() < IN_VIEW * hull_area(cam, K):
                    continue  # an object mostly out of view is not judged
                rest = silhouette & ~region
                if k > 0 and (hidden & rest).sum() < HIDDEN_REST * max(rest.sum(), 1):
                    continue  # by its top only where what the region lacks of it is hidden
                out.append((silhouette, base))
            return out
        return []
