"""The executive on the simulated robot: the real skills (perception, retargeted demonstrations,
motion planning) behind a compiled tree."""

import py_trees
import pytest
from helpers import SCENES
from py_trees.common import Status

from delta_bt.bt.executive import run_tree
from delta_bt.cli import main


@pytest.fixture(autouse=True)
def clean_blackboard():
    yield
    py_trees.blackboard.Blackboard.clear()


def test_a_compiled_pick_runs_on_the_simulated_robot(tmp_path):
    tree = tmp_path / "pick.yaml"
    assert main(["compile", "Pick up the blue beaker.", "--scene", str(SCENES / "chemical_lab.yaml"),
                 "-o", str(tree)]) == 0
    result = run_tree(tree, max_seconds=120)
    assert result.status == Status.SUCCESS, result.failure
    assert result.sim.held_object == "blue_beaker"
    assert [line.split(":")[0] for line in result.skills.log] == [
        "(face lab_area home)", "(lookfor blue_beaker lab_area)", "(pick blue_beaker lab_area)"]
    assert not any(e.kind == "collision" for e in result.events)
