"""Fusing views' position estimates: each is trusted across its own view, little along it."""

import numpy as np

from delta_bt import geometry as geo
from delta_bt.perception.bearings import bearings_agree, fuse_bearings, turned_about


def test_two_views_fix_what_each_gets_wrong_along_its_view():
    truth = np.array([0.60, 0.10])
    eyes = np.array([[0.30, 0.10], [0.60 - 0.3 * np.cos(np.radians(40)), 0.10 + 0.3 * np.sin(np.radians(40))]])
    rays = (truth - eyes) / np.linalg.norm(truth - eyes, axis=1)[:, None]
    # each view 20 mm off along its own ray, exact across it
    estimates = truth + 0.020 * rays
    fused = fuse_bearings(estimates, eyes)
    assert np.linalg.norm(fused - truth) < 0.0015  # the weak along terms pull 20 mm by about 1 mm
    # with no weight along the views the bearings intersect exactly
    assert np.allclose(fuse_bearings(estimates, eyes, along_weight=0.0), truth, atol=1e-9)


def test_one_view_and_parallel_views_keep_their_mean_along_the_view():
    eyes = np.array([[0.0, 0.0], [0.0, 0.0]])
    estimates = np.array([[0.50, 0.0], [0.54, 0.0]])
    assert np.allclose(fuse_bearings(estimates[:1], eyes[:1]), [0.50, 0.0])
    # weighted by the inverse square of the range: (0.50 / 0.25 + 0.54 / 0.2916) / (1 / 0.25 + 1 / 0.2916)
    assert np.allclose(fuse_bearings(estimates, eyes), [0.5184638, 0.0])


def test_a_near_view_counts_more_across_than_a_far_one():
    truth = np.array([0.60, 0.0])
    eyes = np.array([[0.30, 0.0], [0.60, -0.60]])  # 0.3 m away along x, 0.6 m away along y
    # each 4 mm off across its own view: the near one along y, the far one along x
    fused = fuse_bearings(truth + np.array([[0.0, 0.004], [0.004, 0.0]]), eyes, along_weight=0.0)
    # crossing bearings: each fixes its own axis (to 0.1 mm: a ray runs through its estimate)
    assert np.allclose(fused, truth + [0.004, 0.004], atol=1e-4)
    fused = fuse_bearings(np.array([truth + [0.0, 0.004], truth + [0.0, 0.002]]), eyes, along_weight=0.1)
    # along y only the near view speaks across (weight 1 / 0.09), the far one along (0.1 / 0.36)
    expected_y = (0.004 / 0.09 + 0.1 * 0.002 / 0.36) / (1 / 0.09 + 0.1 / 0.36)
    assert abs(fused[1] - expected_y) < 1e-6  # (the rays run through the estimates, a few mm off)


def test_turning_about_an_object_keeps_it_in_the_same_place_in_the_camera():
    T_cam = geo.look_at(np.array([0.3, 0.0, 0.4]), np.array([0.6, 0.05, 0.1]))
    obj = np.array([0.62, 0.08, 0.12, 1.0])
    turned = turned_about(T_cam, obj[:2], np.radians(35.0))
    assert np.allclose(geo.invert(turned) @ turned_about(np.eye(4), obj[:2], np.radians(35.0)) @ obj,
                       geo.invert(T_cam) @ obj)
    # the object itself is on the axis: it stays put, and the camera moved 0.3 m * 2 sin(17.5 deg) sideways
    assert np.allclose(turned_about(np.eye(4), obj[:2], 0.7) @ obj, obj)
    moved = np.linalg.norm(turned[:2, 3] - T_cam[:2, 3])
    assert abs(moved - 2 * np.linalg.norm(T_cam[:2, 3] - obj[:2]) * np.sin(np.radians(17.5))) < 1e-9


def test_views_agree_where_their_bearings_cross_near_each_estimate():
    truth = np.array([0.60, 0.0])
    eyes = np.array([[0.30, 0.0], [0.60 - 0.3 * np.cos(np.radians(35)), 0.3 * np.sin(np.radians(35))]])
    rays = (truth - eyes) / np.linalg.norm(truth - eyes, axis=1)[:, None]
    # 28 mm beyond along one view, 27 mm short along the other: 52 mm apart, both of one glass
    estimates = truth + np.array([0.028, -0.027])[:, None] * rays
    assert np.linalg.norm(estimates[0] - estimates[1]) > 0.05
    assert bearings_agree(estimates, eyes, 0.05)
    # the second view took another glass 15 cm to the side of the first
    other = np.array([estimates[0], truth + [0.0, 0.15]])
    assert not bearings_agree(other, eyes, 0.05)
