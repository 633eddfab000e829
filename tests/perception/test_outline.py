"""The segmentation stand-in's outline of an opaque cluster on the image (GrabCut from the cluster):
a patch of the support that the depth's edges carried into the cluster is left out; a
low-contrast object keeps its outline."""

import numpy as np

from delta_bt.perception.outline import image_mask


def _image(background, colour, noise, seed=0):
    rng = np.random.default_rng(seed)
    rgb = np.empty((120, 160, 3))
    rgb[:] = background
    rgb[30:90, 60:90] = colour  # the object: 60 x 30 px
    return np.clip(rgb + rng.normal(0.0, noise, rgb.shape), 0, 255).astype(np.uint8)


def test_a_patch_of_the_support_in_a_cluster_is_not_outlined():
    rgb = _image((40, 90, 60), (240, 140, 30), 6.0)
    obj = np.zeros((120, 160), bool)
    obj[30:90, 60:90] = True
    patch = np.zeros_like(obj)
    patch[78:96, 38:60] = True  # beside its foot, 18 x 22 px of the support: a depth bleed
    outline = image_mask(rgb, obj | patch)
    assert (outline & obj).sum() >= 0.95 * obj.sum()
    assert (outline & patch).sum() <= 0.1 * patch.sum()


def test_a_low_contrast_object_keeps_its_outline():
    rgb = _image((135, 135, 135), (150, 150, 150), 8.0)
    obj = np.zeros((120, 160), bool)
    obj[30:90, 60:90] = True
    outline = image_mask(rgb, obj)
    assert (outline & obj).sum() >= 0.9 * obj.sum()
    assert (outline & ~obj).sum() <= 0.2 * obj.sum()
