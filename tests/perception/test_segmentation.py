"""The classical segmenter's geometric rules: which depth points are the known surfaces."""

from types import SimpleNamespace

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.perception.segmentation import ClassicalSegmenter, surface_tolerance
from delta_bt.world.scene import Fixture


def test_a_known_surface_takes_in_the_depth_error_of_stereo_at_its_distance():
    # fx 320 px, baseline 63 mm: one pixel of disparity is z^2 / 20.16 m of depth.
    z = np.array([0.25, 0.3, 0.5, 0.8])
    tolerance = surface_tolerance(z, 320.0, 0.063, 0.006, 1.0)
    assert tolerance == pytest.approx([0.006, 0.006, 0.0124, 0.0317], abs=1e-4)  # 3.1 and 4.5 mm: the floor
    assert surface_tolerance(z, 320.0, 0.063, 0.006, 2.0)[2] == pytest.approx(0.0248, abs=1e-4)
    assert surface_tolerance(z, 320.0, 0.0, 0.006, 1.0) == pytest.approx([0.006] * 4)  # no stereo: the floor


def test_points_a_centimetre_above_a_floor_are_the_floor_far_away_and_an_object_near_by():
    floor = Fixture("floor", "box", (2.0, 2.0, 0.02), geo.transform(t=[0.0, 0.0, -0.01]), (1, 1, 1, 1), True)
    segmenter = ClassicalSegmenter(fixtures=(floor,), disparity_tolerance_px=1.0)
    frame = SimpleNamespace(K=np.array([[320.0, 0, 320], [0, 320.0, 180], [0, 0, 1]]), baseline=0.063)
    points = np.array([[0.5, 0.0, 0.010], [0.5, 0.0, 0.010], [0.5, 0.0, 0.030]])
    z = np.array([0.5, 0.3, 0.5])  # the first seen 0.5 m away (12.4 mm tolerance), the second 0.3 m (6 mm)
    assert segmenter._off_known(frame, points, z).tolist() == [False, True, True]
    plain = ClassicalSegmenter(fixtures=(floor,), disparity_tolerance_px=0.0)
    assert plain._off_known(frame, points, z).tolist() == [True, True, True]
    bare = ClassicalSegmenter(support_z=0.0, disparity_tolerance_px=1.0)  # no fixtures known: the support height
    assert bare._off_known(frame, points, z).tolist() == [False, True, True]


def test_the_pixels_a_known_board_hides_are_those_whose_rays_reach_it_before_the_object():
    from delta_bt.perception.segmentation import fixture_hidden

    # a camera at the origin looking along the base's +x (its y down); a board from 0.15 to 0.25 m
    # ahead whose lower face is 0.05 m above the axis: the ray of row v rises (60 - v) / 100 per
    # metre, so rows above 40 meet it before 0.25 m, short of the object 0.5 m away
    K = np.array([[100.0, 0, 60], [0, 100.0, 60], [0, 0, 1]])
    T_base_cam = np.array([[0, 0, 1, 0.0], [-1, 0, 0, 0], [0, -1, 0, 0.0], [0, 0, 0, 1.0]])
    board = Fixture("board", "box", (0.1, 1.0, 0.45), geo.transform(t=[0.2, 0.0, 0.275]), (1, 1, 1, 1), False)
    hidden = fixture_hidden(np.ones((120, 120), bool), K, T_base_cam, np.array([0.5, 0.0, 0.0]), (board,))
    assert hidden[:40].all() and not hidden[41:].any()
    assert not fixture_hidden(np.ones((120, 120), bool), K, T_base_cam, np.array([0.5, 0.0, 0.0]), ()).any()
