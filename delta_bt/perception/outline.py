"""An opaque object's outline drawn on the image from a cluster of its depth points, as a promptable
segmenter (SAM) draws an instance's outline from a prompt: GrabCut on the image's colours, the
cluster's core certain foreground where its colour is its own and not the support's (SIMULATION:
part of the open-vocabulary stand-in, :mod:`delta_bt.perception.sim_open_vocab`)."""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

from delta_bt.perception.glass_regions import disk

#: A cluster's pixel is not certain foreground where its colour is this many times nearer (squared
#: Mahalanobis distance) the background's just around the cluster than the cluster's own: a patch of
#: the support that the depth's edges carried into it, not a shade of a low-contrast object.
BACKGROUND_RATIO = 4.0
#: ... each region's colours taken from this share of its pixels nearest its median colour.
COLOUR_CORE = 0.75

#: How far (px) past a cluster an opaque object's outline may reach where the depth has no reading.
UNKNOWN_REACH_PX = 40


def image_mask(rgb: np.ndarray, mask: np.ndarray, iterations: int = 3, unknown: np.ndarray | None = None
               ) -> np.ndarray:
    """``mask`` (a cluster's pixels, its edges smeared by the depth's) refined on the image itself, as
    a promptable segmenter draws an instance's outline from its pixels: GrabCut in the mask's box
    (20 px margin), the mask's eroded core certain foreground, its dilated ring probable background.
    The ``unknown`` pixels (no depth: a plain or shaded part stereo cannot match) within
    :data:`UNKNOWN_REACH_PX` of it and touching it are probable foreground where their colour is
    nearer the mask's than the known background's around it (:func:`_like_mask`), the box grown to
    hold them: the image, not the depth, decides there."""
    rows, cols = np.nonzero(mask)
    if len(rows) < 20:
        return mask
    h, w = mask.shape
    reach = np.zeros(mask.shape, bool)
    outside = ~cv2.dilate(mask.astype(np.uint8), disk(3)).astype(bool)
    # certain foreground: the mask's core where its colour is the mask's, not the background's just
    # around it (the depth's bleed carries patches of the support into a cluster)
    around = cv2.dilate(mask.astype(np.uint8), disk(12)).astype(bool) & outside
    like = ~_like_mask(rgb, around, mask, BACKGROUND_RATIO, core=COLOUR_CORE)
    if unknown is not None:
        near = cv2.dilate(mask.astype(np.uint8), disk(UNKNOWN_REACH_PX)).astype(bool)
        ring = near & outside & ~unknown
        reach = unknown & near & ~mask & _like_mask(rgb, mask, ring)
        labels, _ = ndimage.label(reach | mask)
        reach &= np.isin(labels, np.unique(labels[mask]))
        rows, cols = np.nonzero(mask | reach)
    top, left = max(0, rows.min() - 20), max(0, cols.min() - 20)
    bottom, right = min(h, rows.max() + 21), min(w, cols.max() + 21)
    crop = mask[top:bottom, left:right].astype(np.uint8)
    labels = np.full(crop.shape, cv2.GC_BGD, np.uint8)
    labels[cv2.dilate(crop, disk(6)) > 0] = cv2.GC_PR_BGD
    labels[reach[top:bottom, left:right]] = cv2.GC_PR_FGD
    labels[crop > 0] = cv2.GC_PR_FGD
    labels[(cv2.erode(crop, disk(4)) > 0) & like[top:bottom, left:right]] = cv2.GC_FGD
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    image = np.ascontiguousarray(rgb[top:bottom, left:right, ::-1])
    try:
        cv2.grabCut(image, labels, None, bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)
    except cv2.error:
        return mask
    out = np.zeros_like(mask)
    out[top:bottom, left:right] = (labels == cv2.GC_FGD) | (labels == cv2.GC_PR_FGD)
    return out


def _like_mask(rgb: np.ndarray, mask: np.ndarray, background: np.ndarray, ratio: float = 1.0,
               core: float = 1.0) -> np.ndarray:
    """Which pixels' colours are ``ratio`` times nearer (squared Mahalanobis distance) the ``mask``'s
    colours than the ``background``'s (all False when either has too few pixels to judge). Each
    region's colours are those of its ``core`` share nearest its median colour (1: all of them; less
    leaves out a minority of another colour, such as a patch of the support in a cluster)."""
    if mask.sum() < 20 or background.sum() < 20:
        return np.zeros(mask.shape, bool)
    image = rgb.reshape(-1, 3).astype(float)
    distances = []
    for region in (mask, background):
        samples = image[region.ravel()]
        if core < 1.0:
            spread = np.linalg.norm(samples - np.median(samples, axis=0), axis=1)
            samples = samples[spread <= np.quantile(spread, core)]
        inverse = np.linalg.inv(np.cov(samples.T) + np.eye(3) * 4.0)  # 2 grey levels of sensor noise
        centred = image - samples.mean(axis=0)
        distances.append(np.einsum("ij,jk,ik->i", centred, inverse, centred))
    return (ratio * distances[0] < distances[1]).reshape(mask.shape)
