"""Every action of the domain runs on the simulated robot in a scene where its preconditions hold
(in the style of pyperplan's per-domain tests): a handful of instructions whose plans together use
every action, each compiled, run and judged by its own goal. The tight shelf's paper task
(Face, LookForAt, Place) runs in ``test_whole_tasks``."""

import json

import py_trees
import pytest
from helpers import SCENES

from delta_bt.bt.skill_table import SKILLS
from delta_bt.cli import main
from delta_bt.planning.refine import plan_instruction
from delta_bt.world.scene import load_scene

#: (scene, seed, instruction): run here, in the chemical lab's nominal variation.
RUNS = [
    ("chemical_lab", 0, "Pour the blue beaker into the cylinder."),  # Pour, InitPose, PlaceBack
    ("chemical_lab", 0, "Put the blue beaker between the cylinder and the yellow flask."),  # PlaceBetween
    ("chemical_lab", 0, "Put the blue beaker in front of the cylinder."),  # PlaceInFront
]
#: Run by ``test_whole_tasks.test_a_whole_task_succeeds``: its scene's own instruction at seed 3.
PAPER_TASK = ("tight_shelf", 3)


@pytest.fixture(autouse=True)
def clean_blackboard():
    yield
    py_trees.blackboard.Blackboard.clear()


def test_the_registry_instructions_plan_every_action_of_the_domain(domain):
    used = set()
    scene = load_scene(SCENES / f"{PAPER_TASK[0]}.yaml", PAPER_TASK[1])
    for scene_name, seed, instruction in [*RUNS, (*PAPER_TASK, scene.instruction())]:
        outcome = plan_instruction(instruction, load_scene(SCENES / f"{scene_name}.yaml", seed), domain=domain)
        used |= {a.name for a in outcome.plan}
    assert used == set(domain.actions) == set(SKILLS)


@pytest.mark.parametrize(("scene", "seed", "instruction"), RUNS)
def test_an_action_runs_where_its_preconditions_hold(scene, seed, instruction, tmp_path, capsys):
    tree = tmp_path / "tree.yaml"
    assert main(["compile", instruction, "--scene", str(SCENES / f"{scene}.yaml"), "-o", str(tree)]) == 0
    capsys.readouterr()
    code = main(["run", str(tree), "--seed", str(seed), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["success"] is True, report["failure"]
