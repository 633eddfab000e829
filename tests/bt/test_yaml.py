import py_trees
import pytest
from helpers import SCENES

from delta_bt.bt import yaml_io
from delta_bt.bt.behaviours import STATE, Skill
from delta_bt.bt.compiler import compile_plan
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.world.scene import load_scene


@pytest.fixture(autouse=True)
def clean_blackboard():
    yield
    py_trees.blackboard.Blackboard.clear()


def skills(action):
    return Skill(f"skill {action}", lambda cancelled, attempt: (True, ""))


@pytest.fixture(scope="module")
def compiled(domain):
    scene = load_scene(SCENES / "chemical_lab.yaml")
    outcome = plan_instruction(scene.instruction(), scene, domain=domain)
    return scene, outcome.plan, problem_from_scene(scene).init


def test_round_trip_compile_yaml_load_gives_the_same_tree(tmp_path, domain, compiled):
    scene, plan, init = compiled
    tree = compile_plan(plan, domain, skills, retries=2)
    path = tmp_path / "tree.yaml"
    yaml_io.dump(yaml_io.TreeFile(tree, scene.instruction(), scene.source, None, {"trajectories": "default"},
                                  {STATE: init}), path)
    loaded = yaml_io.load(path, domain, skills)
    assert yaml_io.same_tree(tree, loaded.tree)
    assert loaded.blackboard[STATE] == init and loaded.instruction == scene.instruction()
    assert len(list(loaded.tree.iterate())) == len(list(tree.iterate()))


BAD = """\
format: delta-bt tree
version: 1
tree:
  type: sequence
  name: plan
  children:
    - {type: guard, action: [pick, beaker, shelf]}
    - type: retry
      attempts: 2
      child: {type: skill, action: [pick, beaker, shelf]}
"""


@pytest.mark.parametrize(("old", "new", "message"), [
    ("{type: guard,", "{type: gaurd,", r"tree.yaml:7: key 'tree.children\[0\].type': unknown node type 'gaurd'; "
                                       r"valid: effects, guard, retry, sequence, skill"),
    ("[pick, beaker, shelf]}\n    - type", "[grab, beaker, shelf]}\n    - type", r"unknown action 'grab'"),
    ("attempts: 2", "attempts: two", r"tree.yaml:9: key 'tree.children\[1\].attempts': expected a positive integer"),
    ("      attempts: 2\n", "", r"key 'tree.children\[1\].attempts': a retry node needs 'attempts'"),
    ("version: 1", "version: 7", r"version 7 is not supported"),
    ("name: plan", "name: plan\n  colour: red", r"key 'tree.colour': unknown key for a sequence node"),
    ("tree:\n", "perception: {segmenter: sam9}\ntree:\n",
     r"tree.yaml:3: key 'perception.segmenter': unknown segmenter 'sam9'; known: classical, open_vocab, oracle, "
     r"sim_open_vocab"),
    ("tree:\n", "perception: {colour: red}\ntree:\n",
     r"key 'perception.colour': unknown stage; valid: depth, segmenter, pose, meshes"),
    ("tree:\n", "perception: oracle\ntree:\n", r"key 'perception': expected a mapping"),
    ("tree:\n", "goal: [[at, beaker]]\ntree:\n", r"tree.yaml:3: key 'goal\[0\]': 'at' takes 2 argument\(s\), not 1"),
    ("tree:\n", "goal: [[onto, beaker, coaster]]\ntree:\n",
     r"key 'goal\[0\]': unknown predicate 'onto'; the domain's: .*; result conditions: liquid-color"),
    ("tree:\n", "goal: [[liquid-color, beaker]]\ntree:\n", r"'liquid-color' takes 2 argument\(s\), not 1"),
    ("tree:\n", "goal: (at beaker coaster)\ntree:\n", r"key 'goal': expected a list of atoms, e.g. \[\[at, beaker"),
])
def test_bad_tree_files_name_file_line_and_key(tmp_path, domain, old, new, message):
    path = tmp_path / "tree.yaml"
    path.write_text(BAD.replace(old, new, 1))
    with pytest.raises(yaml_io.TreeError, match=message):
        yaml_io.load(path, domain, skills)


def test_a_tree_file_names_its_perception_stack(tmp_path, domain, compiled):
    scene, plan, init = compiled
    tree = compile_plan(plan, domain, skills)
    path = tmp_path / "tree.yaml"
    stack = {"segmenter": "classical", "depth_error_scale": 0.5}
    yaml_io.dump(yaml_io.TreeFile(tree, scene.instruction(), scene.source, None, {}, {STATE: init}, stack), path)
    assert yaml_io.load(path, domain, skills).perception == stack
    assert "perception:" in path.read_text() and yaml_io.load(path, domain, skills).scene == scene.source


def test_wrong_arity(tmp_path, domain):
    path = tmp_path / "tree.yaml"
    path.write_text(BAD.replace("[pick, beaker, shelf]}\n    - type", "[pick, beaker]}\n    - type", 1))
    with pytest.raises(yaml_io.TreeError, match=r"'pick' takes 2 arguments \(\?o, \?cur-loc\), got 1"):
        yaml_io.load(path, domain, skills)


@pytest.mark.parametrize("task", ["tight_shelf", "chemical_lab", "grocery_stocking"])
def test_shipped_trees_load_and_match_a_fresh_compile(tmp_path, domain, task):
    from pathlib import Path

    from delta_bt.cli import main

    shipped = Path(__file__).resolve().parents[2] / "trees" / f"{task}.yaml"
    loaded = yaml_io.load(shipped, domain, skills)
    scene = load_scene(SCENES / f"{task}.yaml")
    out = tmp_path / "tree.yaml"
    assert main(["compile", scene.instruction(), "--scene", str(SCENES / f"{task}.yaml"), "-o", str(out)]) == 0
    fresh = yaml_io.load(out, domain, skills)
    assert yaml_io.same_tree(loaded.tree, fresh.tree)
    assert loaded.blackboard[STATE] == problem_from_scene(scene).init
    assert loaded.goal and loaded.goal == fresh.goal  # the instruction's goal, which a run is judged by


def test_a_tree_file_keeps_the_instructions_goal(tmp_path, domain, compiled):
    scene, plan, init = compiled
    path = tmp_path / "tree.yaml"
    goal = frozenset({("at", "beaker", "coaster"), ("handempty",)})
    yaml_io.dump(yaml_io.TreeFile(compile_plan(plan, domain, skills), scene.instruction(), scene.source, None, {},
                                  {STATE: init}, goal=goal), path)
    assert yaml_io.load(path, domain, skills).goal == goal
    assert "goal:\n- [at, beaker, coaster]\n- [handempty]\n" in path.read_text()
