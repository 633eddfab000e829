"""Replanning mid-task: from the believed state atoms, continuing what is already done."""

from helpers import SCENES

from delta_bt.planning.domain import load_domain
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.planning.search import simulate
from delta_bt.world.scene import load_scene


def _moved(init, name, location):
    return frozenset({a for a in init if not (a[0] == "at" and a[1] == name)} | {("at", name, location)})


def test_a_row_already_begun_goes_on_from_its_front():
    scene = load_scene(SCENES / "grocery_stocking.yaml", 1)
    first = plan_instruction(scene.instruction(), scene).plan
    assert str(first[5]) == "(place cola_bottle shelf staging_area)"
    init = _moved(problem_from_scene(scene).init, "cola_bottle", "shelf")
    plan = [str(a) for a in plan_instruction(scene.instruction(), scene, init=init).plan]
    assert not any("pick cola_bottle" in a for a in plan)
    assert "(placeinfront juice_bottle cola_bottle shelf staging_area)" in plan
    assert plan.index("(lookfor cola_bottle shelf)") < plan.index(
        "(placeinfront juice_bottle cola_bottle shelf staging_area)")  # located again where it now is


def test_a_replan_holding_the_next_bottle_places_it_in_front_of_the_last():
    # mid-row, a place failed with the juice bottle still in the hand: the plan goes on from there
    # (the instruction never asked to take two things at once)
    scene = load_scene(SCENES / "grocery_stocking.yaml", 1)
    init = _moved(problem_from_scene(scene).init, "cola_bottle", "shelf")
    init = frozenset(a for a in init if a not in {("handempty",), ("at", "juice_bottle", "staging_area")}) | {
        ("holding", "juice_bottle"), ("picked-from", "juice_bottle", "staging_area")}
    plan = [str(a) for a in plan_instruction(scene.instruction(), scene, init=init).plan]
    assert not any(a.startswith("(pick juice_bottle") for a in plan)
    assert "(placeinfront juice_bottle cola_bottle shelf staging_area)" in plan


def test_without_the_believed_state_the_plan_starts_from_the_scene():
    scene = load_scene(SCENES / "grocery_stocking.yaml", 1)
    plan = [str(a) for a in plan_instruction(scene.instruction(), scene).plan]
    assert "(pick cola_bottle staging_area)" in plan


def test_the_instruction_means_the_bottles_that_stood_there_when_it_was_given():
    """Mid-task the last bottle may already be on the shelf, its place not yet seen: "the bottles on
    the staging area" are still the ones that stood there, and the plan goes on from the shelf."""
    scene = load_scene(SCENES / "grocery_stocking.yaml", 1)
    init = problem_from_scene(scene).init
    for name in scene.objects:
        init = _moved(init, name, "shelf")
    plan = [str(a) for a in plan_instruction(scene.instruction(), scene, init=init).plan]
    assert not any(a.startswith("(pick") and "staging_area)" in a for a in plan)
    assert any(a.startswith("(lookfor") for a in plan)


def test_a_replan_after_a_pour_does_not_pour_again():
    scene = load_scene(SCENES / "chemical_lab.yaml", 3)
    first = plan_instruction(scene.instruction(), scene)
    poured = next(i for i, a in enumerate(first.plan) if a.name == "pour")
    # the believed state after the first pour: the beaker still in the gripper, its liquid poured
    _, init, _ = simulate(load_domain(), first.steps[:poured + 1], problem_from_scene(scene).init)
    plan = [str(a) for a in plan_instruction(scene.instruction(), scene, init=init).plan]
    source = first.plan[poured].args[0]
    assert not any(a.startswith(f"(pour {source}") for a in plan)  # done already
    assert plan[-1].startswith("(placeback") and sum(a.startswith("(pour") for a in plan) == 1
    assert any(a.startswith(f"(placeback {source}") for a in plan)  # what it holds is put back first
