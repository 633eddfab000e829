"""A grasp's shaped motions (skills.grasping): the sides in order, centred, straight at the end."""

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.skills.grasping import CLEARANCE, WIDE_CLEARANCE, at_grasp_band, grasp, grasp_sides, openings, pitched
from delta_bt.skills.shaping import PerturbationSchedule

# A side grasp in the object frame: tool z (approach) along the object's x, closing along its y,
# 80 mm above its base; the demonstration comes 20 cm straight in along the approach.
R_GRASP = np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]])
DEMO = np.stack([geo.transform(R_GRASP, (-0.2 + 0.01 * k, 0.0, 0.08)) for k in range(21)])
ONE_STEP = PerturbationSchedule(translations=(0.01,), rotations=())  # 7 offsets: none, then ±x, ±y, ±z


class FixedCorridor:
    """A corridor that turns every entry by ``turn`` rad and moves every object 5 mm to +y."""

    def __init__(self, turn):
        self.turn = turn

    def entry_turn(self, T_base_grasp):
        return self.turn

    def centred(self, T_base_obj, T_obj_grasp):
        return geo.transform(t=(0.0, 0.005, 0.0)) @ T_base_obj


def test_a_grasp_faces_the_base_then_tries_each_perturbation_then_other_sides():
    # The object 0.6 m out along the base's y axis, its frame turned 30 degrees: facing the base
    # turns it so that the approach (its x) points along +y, the ray from the base.
    T_base_obj = geo.transform(geo.rot_z(np.radians(30.0)), (0.0, 0.6, 0.0))
    out = list(grasp_sides(T_base_obj, DEMO[-1], ONE_STEP, FixedCorridor(0.0), turns=(np.pi / 2,)))
    assert [o for _, o in out] == [(0.0, 0.0, 0.0, 0.0), (0.01, 0.0, 0.0, 0.0), (-0.01, 0.0, 0.0, 0.0),
                                   (0.0, 0.01, 0.0, 0.0), (0.0, -0.01, 0.0, 0.0), (0.0, 0.0, 0.01, 0.0),
                                   (0.0, 0.0, -0.01, 0.0), (0.0, 0.0, 0.0, np.pi / 2)]
    first, plus_x = out[0][0], out[1][0]
    np.testing.assert_allclose(first[:2, 0], [0.0, 1.0], atol=1e-12)  # its x along the ray
    np.testing.assert_allclose(first[:3, 3], [0.0, 0.605, 0.0], atol=1e-12)  # centred: 5 mm to +y
    np.testing.assert_allclose(plus_x[:3, 3], [0.0, 0.615, 0.0], atol=1e-12)  # then 10 mm along its x
    side = out[-1][0]  # a quarter turn about its axis, centred, not perturbed
    np.testing.assert_allclose(side[:2, 0], [-1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(side[:3, 3], [0.0, 0.605, 0.0], atol=1e-12)


def test_walls_beside_the_entry_turn_the_first_side_which_alone_is_perturbed():
    T_base_obj = geo.transform(t=(0.6, 0.0, 0.0))
    out = list(grasp_sides(T_base_obj, DEMO[-1], ONE_STEP, FixedCorridor(np.radians(10.0)), turns=()))
    assert len(out) == 7 + 1  # every offset about the turned side, then the unturned one, unperturbed
    np.testing.assert_allclose(np.degrees(np.arctan2(out[0][0][1, 0], out[0][0][0, 0])), 10.0)
    assert out[-1][1] == (0.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(out[-1][0][:2, 0], [1.0, 0.0], atol=1e-12)


def test_a_grasp_ends_on_its_pose_after_a_straight_entry_along_the_tool_axis():
    T_base_obj = geo.transform(t=(0.6, 0.0, 0.0))
    current = geo.transform(R_GRASP, (0.3, 0.0, 0.3))
    first = next(grasp(T_base_obj, DEMO, current, ONE_STEP, FixedCorridor(0.0), straight=0.1, gap=0.03))
    final = first.waypoints[-1]
    np.testing.assert_allclose(final[:3, 3], [0.6, 0.005, 0.08], atol=1e-9)  # the grasp, centred
    np.testing.assert_allclose(final[:3, :3], R_GRASP, atol=1e-9)
    line = first.waypoints[np.linalg.norm(first.waypoints[:, :3, 3] - final[:3, 3], axis=1) <= 0.1 + 1e-9]
    assert len(line) >= 11  # every 10 mm over the last 100 mm
    for T in line:  # on the grasp's approach axis, as oriented at the end
        np.testing.assert_allclose(T[1:3, 3], final[1:3, 3], atol=1e-9)
        np.testing.assert_allclose(T[:3, :3], R_GRASP, atol=1e-9)


def test_a_pitched_grasp_closes_at_the_same_point_level_with_the_hand_above():
    tilted = pitched(DEMO, np.radians(30.0))
    final = tilted[-1]
    np.testing.assert_allclose(final[:3, 3], DEMO[-1, :3, 3], atol=1e-12)  # the same grasp point
    np.testing.assert_allclose(final[:3, 1], [0.0, 1.0, 0.0], atol=1e-12)  # closing axis still level
    np.testing.assert_allclose(final[:3, 2], [np.cos(np.radians(30.0)), 0.0, -0.5], atol=1e-12)  # descends 30 deg
    # the demonstration's start, 20 cm back along the approach, is now 10 cm above the grasp
    np.testing.assert_allclose(tilted[0, :3, 3], [-0.2 * np.cos(np.radians(30.0)), 0.0, 0.08 + 0.1], atol=1e-12)


def test_pitched_grasps_come_after_every_level_one_each_facing_the_base():
    T_base_obj = geo.transform(t=(0.6, 0.0, 0.0))
    current = geo.transform(R_GRASP, (0.3, 0.0, 0.3))
    out = list(grasp(T_base_obj, DEMO, current, ONE_STEP, FixedCorridor(0.0), turns=(np.pi / 2,),
                     pitches=(np.radians(20.0), np.radians(40.0))))
    assert len(out) == 7 + 1 + 2
    level = [c.waypoints[-1][2, 2] for c in out[:8]]
    np.testing.assert_allclose(level, 0.0, atol=1e-9)
    for c, angle in zip(out[8:], (20.0, 40.0)):
        final = c.waypoints[-1]
        np.testing.assert_allclose(final[:3, 2], [np.cos(np.radians(angle)), 0.0, -np.sin(np.radians(angle))],
                                   atol=1e-9)  # along the ray from the base, descending
        np.testing.assert_allclose(final[:3, 3], [0.6, 0.005, 0.08], atol=1e-9)  # centred, unperturbed
        assert c.offset == (0.0, 0.0, 0.0, 0.0)


STROKE = 0.106  # the Kinova Gen3's RH-P12-RN gripper (config/robots/kinova_gen3/robot.yaml)


def test_a_narrow_glass_tries_the_wide_opening_then_the_close_one_an_opaque_object_only_the_close_one():
    assert WIDE_CLEARANCE > CLEARANCE
    assert openings(0.070, STROKE) == pytest.approx((0.100, 0.078))  # a beaker: 100 then 78 mm
    assert openings(0.066, STROKE, transparent=False) == pytest.approx((0.074,))  # a cola bottle


def test_the_stroke_caps_both_and_a_capped_wide_opening_is_still_tried_when_wider():
    assert openings(0.090, STROKE) == pytest.approx((0.106, 0.098))  # a measuring cup: the full stroke first
    assert openings(0.100, STROKE) == pytest.approx((0.106,))  # 100 + 8 mm is past the stroke: one try


def test_the_grasp_lands_mid_band_level_and_on_the_axis_of_a_symmetric_object():
    # The demonstrated grasp 80 mm up, 4 mm beside the axis, rolled 2 degrees about its approach.
    roll = geo.transform(geo.rot_z(np.radians(2.0)))
    demo = np.stack([T @ roll for T in DEMO])
    demo[:, 1, 3] += 0.004
    out = at_grasp_band(demo, (0.10, 0.14), symmetric=True)
    np.testing.assert_allclose(out[-1, :3, 3], [0.0, 0.0, 0.12], atol=1e-12)  # mid band, on the axis
    np.testing.assert_allclose(out[-1, :3, 1], [0.0, 1.0, 0.0], atol=1e-12)  # closing axis level
    np.testing.assert_allclose(out[-1, :3, 2], demo[-1, :3, 2], atol=1e-12)  # the approach kept
    np.testing.assert_allclose(out[0, :3, 3] - out[-1, :3, 3], demo[0, :3, 3] - demo[-1, :3, 3], atol=1e-3)
    kept = at_grasp_band(demo, (0.10, 0.14), symmetric=False)  # a handle's side: only the height moves
    np.testing.assert_allclose(kept[:, :3, 3] - demo[:, :3, 3], np.tile([0.0, 0.0, 0.04], (len(demo), 1)))
    np.testing.assert_allclose(kept[:, :3, :3], demo[:, :3, :3])
