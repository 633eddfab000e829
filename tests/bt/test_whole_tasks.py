"""Whole tasks of the paper on the simulated robot: compile the instruction, run the tree, check
the task from the simulator's state (``delta-bt bench``/``eval`` report the rates over seeds)."""

import json

import py_trees
import pytest
from helpers import SCENES

from delta_bt.cli import main
from delta_bt.world.scene import load_scene


@pytest.fixture(autouse=True)
def clean_blackboard():
    yield
    py_trees.blackboard.Blackboard.clear()


# With the honest perception stack (the learned-stereo and segmentation stand-ins, reconstructed
# meshes), the chemical lab does not yet succeed (overlapping glass in a view, spilled pours) and
# grocery stocking succeeds on fewer than half of the held-out seeds: the issue of honest perception
# stays open for them.
@pytest.mark.parametrize(("task", "seed"), [("tight_shelf", 3)])
def test_a_whole_task_succeeds(task, seed, tmp_path, capsys):
    scene = load_scene(SCENES / f"{task}.yaml", seed)
    tree = tmp_path / "tree.yaml"
    assert main(["compile", scene.instruction(), "--scene", str(SCENES / f"{task}.yaml"), "--seed", str(seed),
                 "-o", str(tree)]) == 0
    capsys.readouterr()
    code = main(["run", str(tree), "--seed", str(seed), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["success"] is True, report["failure"]
    assert report["task"] == task and report["failure"] is None


@pytest.mark.parametrize(("task", "seed"), [("tight_shelf", 0)])
def test_a_shipped_tree_runs_in_a_variation_drawn_with_other_objects(task, seed, capsys):
    # Seed 0 of the tight shelf draws a glass bottle: bound to the tree's objects, the variation
    # keeps its poses and the tree's beaker.
    tree = SCENES.parents[1] / "trees" / f"{task}.yaml"
    drawn = set(load_scene(SCENES / f"{task}.yaml", seed).objects)
    assert drawn != set(load_scene(SCENES / f"{task}.yaml").objects)
    code = main(["run", str(tree), "--seed", str(seed), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["success"] is True, report["failure"]


def test_a_run_is_judged_by_its_own_instructions_goal(tmp_path, capsys):
    # "Pick up the beaker." is not the tight shelf's paper task: it succeeds when the beaker is held.
    # The same run with the goal of placing it on the coaster is a task failure naming that atom.
    scene = str(SCENES / "tight_shelf.yaml")
    tree = tmp_path / "tree.yaml"
    assert main(["compile", "Pick up the beaker.", "--scene", scene, "-o", str(tree)]) == 0
    assert "goal:\n- [holding, beaker]\n" in tree.read_text()
    capsys.readouterr()
    code = main(["run", str(tree), "--seed", "3", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["success"] is True, report["failure"]
    tree.write_text(tree.read_text().replace("- [holding, beaker]\n", "- [at, beaker, coaster]\n"))
    code = main(["run", str(tree), "--seed", "3", "--json"])
    failure = json.loads(capsys.readouterr().out)["failure"]
    assert code == 1 and failure["category"] == "task" and failure["unmet"] == ["(at beaker coaster)"]
    assert failure["reason"].startswith("unmet goal (at beaker coaster): 'beaker' is ")
