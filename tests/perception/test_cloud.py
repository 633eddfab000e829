"""Depth images to clouds: the veil of points a stereo depth hangs at depth steps."""

import numpy as np

from delta_bt.perception.cloud import veil_pixels


def test_the_veil_at_a_depth_step_is_found_and_flat_or_gently_sloped_depth_is_not():
    depth = np.tile(np.linspace(0.5, 0.55, 640), (360, 1))  # a slope: 0.08 mm a pixel
    assert not veil_pixels(depth).any()
    depth[:, 320:] = 0.9  # a step at column 320
    veil = veil_pixels(depth, radius=3)
    cols = np.nonzero(veil.any(axis=0))[0]
    assert cols.min() == 317 and cols.max() == 322  # three pixels each side
    depth[:, 100:110] = np.nan  # no depth is no step
    assert not veil_pixels(depth, radius=3)[:, 90:120].any()
