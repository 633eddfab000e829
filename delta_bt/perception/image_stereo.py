"""Depth from the stereo images alone (no renderer truth): dense semi-global matching with a
left-right consistency check.

The matching half of the ``sim_learned_stereo`` stand-in for a learned stereo network
(FoundationStereo; :class:`delta_bt.perception.depth.SimLearnedStereo`): it reads nothing but the
:class:`~delta_bt.world.interfaces.StereoFrame`. It is accurate on textured opaque surfaces; through
glass it matches the refracted background, so glass reads too far (tens of mm) or is left unknown,
which the stand-in's refinement network corrects (:mod:`delta_bt.perception.stereo_net`). A
silhouette-based glass stage was tried and left out: the silhouettes of the rendered glass differ
too little in disparity from the support right behind them to be told apart from texture edges.

Algorithm:

1. OpenCV SGBM (3-way) on the grey images, left to right, and again on the mirrored pair, which
   gives the right image's disparity.
2. Left-right check: a left pixel's disparity d is kept when the right image's disparity at
   ``u - d`` agrees within ``max_lr_diff_px``; occlusions and mismatches become unknown.
3. Texture check: where the grey image's 7 x 7 standard deviation is below ``min_texture`` (a plain
   wall, an empty background) a match says nothing, and it is dropped.
4. Depth z = fx * baseline / d (m).

A parabola refinement of the sub-pixel step (window SSD) was tried: it helped on a synthetic
fronto-parallel plane and doubled the error on rendered, curved object surfaces, so it is not used.

The first ``num_disparities`` columns of the left image have no full search range and are unknown.
"""

from __future__ import annotations

import cv2
import numpy as np

from delta_bt.world.interfaces import StereoFrame


class ImageStereo:
    """Depth of the left image from a rectified stereo frame (see the module docstring).

    Args:
        num_disparities: disparity search range (px, a multiple of 16); the nearest depth is
            ``fx * baseline / num_disparities`` (0.21 m for the default 640 x 360 camera).
        block_size: SGBM matching window (px, odd).
        max_lr_diff_px: largest left-right disparity disagreement kept (px).
        min_texture: the least grey-level standard deviation (of 0-255) in a 7 x 7 window where a
            match is kept (textureless patches match anywhere).
    """

    name = "image_stereo"

    def __init__(self, num_disparities: int = 96, block_size: int = 5, max_lr_diff_px: float = 1.0,
                 min_texture: float = 2.0) -> None:
        self.num_disparities = num_disparities
        self.max_lr_diff_px = max_lr_diff_px
        self.min_texture = min_texture
        self.matcher = cv2.StereoSGBM_create(minDisparity=0, numDisparities=num_disparities, blockSize=block_size,
                                             P1=8 * block_size**2, P2=32 * block_size**2, uniquenessRatio=5,
                                             speckleWindowSize=100, speckleRange=2,
                                             mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY)

    def nearest(self, fx: float, baseline: float) -> float:
        """The nearest depth (m) it returns for a camera of focal length ``fx`` (px) and ``baseline`` (m)."""
        return fx * baseline / self.num_disparities

    def estimate(self, frame: StereoFrame) -> np.ndarray:
        """Depth (H, W) of the left image (m, NaN where unknown)."""
        left = cv2.cvtColor(frame.left, cv2.COLOR_RGB2GRAY)
        right = cv2.cvtColor(frame.right, cv2.COLOR_RGB2GRAY)
        disparity = self.disparity(left, right)
        depth = np.full(disparity.shape, np.nan)
        good = disparity > 0.5
        depth[good] = float(frame.K[0, 0]) * frame.baseline / disparity[good]
        return depth

    def disparity(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """Left-image disparity (px; 0 where unknown) of grey uint8 images, left-right checked."""
        d_left = self.matcher.compute(left, right).astype(np.float32) / 16.0
        # The right image's disparity: match the mirrored pair, padded so that the right image's
        # last columns get the full search range too.
        h, w = d_left.shape
        pad = ((0, 0), (0, self.num_disparities))
        mirrored = self.matcher.compute(np.pad(right, pad, mode="edge")[:, ::-1].copy(),
                                        np.pad(left, pad, mode="edge")[:, ::-1].copy())
        d_right = mirrored.astype(np.float32)[:, ::-1][:, :w] / 16.0
        columns = np.arange(w)[None, :].repeat(h, axis=0)
        target = np.clip(np.round(columns - d_left).astype(int), 0, w - 1)
        back = np.take_along_axis(d_right, target, axis=1)
        consistent = (d_left > 0) & (back > 0) & (np.abs(d_left - back) <= self.max_lr_diff_px)
        # Textureless patches (a plain wall, an empty sky) match anywhere: no disparity there.
        grey = left.astype(np.float32)
        mean = cv2.blur(grey, (7, 7))
        texture = np.sqrt(np.maximum(cv2.blur(grey * grey, (7, 7)) - mean * mean, 0.0))
        return np.where(consistent & (texture >= self.min_texture), d_left, 0.0)
