"""The robot's own pixels in a stereo view: the held object's hull in both images and the left
pixels whose match lands on it in the right image."""

import numpy as np

from delta_bt.perception.own_view import hull_mask, matched_on, own_pixels, own_split

K = np.array([[320.0, 0.0, 320.0], [0.0, 320.0, 180.0], [0.0, 0.0, 1.0]])
SHAPE = (360, 640)
BASELINE = 0.06


def _box(centre, half):
    """The corners of an axis-aligned box (m) in the left optical frame."""
    c, h = np.asarray(centre, float), np.asarray(half, float)
    return np.array([c + h * s for s in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3)])


def test_the_hull_is_where_the_box_projects_and_the_right_camera_sees_it_shifted():
    box = _box([0.0, 0.0, 0.2], [0.02, 0.02, 0.01])
    left = hull_mask(box, K, SHAPE)
    cols = np.nonzero(left.any(axis=0))[0]
    # +-2 cm at 0.19-0.21 m: up to 320 * 0.02 / 0.19 = 34 px either side of the centre column
    assert abs(cols.min() - (320 - 34)) <= 1 and abs(cols.max() - (320 + 34)) <= 1
    right = hull_mask(box, K, SHAPE, shift_x=BASELINE)
    shift = np.nonzero(left.any(axis=0))[0].mean() - np.nonzero(right.any(axis=0))[0].mean()
    # the disparity of a point 0.19-0.21 m away: 320 * 0.06 / z = 91-101 px
    assert 91 <= shift <= 101
    assert hull_mask(box, K, SHAPE, grow_px=5).sum() > left.sum()


def test_a_hull_behind_the_camera_is_empty():
    assert not hull_mask(_box([0.0, 0.0, -0.2], [0.02, 0.02, 0.01]), K, SHAPE).any()


def test_pixels_whose_match_lands_on_the_right_mask_are_found_from_their_depth():
    right = np.zeros(SHAPE, bool)
    right[:, 200:260] = True
    depth = np.full(SHAPE, 0.5)  # disparity 320 * 0.06 / 0.5 = 38.4 px
    depth[:, :100] = np.nan
    found = matched_on(depth, K, BASELINE, right)
    cols = np.nonzero(found.any(axis=0))[0]
    assert cols.min() == 238 and cols.max() == 297  # 200 + 38.4 .. 259 + 38.4, rounded
    assert not found[:, :100].any()  # no depth, no match
    depth[:, 250] = 0.1  # a nearer reading: disparity 192 px, lands at 58, outside the mask
    assert not matched_on(depth, K, BASELINE, right)[:, 250].any()


def test_own_pixels_are_the_left_hull_and_the_scene_pixels_matched_onto_it():
    box = _box([0.03, 0.0, 0.15], [0.02, 0.03, 0.01])
    depth = np.full(SHAPE, 0.45)  # the scene behind
    left = hull_mask(box, K, SHAPE, 3)
    own = own_pixels(box, depth, K, BASELINE, 3)
    assert (own & left).sum() == left.sum()
    extra = own & ~left
    # the right camera sees the box shifted left by its disparity (128 px at 0.15 m): the scene
    # pixels left of the hull (disparity 43 px; the box's nearest face 137 px), up to 94 px from it, are
    # matched onto it; none right of it
    for row in np.nonzero(extra.any(axis=1))[0]:
        cols, hull_cols = np.nonzero(extra[row])[0], np.nonzero(left[row])[0]
        assert cols.max() < hull_cols.min() and cols.min() >= hull_cols.min() - 95
    assert extra.sum() > 1000
    # split: the left image shows the scene beside the hull (a segmenter may use it), only its depth is wrong
    hidden, depthless = own_split(box, depth, K, BASELINE, 3)
    assert (hidden == left).all() and (depthless & ~left == extra).all()
