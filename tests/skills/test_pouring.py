"""A pour's demonstration carried over to another pair of containers (skills.pouring)."""

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skills.pouring import Vessel, pour_tool_poses


def test_a_pour_keeps_the_spout_where_it_was_for_a_taller_container():
    # Upright all the way (nothing flows), 30 cm over the container: a held container 2 cm taller
    # than the demonstrated one is carried 2 cm lower; the tool holds it 5 cm up its axis.
    demo = np.stack([geo.transform(t=(0.0, 0.1, 0.3)), geo.transform(t=(0.0, 0.05, 0.3))])
    hands = demo.copy()
    poses = pour_tool_poses(demo, hands, geo.transform(t=(0.0, 0.0, 0.05)), False,
                            (Vessel(0.10, 0.03), Vessel(0.2, 0.02)), (Vessel(0.12, 0.03), Vessel(0.2, 0.02)))
    np.testing.assert_allclose(poses[:, :3, 3], [[0.0, 0.1, 0.33], [0.0, 0.05, 0.33]], atol=1e-12)
    np.testing.assert_allclose(poses[:, :3, :3], demo[:, :3, :3])
