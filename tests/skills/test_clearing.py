"""The clearing policy on synthetic layouts, the distances worked by hand (m): the robot's base at
the origin, the target at (0.6, 0), so its approach corridor runs along the x axis from x = 0.6
back to x = 0.45 (0.15 m), 0.062 m wide each side of it plus a neighbour's radius."""

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skill_config import POLICIES
from delta_bt.skills.clearing import aside_spot, blockers, parking_spot
from delta_bt.world.scene import Fixture, Location

TARGET, R = np.array([0.6, 0.0]), 0.03
#: a keeps clear of the corridor's axis only beyond 0.062 + 0.03 + 0.02 = 0.112
CLEAR = POLICIES.clear.hand_half_width + R + POLICIES.clear.keep


def test_the_neighbours_in_front_within_the_open_hand_block_nearest_first():
    others = {"a": (np.array([0.50, 0.05]), R),    # 0.10 in front, 0.05 aside < 0.092: blocks
              "b": (np.array([0.50, 0.13]), R),    # 0.13 aside: the hand passes it
              "c": (np.array([0.70, 0.00]), R),    # behind the target: never in the way
              "d": (np.array([0.58, -0.08]), R)}   # 0.02 in front, 0.08 aside: blocks, nearer
    assert blockers(TARGET, others) == ["d", "a"]
    # past the corridor's end (0.15 m in front) a neighbour must be within reach of its end point
    assert blockers(TARGET, {"far": (np.array([0.40, 0.0]), R)}) == ["far"]  # 0.05 beyond it: < 0.092
    assert blockers(TARGET, {"far": (np.array([0.30, 0.0]), R)}) == []


def test_a_blocker_is_set_aside_on_its_location_nearest_where_it_stood_clear_of_the_corridor():
    staging = Location("staging", "table", (0.6, 0.0), (0.3, 0.4), 0.0, 0.0)
    others = {"a": (np.array([0.50, 0.05]), R)}
    spot = aside_spot(staging, "a", R, TARGET, R, others)
    # |y| >= 0.112 beside the corridor; the grid's nearest is (0.50, 0.12), 0.07 from where it stood
    np.testing.assert_allclose(spot, [0.50, 0.12], atol=1e-9)
    # 0.2 m across, |y| <= 0.06 inside its edges: then behind the target, 0.112 from its centre
    narrow = Location("narrow", "table", (0.6, 0.0), (0.3, 0.2), 0.0, 0.0)
    np.testing.assert_allclose(aside_spot(narrow, "a", R, TARGET, R, others), [0.70, 0.06], atol=1e-9)
    # x 0.49..0.61, |y| <= 0.06: nowhere 0.112 from the axis or the target
    small = Location("small", "table", (0.55, 0.0), (0.2, 0.2), 0.0, 0.0)
    assert aside_spot(small, "a", R, TARGET, R, others) is None


def test_with_no_room_on_its_location_it_is_parked_on_the_support_off_every_location():
    table = Fixture("table", "box", (1.4, 1.6, 0.04), geo.transform(t=[0.45, 0.0, -0.02]), (1, 1, 1, 1), True)
    staging = Location("staging", "table", (0.6, 0.0), (0.2, 0.19), 0.0, 0.0)
    wall = Fixture("wall", "box", (0.3, 0.02, 0.3), geo.transform(t=[0.45, 0.25, 0.15]), (1, 1, 1, 1), False)
    others = {"a": (np.array([0.50, 0.05]), R)}
    support, spot = parking_spot([table], [staging], "a", R, TARGET, R, others, fixtures=[table, wall])
    assert support is table
    # off the location grown by 0.05 (x < 0.45 or |y| > 0.145) and 0.112 from the corridor: beside
    # it, (0.50, 0.15) is 0.100 from where it stood; before the location, 0.112 from the corridor's
    # end (0.45, 0), (0.44, 0.12) is 0.120 from that end and 0.092 from where it stood ((0.44, 0.11)
    # is 0.1105 from the end: too near)
    np.testing.assert_allclose(spot, [0.44, 0.12], atol=1e-9)
    assert np.linalg.norm(spot) <= 0.65 and abs(spot[1] - 0.25) >= 0.05
