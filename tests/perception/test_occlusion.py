"""What the stand-ins make of parts of an object they cannot see in depth: its width across the view,
an occluder in front of it, and a shaded part stereo cannot match."""

import numpy as np
import pytest

from delta_bt.perception.outline import image_mask
from delta_bt.perception.pose import OCCLUDER_GAP, with_occluders
from delta_bt.perception.segmentation import lateral_width


def test_the_width_is_measured_across_the_view_not_along_it():
    # A cylinder's front half (radius 3 cm at x = 0.5 m) seen from the origin, its edge points
    # bled 4 cm back along the view, as stereo depth bleeds into the background at an outline.
    a = np.linspace(-np.pi / 2, np.pi / 2, 181)
    front = np.column_stack([0.5 - 0.03 * np.cos(a), 0.03 * np.sin(a), np.full_like(a, 0.1)])
    bled = front[np.abs(a) > 1.4] + [0.04, 0.0, 0.0]
    points = np.vstack([front, bled])
    assert lateral_width(points, np.zeros(3)) == pytest.approx(0.06, abs=0.002)
    assert np.ptp(points[:, :2], axis=0).max() > 0.06  # the old extent: the bleed counts


def test_pixels_well_in_front_of_the_object_are_occluders_nearer_or_unknown_ones_are_not():
    depth = np.full((10, 10), 0.50)
    mask = np.zeros((10, 10), bool)
    mask[4:, 3:7] = True  # the object at 0.50 m
    depth[:2] = 0.50 - OCCLUDER_GAP - 0.01  # a board across its top
    depth[2, :] = 0.50 - OCCLUDER_GAP + 0.01  # just in front: the object's own nearest surface
    depth[3, :] = np.nan  # no depth is not an occluder
    held = np.zeros((10, 10), bool)
    held[9, 0] = True
    hidden = with_occluders(held, depth, mask)
    assert hidden[:2].all() and not hidden[2:9].any() and hidden[9, 0]
    assert with_occluders(None, None, mask) is None


def test_a_plain_part_without_depth_joins_the_outline_where_the_image_shows_the_object():
    rng = np.random.default_rng(0)
    image = (rng.normal(140, 25, (120, 120, 3))).clip(0, 255).astype(np.uint8)  # textured brown-grey
    image[20:100, 40:80] = (rng.normal(0, 8, (80, 40, 3)) + [150, 20, 15]).clip(0, 255).astype(np.uint8)  # red
    image[60:100, 40:80] = [150, 20, 15]  # its lower half plain: no texture for stereo to match
    truth = np.zeros((120, 120), bool)
    truth[20:100, 40:80] = True
    cluster = np.zeros((120, 120), bool)
    cluster[20:60, 40:80] = True  # the depth's cluster: the lit half only
    unknown = np.zeros((120, 120), bool)
    unknown[60:110, 30:90] = True  # no stereo match there and around it
    alone = image_mask(image, cluster)
    grown = image_mask(image, cluster, unknown=unknown)
    iou = lambda m: (m & truth).sum() / (m | truth).sum()  # noqa: E731
    assert iou(alone) < 0.65 and iou(grown) > 0.9


#: A camera at the origin looking along the base's +x (its y down, its x towards -y).
K = np.array([[100.0, 0, 60], [0, 100.0, 60], [0, 0, 1]])
T_BASE_CAM = np.array([[0, 0, 1, 0.0], [-1, 0, 0, 0], [0, -1, 0, 0.0], [0, 0, 0, 1.0]])


def test_a_cluster_whose_top_is_behind_something_nearer_or_behind_a_known_board_is_short_by_no_fault():
    from delta_bt import geometry as geo
    from delta_bt.perception.segmentation import HIDING_GAP, top_hidden
    from delta_bt.world.scene import Fixture

    depth = np.full((120, 120), np.nan)
    depth[50:100, 50:70] = 0.5  # the cluster, at 0.5 m; its top row is 50
    v, u = np.nonzero(np.isfinite(depth))
    pixels = np.column_stack([v, u])
    assert not top_hidden(depth, pixels)  # nothing above it: its top is its own
    board = depth.copy()
    board[40:50, :] = 0.5 - HIDING_GAP - 0.05  # a board in front, just above it
    assert top_hidden(board, pixels)
    # the board too near for stereo (no depth there), but known: a box across the rays above the top
    shelf = Fixture("shelf/top", "box", (0.05, 1.0, 0.04), geo.transform(t=[0.15, 0.0, 0.02]), (1, 1, 1, 1), False)
    assert top_hidden(depth, pixels, K, T_BASE_CAM, (shelf,))
    low = Fixture("low", "box", (0.05, 1.0, 0.02), geo.transform(t=[0.15, 0.0, -0.2]), (1, 1, 1, 1), False)
    assert not top_hidden(depth, pixels, K, T_BASE_CAM, (low,))  # a board lower down hides nothing above it


def test_the_pose_tries_a_masks_top_only_where_the_robots_own_pixels_lie_below_it():
    from delta_bt.perception.pose import _own_below

    mask = np.zeros((120, 120), bool)
    mask[10:40, 50:70] = True  # a tube's upper part
    own = np.zeros((120, 120), bool)
    assert not _own_below(own, mask) and not _own_below(None, mask)
    own[40:120, 30:110] = True  # what the gripper holds, right below it
    assert _own_below(own, mask)
