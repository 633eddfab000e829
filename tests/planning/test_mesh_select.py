import pytest
from helpers import SCENES

from delta_bt.errors import UnknownNameError
from delta_bt.planning.mesh_select import best_match, select_mesh, tokens
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.types import Pose
from delta_bt.world.robot_state import RobotState
from delta_bt.world.scene import load_scene


@pytest.fixture(scope="module")
def meshes(catalogue):
    return {name: [m.spec.category, m.spec.description] for name, m in catalogue.items()}


def test_tokens_fold_case_plurals_and_stop_words():
    assert tokens("cola_on_the_shelf") == {"cola", "shelf"}
    assert tokens("WineGlasses") == {"wine", "glass"}
    assert tokens("the bottles") == {"bottle"}


@pytest.mark.parametrize(("parameter", "mesh"), [
    ("cola_on_the_shelf", "cola_bottle"), ("the wine glass", "wine_glass"),
    ("graduated cylinder", "graduated_cylinder"),
    ("ErlenmeyerFlask", "erlenmeyer_flask"), ("juice", "juice_bottle"), ("mug_with_handle", "mug"),
])
def test_mesh_selection(meshes, parameter, mesh):
    assert select_mesh(parameter, meshes, ignore=["shelf", "staging_area"]) == mesh


def test_ambiguous_or_unknown_parameters_are_refused(meshes):
    with pytest.raises(UnknownNameError, match="unknown mesh for 'bottle'"):
        select_mesh("bottle", meshes)  # cola, juice or glass bottle
    with pytest.raises(UnknownNameError, match="known: beaker"):
        select_mesh("teapot", meshes)
    assert best_match("wine glass", ["glass_bottle"]) is None  # every word must match


def test_problems_follow_the_robot_state(domain):
    scene = load_scene(SCENES / "tight_shelf.yaml")
    state = RobotState(facing="shelf", held="beaker", picked_from="shelf",
                       saved={"beaker": Pose.from_matrix(scene.objects["beaker"].T_world_object)})
    problem = problem_from_scene(scene, state)
    assert {("holding", "beaker"), ("picked-from", "beaker", "shelf"), ("facing", "shelf"),
            ("saved", "beaker")} <= problem.init
    assert ("handempty",) not in problem.init and not any(a[:2] == ("at", "beaker") for a in problem.init)
    # Planning from there continues the task instead of starting over.
    outcome = plan_instruction("Put the beaker on the coaster.", scene, state=state, domain=domain)
    assert [a.name for a in outcome.plan] == ["face", "lookforat", "place"]
