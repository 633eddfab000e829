"""How wide the fingers open for a grasp: wide first where the stroke allows, then just clear."""

import pytest

from delta_bt.bt.robot_skills import GRASP_CLEARANCE, GRASP_WIDE_CLEARANCE, grasp_openings

STROKE = 0.106  # the Kinova Gen3's RH-P12-RN gripper (config/robots/kinova_gen3/robot.yaml)


def test_a_narrow_glass_tries_the_wide_opening_then_the_close_one_an_opaque_object_only_the_close_one():
    assert GRASP_WIDE_CLEARANCE > GRASP_CLEARANCE
    assert grasp_openings(0.070, STROKE) == pytest.approx((0.100, 0.078))  # a beaker: 100 then 78 mm
    assert grasp_openings(0.066, STROKE, transparent=False) == pytest.approx((0.074,))  # a cola bottle


def test_the_stroke_caps_both_and_a_capped_wide_opening_is_still_tried_when_wider():
    assert grasp_openings(0.090, STROKE) == pytest.approx((0.106, 0.098))  # a measuring cup: the full stroke first
    assert grasp_openings(0.100, STROKE) == pytest.approx((0.106,))  # 100 + 8 mm is past the stroke: one try
