"""A held object's transit margin, dropped only for the obstacles a motion's ends lie within it of
(delta_bt.motion.margins), and the global planner keeping it where a path can."""

import itertools

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.margins import CheckerPair, transit_checker
from delta_bt.skills.mesh_db import padded
from delta_bt.world.collision_map import Box, CollisionMap
from delta_bt.world.scene import Fixture

MARGIN = 0.005
GAP = 0.003  # from the bottle's side to a wall: clear exactly, within the margin
BELOW = 0.25  # the bottle's base below the tool (m): the walls stand well below the fingers


@pytest.fixture(scope="module")
def setup(robot, catalogue):
    q_a = robot.named("home")
    q_b = q_a + np.array([0.3, 0, 0, 0, 0, 0, 0])  # the base turned: the bottle moves along a circle
    tool = robot.tool_pose(q_a)
    T_tool_object = geo.invert(tool) @ geo.transform(t=tool[:3, 3] - [0.0, 0.0, BELOW])
    bottle = catalogue["cola_bottle"]
    held, grown = (bottle, T_tool_object), (padded(bottle, MARGIN), T_tool_object)
    return q_a, q_b, held, grown


def _bottle(robot, q, held):
    return (robot.tool_pose(q) @ held[1])[:3, 3]


def _wall(name, robot, q, held, gap):
    """A short wall outwards of the bottle (away from the base) at configuration ``q``, ``gap`` (m) from its side."""
    base = _bottle(robot, q, held)
    out = base[:2] / np.linalg.norm(base[:2])
    thickness = 0.004
    centre = np.r_[base[:2] + out * (held[0].footprint_radius + gap + thickness / 2), base[2] + 0.035]
    R = np.column_stack([np.r_[out, 0.0], np.r_[-out[1], out[0], 0.0], [0.0, 0.0, 1.0]])
    return Fixture(name, "box", (thickness, 0.06, 0.05), geo.transform(R, centre), (1, 1, 1, 1), False)


def test_the_map_splits_by_obstacle_name():
    wall = Fixture("wall", "box", (0.1, 0.1, 0.1), np.eye(4), (1, 1, 1, 1), False)
    cmap = CollisionMap((Box((0.0, 0.0, 0.0), (0.1, 0.1, 0.1)), Box((1.0, 0.0, 0.0), (0.1, 0.1, 0.1))), (wall,))
    assert set(cmap.as_fixtures()) == {"wall", "map/0", "map/1"}
    assert cmap.without(["map/0", "wall"]).boxes == (cmap.boxes[1],)
    assert cmap.without(["map/0", "wall"]).fixtures == ()
    assert cmap.only(["map/1"]).boxes == (cmap.boxes[1],) and cmap.only(["wall"]).fixtures == (wall,)


def test_the_margin_is_dropped_only_for_what_an_end_lies_within_it_of(robot, setup):
    q_a, q_b, held, grown = setup
    near_a, near_b = _wall("near_a", robot, q_a, held, GAP), _wall("near_b", robot, q_b, held, GAP)
    cmap = CollisionMap((), (near_a, near_b))
    exact = MotionChecker(robot, cmap, 0.07, held)
    assert exact.valid(q_a) and exact.valid(q_b)
    assert not MotionChecker(robot, cmap, 0.07, grown).valid(q_a)  # each end is within the margin of its wall

    only_a = transit_checker(robot, cmap, 0.07, held, grown, (q_a,))
    assert isinstance(only_a, CheckerPair) and only_a.relaxed == ("near_a",)
    assert only_a.valid(q_a)
    assert not only_a.valid(q_b)  # the other wall keeps its margin: 3 mm is too close to it
    assert only_a.contacts(q_b)[0].body_b == "near_b"

    both = transit_checker(robot, cmap, 0.07, held, grown, (q_a, q_b))
    assert sorted(both.relaxed) == ["near_a", "near_b"]
    assert both.valid(q_a) and both.valid(q_b)


def test_clear_ends_keep_the_margin_everywhere_and_a_touching_end_gets_none(robot, setup):
    q_a, q_b, held, grown = setup
    far = _wall("far", robot, q_a, held, 0.02)
    plain = transit_checker(robot, CollisionMap((), (far,)), 0.07, held, grown, (q_a, q_b))
    assert isinstance(plain, MotionChecker) and plain.valid(q_a)
    touching = _wall("touching", robot, q_a, held, -0.002)  # the exact bottle is in it: no margin helps
    assert transit_checker(robot, CollisionMap((), (touching,)), 0.07, held, grown, (q_a,)) is None


def test_a_callers_plain_margin_checker_is_used_as_it_is_until_an_end_needs_a_margin_dropped(robot, setup):
    q_a, q_b, held, grown = setup
    far_map = CollisionMap((), (_wall("far", robot, q_a, held, 0.02),))
    given = MotionChecker(robot, far_map, 0.07, grown)
    assert transit_checker(robot, far_map, 0.07, held, grown, (q_a, q_b), plain=given) is given
    near_map = CollisionMap((), (_wall("near_a", robot, q_a, held, GAP),))
    mine = MotionChecker(robot, near_map, 0.07, grown)
    pair = transit_checker(robot, near_map, 0.07, held, grown, (q_a,), plain=mine)
    assert isinstance(pair, CheckerPair) and pair.relaxed == ("near_a",) and pair.valid(q_a)


def test_a_plan_keeps_the_margin_where_the_straight_way_only_grazes(robot, setup):
    q_a, q_b, held, grown = setup
    post = _wall("post", robot, (q_a + q_b) / 2, held, 0.002)  # 2 mm from the bottle half way
    cmap = CollisionMap((), (post,))
    exact = MotionChecker(robot, cmap, 0.07, held)
    keep = transit_checker(robot, cmap, 0.07, held, grown, (q_a, q_b))
    assert exact.segment_free(q_a, q_b) and not keep.segment_free(q_a, q_b)
    result = plan_joint_path(exact, q_a, q_b, GlobalPlannerConfig(time_budget_s=2.0), keep=keep)
    assert result.ok and len(result.path) > 2
    assert all(keep.segment_free(a, b) for a, b in itertools.pairwise(result.path))
    # without a margin to keep, the straight way is the plan
    assert len(plan_joint_path(exact, q_a, q_b, GlobalPlannerConfig(time_budget_s=2.0)).path) == 2
