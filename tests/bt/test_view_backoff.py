"""A view that must show an object backs off along its optical axis until the object lies beyond
the stereo depth's nearest range."""

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.bt.views import backed_off
from delta_bt.perception.depth import SGBMDepth, SimLearnedStereo
from delta_bt.perception.image_stereo import ImageStereo

#: The camera's optical frame in the tool frame: 5 cm along the tool's y, looking along its z.
T_TOOL_CAM = geo.transform(t=[0.0, 0.05, 0.0])


def _looking_down_x(eye):
    """A tool pose whose camera, at ``eye``, looks along the base's +x."""
    R = geo.look_at(np.asarray(eye, float), np.asarray(eye, float) + [1.0, 0.0, 0.0])[:3, :3]
    return geo.transform(R, eye) @ geo.invert(T_TOOL_CAM)


def test_points_nearer_than_the_range_move_the_camera_back_by_the_deficit_along_its_axis():
    T_tool = _looking_down_x([0.0, 0.0, 0.5])
    points = np.array([[0.15, 0.0, 0.5], [0.30, 0.02, 0.45]])  # the nearest 15 cm ahead
    moved = backed_off(T_tool, T_TOOL_CAM, points, 0.24)
    cam, cam0 = moved @ T_TOOL_CAM, T_tool @ T_TOOL_CAM
    assert cam[:3, 3] == pytest.approx(cam0[:3, 3] - [0.09, 0.0, 0.0])  # 24 - 15 cm back, along -x
    assert cam[:3, :3] == pytest.approx(cam0[:3, :3])  # the same direction: the object stays in view
    assert min((points - cam[:3, 3]) @ cam[:3, 2]) == pytest.approx(0.24)


def test_a_view_whose_points_lie_beyond_the_range_is_kept():
    T_tool = _looking_down_x([0.0, 0.0, 0.5])
    points = np.array([[0.40, 0.0, 0.5]])
    assert backed_off(T_tool, T_TOOL_CAM, points, 0.24) == pytest.approx(T_tool)


def test_the_nearest_depth_follows_the_disparity_range():
    fx, baseline = 338.0, 0.063  # px, m: fx * b = 21.3 px m
    assert ImageStereo(num_disparities=96).nearest(fx, baseline) == pytest.approx(fx * baseline / 96)  # 0.22 m
    assert SGBMDepth(num_disparities=128).nearest(fx, baseline) == pytest.approx(fx * baseline / 128)
    assert SimLearnedStereo().nearest(fx, baseline) == pytest.approx(fx * baseline / 96)  # refines the matcher's
