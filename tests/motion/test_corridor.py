"""Centring the open fingers between obstacles (the tight shelf's dividers, neighbouring bottles)."""

import numpy as np

from delta_bt import geometry as geo
from delta_bt.motion.corridor import ONE_SIDED_CLEARANCE, lateral_shift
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
