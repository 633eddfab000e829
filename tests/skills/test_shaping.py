"""Fitting demonstrations to novel objects and places: the straight grasp entry, facing the base,
the spout-over-rim pour transfer, the hand-given yaw of symmetric objects, shelf places."""

import numpy as np
from test_retarget import demo_trajectory

from delta_bt import geometry as geo
from delta_bt.skills.placing import (
    back_spot,
    between_spot,
    depth_axis,
    enter_under,
    entry_length,
    headroom,
    release_width,
    taken_by,
)
from delta_bt.skills.retarget import facing_base, hand_yaw, straighten, transfer_pour
from delta_bt.world.scene import Fixture, Location


def test_straighten_ends_on_the_grasp_axis_with_the_final_orientation():
    demo = demo_trajectory()
    out = straighten(demo, straight=0.08, gap=0.03, step=0.01)
    final = demo[-1]
    np.testing.assert_allclose(out[-1], final, atol=1e-12)
    line = out[np.linalg.norm(out[:, :3, 3] - final[:3, 3], axis=1) <= 0.08 + 1e-9]
    assert len(line) >= 9
    for T in line:  # on the line through the target along its tool z, as oriented at the end
        offset = T[:3, 3] - final[:3, 3]
        np.testing.assert_allclose(np.cross(offset, final[:3, 2]), 0.0, atol=1e-9)
        assert offset @ final[:3, 2] <= 1e-12  # behind the target
        np.testing.assert_allclose(T[:3, :3], final[:3, :3], atol=1e-12)
    steps = np.linalg.norm(np.diff(out[:, :3, 3], axis=0), axis=1)
    assert steps.max() <= 0.035  # the turn onto the line is interpolated, never a jump


def test_facing_base_points_the_final_tool_axis_along_the_ray_from_the_base():
    demo = demo_trajectory()
    T_obj = geo.transform(geo.rot_z(2.0), (0.5, 0.3, 0.0))
    turned = facing_base(T_obj, demo)
    z = (turned @ demo[-1])[:3, 2]
    ray = np.array([0.5, 0.3]) / np.hypot(0.5, 0.3)
    np.testing.assert_allclose(z[:2] / np.linalg.norm(z[:2]), ray, atol=1e-9)
    np.testing.assert_allclose(turned[:3, 3], T_obj[:3, 3])  # turned about its own axis only
    np.testing.assert_allclose(turned[:3, 2], T_obj[:3, 2], atol=1e-12)


def _tilting_pour(height, rim, ref_height, n=20):
    """An object tilted about its x axis up to 110 deg with its spout held over the container's axis,
    ``height + 0.02`` above its rim (as the recorder scripts it)."""
    spout_local = np.array([0.0, -rim, height])
    above = np.array([0.0, 0.0, ref_height + height + 0.02])
    out = []
    for theta in np.radians(np.linspace(0.0, 110.0, n)):
        R = geo.rot_x(theta)
        out.append(geo.transform(R, above - R @ spout_local))
    return np.array(out)


def _spouts(T, rim, height):
    out = []
    for M in T:
        down = M[:3, :3].T @ [0.0, 0.0, -1.0]
        side = np.array([down[0], down[1], 0.0])
        side = side / np.linalg.norm(side) if np.linalg.norm(side) > 0.17 else np.zeros(3)
        out.append(M @ np.r_[side * rim + [0.0, 0.0, height], 1.0])
    return np.array(out)[:, :3]


def test_a_pour_transfers_to_another_object_and_container_spout_over_the_opening():
    demo = _tilting_pour(height=0.215, rim=0.010, ref_height=0.095)
    new = transfer_pour(demo, 0.215, 0.010, 0.095, height=0.10, rim=0.033, ref_height=0.26)
    tilted = np.degrees(np.arccos(np.clip(new[:, 2, 2], -1, 1))) > 30.0
    spouts = _spouts(new, 0.033, 0.10)[tilted]
    np.testing.assert_allclose(spouts[:, :2], 0.0, atol=1e-6)  # over the opening's middle
    # raised with the container's rim: the demonstrated spout height over the rim is kept
    np.testing.assert_allclose(spouts[:, 2], 0.095 + 0.215 + 0.02 + (0.26 - 0.095), atol=1e-6)
    np.testing.assert_allclose(new[:, :3, :3], demo[:, :3, :3])  # orientations as demonstrated


def test_hand_yaw_takes_a_symmetric_objects_yaw_from_the_hand():
    rng = np.random.default_rng(3)
    hand = np.array([geo.transform(geo.rot_z(0.4) @ geo.rot_y(np.pi / 2) @ geo.rot_z(t), (0.1, 0, 0.05))
                     for t in np.linspace(0, 1, 6)])
    # parsed object frames: upright, spun about their own axis at random
    parsed = np.array([geo.transform(geo.rot_z(rng.uniform(-np.pi, np.pi)), (0.0, 0.0, 0.0)) for _ in hand])
    fixed = hand_yaw(parsed, hand)
    for M, E in zip(fixed, hand):
        np.testing.assert_allclose(M[:3, :3] @ M[:3, :3].T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(M[:3, 2], [0.0, 0.0, 1.0], atol=1e-12)
        x = E[:3, 2] - E[:3, 2] @ M[:3, 2] * M[:3, 2]
        np.testing.assert_allclose(M[:3, 0], x / np.linalg.norm(x), atol=1e-12)


BOARD = Fixture("shelf/top", "box", (0.3, 0.4, 0.015), geo.transform(t=(0.7, 0.0, 0.3075)), (1, 1, 1, 1), True)
FLOOR = Fixture("shelf/bottom", "box", (0.3, 0.4, 0.015), geo.transform(t=(0.7, 0.0, 0.0075)), (1, 1, 1, 1), True)


def test_headroom_is_the_room_under_a_board_and_infinite_in_the_open():
    fixtures = {f.name: f for f in (BOARD, FLOOR)}
    assert np.isclose(headroom(np.array([0.7, 0.0]), 0.015, 0.2, 0.035, fixtures), 0.3 - 0.215)
    assert headroom(np.array([0.2, 0.0]), 0.0, 0.2, 0.035, fixtures) == np.inf


def test_enter_under_keeps_below_the_board_and_slides_in_along_the_tool_axis():
    final = geo.transform(np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), (0.7, 0.0, 0.1))
    lowering = np.array([geo.transform(final[:3, :3], (0.7, 0.0, 0.1 + h)) for h in np.linspace(0.12, 0.0, 13)])
    out = enter_under(lowering, rise=0.05, entry=0.1, step=0.01)
    assert out[:, 2, 3].max() <= 0.15 + 1e-12
    np.testing.assert_allclose(out[-1], final)
    entry = out[:10]
    np.testing.assert_allclose(entry[:, 2, 3], 0.15)  # horizontal, at the kept height
    np.testing.assert_allclose(entry[:, 1, 3], 0.0)
    assert np.all(np.diff(entry[:, 0, 3]) > 0) and np.isclose(entry[0, 0, 3], 0.6)  # along +x (tool z)


def test_a_shelf_fills_from_the_back():
    shelf = Location("shelf", "shelf/bottom", (0.7, 0.0), (0.3, 0.4), 0.0, 0.015)
    spot = back_spot(shelf, radius=0.035)
    np.testing.assert_allclose(depth_axis(shelf), [1.0, 0.0])
    assert np.isclose(spot[1], 0.0) and 0.785 <= spot[0] <= 0.85 - 0.035 - 0.02 + 1e-9  # 5 mm steps
    assert shelf.contains(spot + [0.035 + 0.02, 0.0])


def test_a_place_near_the_front_of_a_shelf_enters_only_as_far_as_it_must():
    # The board spans x 0.55 to 0.85; the tool points along +x into the shelf.
    fixtures = {f.name: f for f in (BOARD, FLOOR)}
    tool = geo.transform(np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), (0.6, 0.0, 0.1))[None]
    near_front = entry_length(tool, np.array([0.58, 0.0]), 0.015, 0.2, 0.035, fixtures, longest=0.1, step=0.01)
    assert np.isclose(near_front, 0.08)  # out from under 7 cm back (0.51 + 0.035 < 0.55), plus a step
    deep = entry_length(tool, np.array([0.8, 0.0]), 0.015, 0.2, 0.035, fixtures, longest=0.1, step=0.01)
    assert deep == 0.1


def test_between_two_objects_is_the_middle_of_the_free_stretch_of_their_line():
    # a (r 30 mm) at the origin, b (r 50 mm) 300 mm along +y; the placed object r 35 mm keeps 10 mm:
    # it may stand from 30 + 35 + 10 = 75 mm to 300 - 50 - 35 - 10 = 205 mm along, the middle 140 mm.
    xy, why = between_spot(np.array([0.0, 0.0]), 0.03, np.array([0.0, 0.3]), 0.05, 0.035, keep=0.01)
    assert why == ""
    np.testing.assert_allclose(xy, [0.0, 0.14], atol=1e-12)
    # equal neighbours: the midpoint, whichever is named first
    xy, _ = between_spot(np.array([0.4, 0.1]), 0.04, np.array([0.6, -0.1]), 0.04, 0.03)
    np.testing.assert_allclose(xy, [0.5, 0.0], atol=1e-12)


def test_between_two_objects_too_close_together_is_refused_with_the_room_it_needs():
    # 150 mm apart; it needs 30 + 50 + 2 * (35 + 10) = 170 mm
    xy, why = between_spot(np.array([0.0, 0.0]), 0.03, np.array([0.15, 0.0]), 0.05, 0.035, keep=0.01)
    assert xy is None
    assert why == "150 mm apart centre to centre, and it needs 170 mm (70 mm wide, 10 mm kept on each side)"


def test_a_spot_is_taken_by_an_object_standing_within_its_keep():
    others = {"beaker": (np.array([0.0, 0.12]), 0.035), "cola": (np.array([0.3, 0.0]), 0.033)}
    # 35 + 35 + 10 = 80 mm: the beaker 120 mm off is clear, 79 mm off it is in the way
    assert taken_by(np.array([0.0, 0.0]), 0.035, others, keep=0.01) is None
    assert taken_by(np.array([0.0, 0.041]), 0.035, others, keep=0.01) == "beaker"


def test_the_hand_lets_go_as_wide_as_the_room_around_allows():
    tried = []

    def free_below(limit):
        def free(width):
            tried.append(round(width, 3))
            return width <= limit
        return free

    # an 80 mm grasp in the open: 30 mm wider, within the 106 mm stroke
    assert release_width(0.08, 0.106, free_below(1.0), (0.03, 0.02)) == 0.106 and tried == [0.106]
    # a 60 mm grasp between neighbours that leave 84 mm: the narrower of the two
    tried.clear()
    assert release_width(0.06, 0.106, free_below(0.084), (0.03, 0.02)) == 0.08 and tried == [0.09, 0.08]
    # nothing free: the narrowest, for the retreat's own check to judge
    assert release_width(0.06, 0.106, free_below(0.0), (0.02, 0.03)) == 0.08



def test_a_place_is_tried_as_demonstrated_about_its_spot_perturbed_then_from_other_sides():
    from delta_bt.skills.shaping import PerturbationSchedule, as_demonstrated

    # The spot 0.5 m out, its frame turned a quarter turn: its x is the base's y. The tool 10 cm
    # above the spot, then at it.
    T_base_spot = geo.transform(geo.rot_z(np.pi / 2), (0.5, 0.0, 0.2))
    T_spot_tool = np.stack([geo.transform(t=(0.0, 0.0, 0.1)), geo.transform(t=(0.02, 0.0, 0.0))])
    schedule = PerturbationSchedule(translations=(0.01,), rotations=(np.radians(3.0),))
    out = list(as_demonstrated(T_base_spot, T_spot_tool, schedule, turns=(np.pi,)))
    assert len(out) == 1 + 6 + 2 + 1
    np.testing.assert_allclose(out[0].waypoints[:, :3, 3], [[0.5, 0.0, 0.3], [0.5, 0.02, 0.2]], atol=1e-12)
    assert out[1].offset == (0.01, 0.0, 0.0, 0.0)  # 10 mm along the spot's x: the base's +y
    np.testing.assert_allclose(out[1].waypoints[1, :3, 3], [0.5, 0.03, 0.2], atol=1e-12)
    assert out[-1].offset == (0.0, 0.0, 0.0, np.pi)  # the other side: the tool's 20 mm now to -y
    np.testing.assert_allclose(out[-1].waypoints[1, :3, 3], [0.5, -0.02, 0.2], atol=1e-12)


def test_a_pour_faces_the_base_beside_the_container():
    from delta_bt.skills.shaping import PerturbationSchedule, pour

    # Over the container's rim, the final tool axis along the container frame's -y: facing the
    # base turns the container so that it points along the ray from the base, here the base's +x.
    R_tool = np.column_stack([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    T_ref_tool = np.stack([geo.transform(R_tool, (0.0, 0.08, 0.15))])
    T_base_container = geo.transform(geo.rot_z(np.radians(50.0)), (0.6, 0.0, 0.1))
    first, *rest = pour(T_base_container, T_ref_tool, PerturbationSchedule(translations=(), rotations=()),
                        turns=(np.pi / 2,))
    np.testing.assert_allclose(first.waypoints[-1, :3, 2], [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(first.waypoints[-1, :3, 3], [0.6 - 0.08, 0.0, 0.25], atol=1e-12)
    assert [c.offset for c in rest] == [(0.0, 0.0, 0.0, np.pi / 2)]
    np.testing.assert_allclose(rest[0].waypoints[-1, :3, 2], [0.0, 1.0, 0.0], atol=1e-12)


def test_the_papers_alignment_is_tried_at_each_perturbation():
    from delta_bt.skills.retarget import retarget
    from delta_bt.skills.shaping import PerturbationSchedule, aligned

    demo = demo_trajectory()
    T_base_obj = geo.transform(t=(0.6, 0.1, 0.0))
    current = geo.transform(t=(0.2, 0.4, 0.3))
    schedule = PerturbationSchedule(translations=(0.005,), rotations=())
    out = list(aligned(T_base_obj, demo, current, schedule))
    assert [c.offset for c in out] == schedule.offsets()
    np.testing.assert_allclose(out[0].waypoints, retarget(T_base_obj, demo, current))
    moved = geo.transform(t=(0.0, 0.0, -0.005)) @ T_base_obj  # the last offset: 5 mm down
    np.testing.assert_allclose(out[-1].waypoints, retarget(moved, demo, current))


def test_a_place_sets_the_object_down_as_held_just_above_its_spot():
    from delta_bt.skills.placing import RELEASE_HEIGHT, place_frames

    # The parsed final pose lies 2 mm off the demonstrated reference and 1 mm up.
    demo = np.stack([geo.transform(t=(0.0, 0.0, 0.12)), geo.transform(t=(0.002, 0.0, 0.001))])
    hands = np.stack([geo.transform(np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), (0.0, 0.0, 0.2))] * 2)
    T_obj_tool = geo.transform(geo.rot_z(np.radians(40.0)) @ np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]),
                               (0.0, 0.0, 0.12))
    T_spot = geo.transform(geo.rot_z(np.pi / 2), (0.5, 0.2, 0.1))
    for symmetric in (False, True):
        T_base_ref, T_ref_tool = place_frames(demo, hands, T_obj_tool, T_spot, symmetric)
        final_tool = T_base_ref @ T_ref_tool[-1]
        # the tool ends where holding the object as grasped puts it, released 4 mm above the spot
        np.testing.assert_allclose(final_tool, geo.transform(t=(0.0, 0.0, RELEASE_HEIGHT)) @ T_spot @ T_obj_tool,
                                   atol=1e-12)
        np.testing.assert_allclose(final_tool[:3, 3], [0.5, 0.2, 0.1 + 0.004 + 0.12], atol=1e-12)
        # and starts 12 cm above that less the parse's 1 mm, its 2 mm aside kept (along the spot's
        # x, the base's y, turned with the grasp where the object's yaw is free)
        start = (T_base_ref @ T_ref_tool[0])[:3, 3] - final_tool[:3, 3]
        assert np.isclose(start[2], 0.119, atol=1e-12) and np.isclose(np.hypot(*start[:2]), 0.002, atol=1e-12)
        if not symmetric:
            np.testing.assert_allclose(start, [0.0, -0.002, 0.119], atol=1e-12)


def test_a_place_under_a_board_is_lowered_to_the_room_left_or_refused():
    from delta_bt.skills.placing import KEEP, under_board

    board = {"b": Fixture("b", "box", (0.3, 0.4, 0.015), geo.transform(t=(0.6, 0.0, 0.2575)), (1, 1, 1, 1), True)}
    spot = geo.transform(t=(0.6, 0.0, 0.0))
    # the tool 12 cm up the object's axis, coming down from 10 cm above its final pose, along +x
    R = np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]])
    W = np.stack([geo.transform(R, (0.6, 0.0, 0.12 + 0.1 - 0.01 * k)) for k in range(11)])
    under, why = under_board(W, spot, 0.2, 0.035, board)  # the board's underside at 0.25: 50 - 10 mm left
    assert why == "" and under[:, 2, 3].max() - W[-1, 2, 3] <= 0.25 - 0.2 - KEEP + 1e-12
    assert under[0, 0, 3] < 0.6 - 0.01  # entering along the tool axis from the open front
    opened, why = under_board(W, spot, 0.2, 0.035, {})  # in the open: the very poses
    assert opened is W and why == ""
    refused, why = under_board(W, spot, 0.235, 0.035, board, "'juice_bottle'")  # 5 mm left: under min_room
    assert refused is None and why == "no room above 'juice_bottle' there (5 mm)"


def test_a_retry_perturbs_farther_within_the_bounds():
    from delta_bt.skills.shaping import PerturbationSchedule

    assert len(PerturbationSchedule.for_attempt(0).offsets()) == 1 + 2 * 6 + 2 * 2  # 5, 10 mm; 3, 6 degrees
    first = PerturbationSchedule.for_attempt(1).offsets()  # 10 mm and 6 degrees, each way
    assert len(first) == 1 + 6 + 2 and first[1] == (0.01, 0.0, 0.0, 0.0) and np.isclose(first[-1][3], -np.radians(6.0))
    second = PerturbationSchedule.for_attempt(2).offsets()  # 15 mm; 9 degrees is past the 8 degree bound
    assert len(second) == 1 + 6 and second[1] == (0.015, 0.0, 0.0, 0.0)
