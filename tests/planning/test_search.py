import itertools

import pytest
from helpers import SCENES, up_validate

from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction, search_feedback
from delta_bt.planning.search import GroundedSearch, Step, split_subtasks
from delta_bt.world.scene import load_scene


def _seeds_by_target_type(seeds=range(40)):
    found = {}
    for seed in seeds:
        scene = load_scene(SCENES / "tight_shelf.yaml", seed)
        found.setdefault(scene.role("target").type, seed)
    return found


TIGHT_SHELF_SEEDS = _seeds_by_target_type()


@pytest.mark.parametrize("target", ["wine_glass", "beaker", "glass_bottle"])
def test_tight_shelf_plans_validate(domain, target):
    scene = load_scene(SCENES / "tight_shelf.yaml", TIGHT_SHELF_SEEDS[target])
    outcome = plan_instruction(scene.instruction(), scene, domain=domain)
    assert ("at", target, "coaster") in outcome.goal
    problem = problem_from_scene(scene).with_goal(outcome.goal)
    assert up_validate(domain, problem, outcome.plan) == "VALID"
    assert [a.name for a in outcome.plan] == ["face", "lookfor", "pick", "face", "lookforat", "place"]


@pytest.mark.parametrize(("color", "target", "sources"), [
    ("green", "cylinder", {"blue_beaker", "yellow_flask"}),
    ("purple", "cylinder", {"blue_beaker", "red_cup"}),
    ("green", "mug", {"blue_beaker", "yellow_flask"}),
    ("orange", "cylinder", {"red_cup", "yellow_flask"}),
])
@pytest.mark.parametrize("seed", [None, 1, 5])
def test_chemical_lab_plans_validate(domain, color, target, sources, seed):
    scene = load_scene(SCENES / "chemical_lab.yaml", seed)
    outcome = plan_instruction(f"Can you make {color} liquid in the {target}?", scene, domain=domain)
    assert {a[1] for a in outcome.goal if a[0] == "poured"} == sources
    assert all(("poured", s, target) in outcome.goal for s in sources)
    problem = problem_from_scene(scene).with_goal(outcome.goal)
    assert up_validate(domain, problem, outcome.plan) == "VALID"
    names = [a.name for a in outcome.plan]
    # after each pour the wrist must be brought back to a suitable configuration before placing back
    assert names.count("initpose") == 2 and all(names[i + 1] == "initpose" for i, n in enumerate(names) if n == "pour")


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_grocery_plans_validate(domain, seed):
    scene = load_scene(SCENES / "grocery_stocking.yaml", seed)
    outcome = plan_instruction(scene.instruction(), scene, domain=domain)
    bottles = list(scene.objects)
    assert len([a for a in outcome.plan if a.name in ("place", "placeinfront")]) == len(bottles)
    for previous, name in itertools.pairwise(bottles):
        assert ("in-front-of", name, previous) in outcome.goal
    problem = problem_from_scene(scene).with_goal(outcome.goal)
    assert up_validate(domain, problem, outcome.plan) == "VALID"


@pytest.fixture(scope="module")
def shelf():
    scene = load_scene(SCENES / "tight_shelf.yaml")
    return scene, problem_from_scene(scene)


def test_a_missing_lookfor_is_inserted(domain, shelf):
    _, problem = shelf
    skeleton = [Step("face", ("shelf",)), Step("pick", ("beaker",)), Step("place", ("beaker", "coaster"))]
    result = GroundedSearch(domain, problem.objects).search(skeleton, problem.init)
    assert result.ok
    assert [str(a) for a in result.plan] == ["(face shelf home)", "(lookfor beaker shelf)", "(pick beaker shelf)",
                                             "(face coaster shelf)", "(lookforat coaster)",
                                             "(place beaker coaster shelf)"]


def test_picking_with_a_full_hand_puts_the_first_object_back(domain, shelf):
    _, problem = shelf
    skeleton = [Step("pick", ("beaker",)), Step("pick", ("cola_bottle",)), Step("place", ("cola_bottle", "coaster"))]
    result = GroundedSearch(domain, problem.objects).search(skeleton, problem.init)
    assert result.ok
    names = [a.name for a in result.plan]
    assert names.index("placeback") < names.index("pick", names.index("pick") + 1)
    assert up_validate(domain, problem.with_goal(frozenset({("at", "cola_bottle", "coaster")})), result.plan) == "VALID"


def test_place_before_pick_cannot_be_repaired_and_says_why(domain, shelf):
    _, problem = shelf
    skeleton = [Step("place", ("beaker", "coaster")), Step("pick", ("beaker",))]
    result = GroundedSearch(domain, problem.objects).search(skeleton, problem.init)
    assert not result.ok and result.failed_key == Step("place", ("beaker", "coaster"))
    assert result.failure.describe(domain) == (
        "Place(beaker, coaster): unmet precondition (holding beaker), (picked-from beaker ?cur-loc)")
    assert search_feedback(domain, result) == (
        "Precondition error: Place(beaker, coaster): unmet precondition (holding beaker), "
        "(picked-from beaker ?cur-loc). No connecting actions satisfy it. Partial plan: (empty).")


def test_order_of_key_actions_is_kept(domain, shelf):
    # Pour needs a held container: the search adds no Pick, so pouring first fails even though
    # a later Pick would make it possible.
    _, problem = shelf
    skeleton = [Step("pour", ("beaker", "cola_bottle")), Step("pick", ("beaker",))]
    result = GroundedSearch(domain, problem.objects).search(skeleton, problem.init)
    assert not result.ok and ("holding", "beaker") in result.failure.unmet


def test_feasibility_hook_can_demand_a_suitable_joint_configuration(domain, shelf):
    _, problem = shelf

    def reach(action, state, before):
        # Say the arm ends a pick folded in front of the shelf: placing needs an InitPose after it.
        names = [a.name for a in before]
        if action.name == "place" and "initpose" not in names[names.index("pick"):]:
            return (("arm-ready",),)
        return None

    skeleton = [Step("pick", ("beaker",)), Step("place", ("beaker", "coaster"))]
    result = GroundedSearch(domain, problem.objects, feasibility=reach).search(skeleton, problem.init)
    assert result.ok
    names = [a.name for a in result.plan]
    assert names.index("pick") < names.index("initpose") < names.index("place")
    vetoed = GroundedSearch(domain, problem.objects, feasibility=lambda a, s, b: "unreachable" if a.name == "pick"
                            else None).search(skeleton, problem.init)
    assert not vetoed.ok and vetoed.failure.describe(domain) == "Pick(beaker): unreachable"


def test_max_nodes_bounds_the_search(domain, shelf):
    _, problem = shelf
    skeleton = [Step("pick", ("beaker",))]
    result = GroundedSearch(domain, problem.objects, max_nodes=1).search(skeleton, problem.init)
    assert not result.ok and result.nodes == 1


def test_subtasks_split_at_placements():
    steps = [Step("pick", ("a",)), Step("place", ("a", "l")), Step("pick", ("b",)), Step("pour", ("b", "a")),
             Step("placeback", ("b",)), Step("initpose", ())]
    assert [len(s) for s in split_subtasks(steps)] == [2, 3, 1]
