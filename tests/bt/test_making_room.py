"""Making room for a grasp on the simulated robot: a bottle boxed in behind two others."""

import numpy as np
import py_trees
from helpers import SCENES
from py_trees.common import Status

from delta_bt.bt.executive import run_tree
from delta_bt.cli import main
from delta_bt.eval.session import OpenedWorld
from delta_bt.world.scene import load_scene


def test_a_boxed_in_bottle_is_reached_by_parking_the_one_in_front_and_putting_it_back(tmp_path):
    # the grocery scene at variation 0: the juice bottle stands behind the cola bottle and the
    # glass bottle, 64 mm apart, narrower than the open hand; the staging area has no free spot
    scene = SCENES / "grocery_stocking.yaml"
    stood = load_scene(scene, 0).objects["cola_bottle"].T_world_object
    tree = tmp_path / "juice.yaml"
    assert main(["compile", "Put the juice bottle on the shelf.", "--scene", str(scene), "-o", str(tree)]) == 0
    world = OpenedWorld()
    try:
        result = run_tree(tree, seed=0, max_seconds=300, world=world)
    finally:
        py_trees.blackboard.Blackboard.clear()
    sim = world.truth.sim
    assert result.status == Status.SUCCESS, result.failure
    juice, cola = sim.object("juice_bottle"), sim.object("cola_bottle")
    assert sim.scene.locations["shelf"].contains(juice.T_world_object[:2, 3]) and juice.upright
    assert cola.location == "staging_area" and cola.upright
    assert np.linalg.norm(cola.T_world_object[:2, 3] - stood[:2, 3]) < 0.02  # put back where it stood
    log = [line.split(":")[0] for line in result.skills.log]
    assert log.count("(pick juice_bottle staging_area)") == 1  # moving it was part of the one pick
    assert not result.skills.memory.parked and "aside_cola_bottle" not in result.skills.env.locations
    assert not any(e.kind == "collision" for e in sim.events) and sim.state.spilled_ml == 0.0
