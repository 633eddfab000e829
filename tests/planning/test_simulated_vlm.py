"""The simulated VLM planner: its seeded error model, its answers to feedback, and the planning
ablations (no search; no refinement)."""

import pytest
from helpers import SCENES

from delta_bt.errors import PlanningError
from delta_bt.planning.backends import make_backend
from delta_bt.planning.backends.base import PlanningContext
from delta_bt.planning.backends.rules import RulesBackend
from delta_bt.planning.backends.simulated_vlm import ErrorModel, SimulatedVLMBackend
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import RefinementError, plan_instruction
from delta_bt.planning.translator import TranslationError, translate
from delta_bt.world.scene import load_scene

NONE = ErrorModel(omit=0, ignore_view=0, single_arm=0, swap=0, bad_name=0, bad_arity=0, goal_omit=0, fix=1, drift=0)


@pytest.fixture(scope="module", params=["tight_shelf", "chemical_lab", "grocery_stocking"])
def task(request, domain):
    scene = load_scene(SCENES / f"{request.param}.yaml", 3)
    return scene, PlanningContext(scene.instruction(), scene, problem_from_scene(scene), domain)


def _names(proposal):
    return [s.name for s in proposal.steps]


def test_without_errors_it_writes_the_plan_of_the_rules_planner_and_the_search(task, domain):
    scene, context = task
    reference = plan_instruction(context.instruction, scene, "rules", domain=domain)
    outcome = plan_instruction(context.instruction, scene, SimulatedVLMBackend(0, NONE), domain=domain,
                               search=False, max_iterations=1)
    assert outcome.plan == reference.plan and len(outcome.iterations) == 1
    assert outcome.goal == reference.goal  # its Goal: block states the instruction's goal


def test_a_partial_goal_leaves_one_condition_out_of_the_goal_block(task):
    _, context = task
    goal = RulesBackend().propose(context, []).goal
    partial = ErrorModel(omit=0, ignore_view=0, single_arm=0, swap=0, bad_name=0, bad_arity=0, goal_omit=1)
    backend = SimulatedVLMBackend(0, partial)
    written = {(a.predicate, *a.args) for a in backend.propose(context, []).raw_goal}
    if len(goal) > 1:
        assert written < goal and len(written) == len(goal) - 1 and backend.injected[-1].startswith("partial goal")
    else:  # a goal of one condition is written whole
        assert written == goal and not backend.injected


def test_the_same_seed_gives_the_same_replies(task):
    _, context = task
    replies = []
    for seed in (7, 7, 8):
        backend = make_backend("simulated_vlm", seed=seed)
        first = backend.propose(context, [])
        replies.append([first.text, backend.propose(context, ["Failed to create Grab instance: ..."]).text])
    assert replies[0] == replies[1]
    drafts = {SimulatedVLMBackend(s).propose(context, []).text for s in range(20)}
    assert len(drafts) > 3  # errors vary with the seed


@pytest.mark.parametrize(("model", "absent"), [
    (ErrorModel(omit=1, ignore_view=0, single_arm=0, swap=0, bad_name=0, bad_arity=0), {"LookFor", "LookForAt",
                                                                                          "PlaceBack"}),
    (ErrorModel(omit=0, ignore_view=1, single_arm=0, swap=0, bad_name=0, bad_arity=0), {"Face", "InitPose"}),
])
def test_omissions_and_ignored_constraints_leave_out_those_steps(task, model, absent):
    _, context = task
    backend = SimulatedVLMBackend(0, model)
    proposal = backend.propose(context, [])
    intended = [s.name for s in backend.intended_plan(context)]
    assert not set(_names(proposal)) & absent
    assert _names(proposal) == [n for n in intended if n not in absent] and backend.injected


def test_invalid_names_and_arity_are_translation_errors(task, domain):
    _, context = task
    for model, message in ((ErrorModel(bad_name=1, omit=0, ignore_view=0, single_arm=0, swap=0), "Failed to create "
                            "Grab instance: 'Grab' is not a primitive action"),
                           (ErrorModel(bad_name=0, bad_arity=1, omit=0, ignore_view=0, single_arm=0, swap=0),
                            "Failed to create Pick instance: expected 1 argument(s)")):
        proposal = SimulatedVLMBackend(1, model).propose(context, [])
        with pytest.raises(TranslationError) as err:
            translate(domain, context.problem, list(proposal.steps))
        assert any(m.startswith(message) for m in err.value.messages)


def test_the_single_arm_error_picks_while_holding(domain):
    scene = load_scene(SCENES / "grocery_stocking.yaml", 0)
    model = ErrorModel(single_arm=1, omit=0, ignore_view=0, swap=0, bad_name=0, bad_arity=0, fix=0, drift=0)
    with pytest.raises(RefinementError, match=r"Pick\(\w+\): unmet precondition \(handempty\)"):
        plan_instruction(scene.instruction(), scene, SimulatedVLMBackend(0, model), domain=domain, search=False,
                         max_iterations=1)


def test_search_repairs_omissions_that_no_search_leaves_as_errors(domain):
    scene = load_scene(SCENES / "chemical_lab.yaml", 0)
    model = ErrorModel(omit=0, ignore_view=1, single_arm=0, swap=0, bad_name=0, bad_arity=0, fix=1, drift=0)
    searched = plan_instruction(scene.instruction(), scene, SimulatedVLMBackend(0, model), domain=domain)
    assert len(searched.iterations) == 1 and {"face", "initpose"} <= {a.name for a in searched.plan}
    with pytest.raises(RefinementError) as err:
        plan_instruction(scene.instruction(), scene, SimulatedVLMBackend(0, model), domain=domain, search=False,
                         max_iterations=1)
    assert "Precondition error: LookFor(blue_beaker): unmet precondition (facing lab_area)" in str(err.value)
    assert "No connecting actions" not in str(err.value)


def test_feedback_fixes_the_named_error_with_its_probability(domain):
    scene = load_scene(SCENES / "chemical_lab.yaml", 0)
    fixes = ErrorModel(omit=0, ignore_view=1, single_arm=0, swap=0, bad_name=0, bad_arity=0, fix=1, drift=0)
    outcome = plan_instruction(scene.instruction(), scene, SimulatedVLMBackend(0, fixes), domain=domain,
                               search=False)
    # Each round repairs the difference nearest before the action the feedback names.
    assert [bool(i.errors) for i in outcome.iterations] == [True] * (len(outcome.iterations) - 1) + [False]
    assert len(outcome.iterations) == 1 + len([a for a in outcome.plan if a.name in ("face", "initpose")])
    never = ErrorModel(omit=0, ignore_view=1, single_arm=0, swap=0, bad_name=0, bad_arity=0, fix=0, drift=0)
    with pytest.raises(RefinementError) as err:
        plan_instruction(scene.instruction(), scene, SimulatedVLMBackend(0, never), domain=domain, search=False,
                         max_iterations=4)
    assert len({i.proposal for i in err.value.iterations}) > 1  # it rewrote the plan, wrongly


def test_a_probability_outside_zero_to_one_and_unknown_instructions_are_errors(task):
    _, context = task
    with pytest.raises(PlanningError, match=r"drift = 1\.5 is not a probability"):
        ErrorModel(drift=1.5)
    bad = PlanningContext("Juggle the beaker", context.scene, context.problem, context.domain)
    with pytest.raises(PlanningError, match="does not understand 'Juggle the beaker'"):
        SimulatedVLMBackend(0).propose(bad, [])
