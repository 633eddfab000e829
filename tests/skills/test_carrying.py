"""Carrying a container: the tilt limit between skills, and the tool pose that holds it upright."""

from types import SimpleNamespace

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.bt.views import VIEW_AIM_HOLDING, view_pose
from delta_bt.skills.carrying import CARRY_TILT, carry_tilt, upright_tool
from delta_bt.world.scene import Location

#: A side grasp, level: the tool's z (its approach) horizontal, the object's axis along the tool's -x.
T_TOOL_OBJ = geo.transform(geo.rot_y(-np.pi / 2), [0.0, 0.0, 0.02])


def _tilt(T_base_tool, T_tool_obj=T_TOOL_OBJ):
    return np.degrees(geo.tilt_angle((T_base_tool @ T_tool_obj)[:3, :3]))


def test_a_container_is_carried_within_the_carry_tilt_or_the_tilt_it_already_has(catalogue):
    beaker = catalogue["beaker"]
    assert carry_tilt(beaker) == pytest.approx(CARRY_TILT)
    assert carry_tilt(beaker, np.radians(70.0)) == pytest.approx(np.radians(70.0))  # no further than now
    assert carry_tilt(SimpleNamespace(has_opening=False)) is None  # nothing to spill
    assert carry_tilt(None) is None


def test_upright_tool_turns_the_tool_about_its_origin_by_the_least_rotation():
    down = geo.transform(geo.rot_y(np.pi), [0.4, 0.1, 0.5])  # the tool points straight down
    assert _tilt(down) == pytest.approx(90.0)  # a side grasp lies on its side there
    up = upright_tool(down, T_TOOL_OBJ)
    assert _tilt(up) == pytest.approx(0.0, abs=1e-6)
    assert up[:3, 3] == pytest.approx(down[:3, 3])
    turned = np.degrees(np.arccos((np.trace(down[:3, :3].T @ up[:3, :3]) - 1) / 2))
    assert turned == pytest.approx(90.0)  # a quarter turn, no more
    assert upright_tool(up, T_TOOL_OBJ) == pytest.approx(up)  # held upright already: unchanged
    upside_down = geo.transform(geo.rot_y(-np.pi / 2), [0.4, 0.1, 0.5])
    assert _tilt(upside_down) == pytest.approx(180.0)
    assert _tilt(upright_tool(upside_down, T_TOOL_OBJ)) == pytest.approx(0.0, abs=1e-6)


def test_a_holding_view_tilts_a_side_grasp_less_than_the_carry_tilt(robot):
    # the views that the skills move to with an object in the gripper must be reachable within the limit
    loc = Location("bench", "table", (0.6, 0.0), (0.3, 0.3), 0.0, 0.0)
    T = view_pose(robot, loc, VIEW_AIM_HOLDING)
    level = geo.transform(geo.rot_z(np.arctan2(T[1, 2], T[0, 2])) @ geo.rot_y(np.pi / 2))  # tool z level, same heading
    T_tool_obj = geo.invert(level) @ geo.transform()  # what that level tool holds upright
    assert _tilt(T, T_tool_obj) == pytest.approx(51.7, abs=0.5)  # atan(0.38 / 0.30)
    assert np.radians(_tilt(T, T_tool_obj)) < CARRY_TILT


def test_a_demonstration_is_carried_over_to_the_object_as_held():
    from delta_bt.skills.carrying import held_demonstration

    demo = np.stack([geo.transform(t=(0.0, 0.0, 0.1)), np.eye(4)])
    hands = np.stack([geo.transform(np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), (0.0, 0.0, 0.1))] * 2)
    # held with the tool's axis 30 degrees round the object's axis from its x
    T_obj_tool = geo.transform(geo.rot_z(np.radians(30.0)) @ np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]),
                               (0.0, 0.0, 0.08))
    same, tool, turn = held_demonstration(demo, hands, T_obj_tool, symmetric=False)
    np.testing.assert_array_equal(same, demo)
    np.testing.assert_array_equal(tool, T_obj_tool)
    assert turn == 0.0
    spun, tool, turn = held_demonstration(demo, hands, T_obj_tool, symmetric=True)
    assert np.isclose(np.degrees(turn), 30.0)
    np.testing.assert_allclose(tool[:3, 2], [1.0, 0.0, 0.0], atol=1e-12)  # the approach along the object's x
    np.testing.assert_allclose(tool[:3, 3], [0.0, 0.0, 0.08], atol=1e-12)
    np.testing.assert_allclose(spun[:, :3, 0], [[1.0, 0.0, 0.0]] * 2, atol=1e-12)  # x: the hand's approach
    np.testing.assert_allclose(spun[:, :3, 3], demo[:, :3, 3])

