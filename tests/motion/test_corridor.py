"""Centring the open fingers between obstacles (the tight shelf's dividers, neighbouring bottles)."""

import numpy as np

from delta_bt import geometry as geo
from delta_bt.motion.corridor import ONE_SIDED_CLEARANCE, entry_turn, lateral_shift
from delta_bt.world.scene import Fixture

# A grasp at the origin: tool z (approach) along world x, closing axis (tool y) along world y.
GRASP = geo.transform(np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), (0.0, 0.0, 0.1))
ARGS = dict(opening=0.078, thickness=0.01, pad_half_width=0.01, z_range=(-0.185, 0.015), limit=0.003)


def wall(y, name):
    return Fixture(name, "box", (0.25, 0.015, 0.28), geo.transform(t=(0.05, y, 0.14)), (1, 1, 1, 1), True)


def test_fingers_centre_between_two_walls():
    # walls' inner faces at +0.0545 and -0.0505: the corridor's middle is 2 mm to +y
    walls = {"a": wall(0.062, "a"), "b": wall(-0.058, "b")}
    assert np.isclose(lateral_shift(GRASP, walls, **ARGS), 0.002, atol=1e-9)


def test_one_wall_pushes_the_fingers_away_and_the_shift_is_bounded():
    near = {"a": wall(0.0575, "a")}  # inner face 50 mm away: the finger's outer face is at 49 mm
    assert np.isclose(lateral_shift(GRASP, near, **ARGS), 0.05 - ONE_SIDED_CLEARANCE - 0.049)
    nearer = {"a": wall(0.0535, "a")}  # 46 mm: it would take 6 mm, bounded by the inner faces' 3 mm
    assert np.isclose(lateral_shift(GRASP, nearer, **ARGS), -ARGS["limit"])
    far = {"a": wall(0.5, "a")}
    assert lateral_shift(GRASP, far, **ARGS) == 0.0
    assert lateral_shift(GRASP, {}, **ARGS) == 0.0


def test_obstacles_beside_the_swept_corridor_do_not_count():
    above = Fixture("top", "box", (0.25, 0.3, 0.015), geo.transform(t=(0.05, 0.0, 0.3)), (1, 1, 1, 1), True)
    assert lateral_shift(GRASP, {"top": above}, **ARGS) == 0.0


def side_grasp(xy, z=0.08):
    """A grasp at ``xy`` whose approach runs along the ray from the base, fingers closing across it."""
    a = np.array([xy[0], xy[1], 0.0]) / np.hypot(*xy)
    return geo.transform(np.column_stack([[0, 0, -1], [-a[1], a[0], 0], a]), (xy[0], xy[1], z))


def divider(y, name, yaw=0.0):
    # 250 mm deep from x 0.64, 15 mm thick, 280 mm tall from the shelf floor at 0.03
    T = geo.transform(geo.rot_z(yaw), (0.765, y, 0.17))
    return Fixture(name, "box", (0.25, 0.015, 0.28), T, (1, 1, 1, 1), False)


TURN_ARGS = dict(opening=0.08, thickness=0.01, depth=0.12, heights=(0.07, 0.09), max_turn=np.radians(20.0))


def test_an_entry_off_the_base_ray_is_laid_along_the_dividers_beside_it():
    # A compartment centred 120 mm left of the base ray's x axis, 695 mm out: the ray is
    # atan(0.12 / 0.695) = 9.80 degrees off the dividers, which run along x.
    grasp = side_grasp((0.695, 0.12))
    walls = [divider(0.12 + 0.06, "left"), divider(0.12 - 0.06, "right")]
    turn = entry_turn(grasp, walls, **TURN_ARGS)
    assert np.isclose(np.degrees(turn), -9.796, atol=1e-3)
    turned = geo.rot_z(turn) @ grasp[:3, :3]
    np.testing.assert_allclose(turned[:2, 2], [1.0, 0.0], atol=1e-12)  # now along +x, the dividers' way
    # one wall is enough; a wall turned the other way by 4 degrees averages in
    assert np.isclose(entry_turn(grasp, walls[:1], **TURN_ARGS), turn)
    skew = [walls[0], divider(0.12 - 0.06, "right", yaw=np.radians(4.0))]
    assert np.isclose(np.degrees(entry_turn(grasp, skew, **TURN_ARGS)), -9.796 + 2.0, atol=1e-3)


def test_what_is_not_a_wall_beside_the_entry_turns_nothing():
    grasp = side_grasp((0.695, 0.12))
    far = [divider(0.12 + 0.2, "far")]  # 140 mm aside: beyond a finger's reach
    short = [Fixture("post", "box", (0.04, 0.015, 0.28), geo.transform(t=(0.7, 0.18, 0.17)), (1, 1, 1, 1), False)]
    board = [Fixture("board", "box", (0.25, 0.345, 0.015), geo.transform(t=(0.765, 0.0, 0.3)), (1, 1, 1, 1), True)]
    steep = [divider(0.12 + 0.06, "steep", yaw=np.radians(35.0))]  # would turn it by more than 20 degrees
    for fixtures in (far, short, board, steep, []):
        assert entry_turn(grasp, fixtures, **TURN_ARGS) == 0.0
    down = geo.transform(np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]]), (0.695, 0.12, 0.2))
    assert entry_turn(down, [divider(0.18, "left")], **TURN_ARGS) == 0.0  # from above: no entry to turn


def test_a_grasp_corridor_turns_the_entry_along_the_dividers_and_centres_the_fingers(robot):
    from delta_bt.motion.corridor import GraspCorridor
    from delta_bt.world.collision_map import CollisionMap

    grasp = side_grasp((0.695, 0.12))
    walls = (divider(0.12 + 0.06, "left"), divider(0.12 - 0.06, "right"))
    corridor = GraspCorridor(robot, CollisionMap((), walls), width=0.08, radius=0.03)
    assert np.isclose(np.degrees(corridor.entry_turn(grasp)), -9.796, atol=1e-3)  # as entry_turn above
    # A grasp along +x at y = 0.122, closing along y: the dividers' inner faces at 0.1725 and
    # 0.0675 leave a corridor whose middle is 2 mm to -y of it. The object (grasp at its axis, tool
    # frame = object frame) moves there, within (80 - 60) / 2 - 2 = 8 mm.
    T_base_obj = geo.transform(np.column_stack([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), (0.72, 0.122, 0.1))
    centred = corridor.centred(T_base_obj, np.eye(4))
    np.testing.assert_allclose(centred[:3, 3] - T_base_obj[:3, 3], [0.0, -0.002, 0.0], atol=1e-9)
    np.testing.assert_allclose(centred[:3, :3], T_base_obj[:3, :3])
