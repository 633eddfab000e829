import time

import py_trees
import pytest
from helpers import SCENES
from py_trees.common import Status

from delta_bt.bt.behaviours import STATE, Skill, check_keys
from delta_bt.bt.compiler import compile_plan
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.world.scene import load_scene


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.enable_activity_stream(100)
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="module")
def shelf_plan(domain):
    scene = load_scene(SCENES / "tight_shelf.yaml")
    outcome = plan_instruction(scene.instruction(), scene, domain=domain)
    return outcome.plan, problem_from_scene(scene).init


def scripted(outcomes: dict[str, list[bool]], log: list):
    """Skill factory: each action's skill succeeds or fails per attempt as ``outcomes`` says."""
    def factory(action):
        script = list(outcomes.get(action.name, [True]))

        def work(cancelled, attempt):
            log.append((str(action), attempt))
            ok = script.pop(0) if script else True
            return ok, "" if ok else f"{action.name} failed on attempt {attempt}"
        return Skill(f"skill {action}", work)
    return factory


def run(tree, state, max_ticks=500):
    board = py_trees.blackboard.Client(name="test")
    board.register_key(STATE, access=py_trees.common.Access.WRITE)
    board.set(STATE, state)
    tree.setup_with_descendants()
    ticks = 0
    while ticks < max_ticks:
        tree.tick_once()
        ticks += 1
        if tree.status != Status.RUNNING:
            break
        time.sleep(0.001)
    return tree.status, ticks, board.get(STATE)


def test_compiled_plan_runs_and_applies_every_effect(domain, shelf_plan):
    plan, init = shelf_plan
    log = []
    tree = compile_plan(plan, domain, scripted({}, log))
    assert check_keys(tree, {STATE}) == []
    status, ticks, state = run(tree, init)
    assert status == Status.SUCCESS
    assert [entry[0] for entry in log] == [str(a) for a in plan]
    assert ("at", "beaker", "coaster") in state and ("handempty",) in state
    assert ticks >= 1  # skills that finish at once let the memory sequence move on within the tick


def test_guard_failure_names_the_unmet_precondition(domain, shelf_plan):
    plan, init = shelf_plan
    tree = compile_plan(plan, domain, scripted({}, []))
    status, _, _ = run(tree, init - {("arm-ready",)})
    assert status == Status.FAILURE
    guard = next(n for n in tree.iterate() if n.name == f"guard {plan[0]}")
    assert guard.status == Status.FAILURE and guard.feedback_message == "unmet precondition (arm-ready)"


def test_retry_perturbs_between_attempts_and_gives_up_after_n(domain, shelf_plan):
    plan, init = shelf_plan
    log = []
    tree = compile_plan(plan, domain, scripted({"pick": [False, False, True]}, log), retries=3)
    status, _, _ = run(tree, init)
    assert status == Status.SUCCESS
    assert [attempt for name, attempt in log if name.startswith("(pick")] == [0, 1, 2]
    log.clear()
    py_trees.blackboard.Blackboard.clear()
    tree = compile_plan(plan, domain, scripted({"pick": [False, False, False]}, log), retries=3)
    status, _, _ = run(tree, init)
    assert status == Status.FAILURE and not any(name.startswith("(place") for name, _ in log)
    retry = next(n for n in tree.iterate() if n.name.startswith("retry (pick"))
    assert "final failure" in retry.feedback_message


def test_terminate_runs_exactly_once_per_run_and_halting_cancels(domain, shelf_plan):
    plan, init = shelf_plan
    slow_started = []

    def factory(action):
        def work(cancelled, attempt):
            slow_started.append(action.name)
            if action.name == "pick":
                cancelled.wait(5.0)
                return (not cancelled.is_set()), "cancelled" if cancelled.is_set() else ""
            return True, ""
        return Skill(f"skill {action}", work)

    tree = compile_plan(plan, domain, factory)
    board = py_trees.blackboard.Client(name="test")
    board.register_key(STATE, access=py_trees.common.Access.WRITE)
    board.set(STATE, init)
    tree.setup_with_descendants()
    for _ in range(200):
        tree.tick_once()
        time.sleep(0.002)
        if "pick" in slow_started:
            break
    pick_skill = next(n for n in tree.iterate() if n.name.startswith("skill (pick"))
    assert pick_skill.status == Status.RUNNING
    started = time.perf_counter()
    tree.stop(Status.INVALID)  # Ctrl-C: halt the running leaf within the tick
    assert time.perf_counter() - started < 0.1
    assert pick_skill.terminations == 1 and pick_skill._cancel.is_set()
    done = next(n for n in tree.iterate() if isinstance(n, Skill) and n.name.startswith("skill (face"))
    assert done.terminations == 1


def _searching(domain, step, seen_states: list):
    """A replanner: the grounded search of the one-step skeleton ``step`` from the state it is given
    (kept in ``seen_states``), among the shelf scene's objects."""
    from delta_bt.planning.search import GroundedSearch

    objects = {"item": ["beaker", "juice_bottle", "cola_bottle"], "location": ["home", "shelf", "coaster"]}

    def replan(state):
        seen_states.append(state)
        result = GroundedSearch(domain, objects).search([step], state)
        return (result.plan, "") if result.ok else (None, result.failure.describe(domain))
    return replan


def test_exhausted_retries_trigger_replanning_from_the_current_state(domain, shelf_plan):
    from delta_bt.bt.replan import ReplanningExecutive
    from delta_bt.planning.search import Step

    plan, init = shelf_plan
    log = []
    fails = {"count": 0}

    def factory(action):
        def work(cancelled, attempt):
            log.append((str(action), attempt))
            if action.name == "place" and fails["count"] < 2:  # the first plan's place fails twice
                fails["count"] += 1
                return False, "placement blocked"
            return True, ""
        return Skill(f"skill {action}", work)

    seen_states = []
    replan = _searching(domain, Step("place", ("beaker", "coaster")), seen_states)

    build = lambda p: compile_plan(p, domain, factory, retries=2)  # noqa: E731
    executive = ReplanningExecutive(build(plan), build, replan, max_replans=2)
    status, _, state = run(executive, init)
    assert status == Status.SUCCESS and executive.replans == 1
    # The new plan starts from where the robot is: already holding the beaker, facing the coaster.
    assert ("holding", "beaker") in seen_states[0] and ("handempty",) not in seen_states[0]
    assert ("at", "beaker", "coaster") in state
    assert "placement blocked" in executive.failures[0]


def test_a_place_that_let_go_replans_from_what_the_gripper_holds(domain, shelf_plan):
    """The place fails after its release: the replan starts with nothing in the gripper, the beaker
    where it was let go and not saved (it is looked for again), and so does the new plan's state."""
    from delta_bt.bt.belief import observed_state
    from delta_bt.bt.replan import ReplanningExecutive
    from delta_bt.planning.search import Step

    plan, init = shelf_plan
    memory = {"held": None, "released": {}}
    tries = {"place": 0}

    def factory(action):
        def work(cancelled, attempt):
            if action.name == "pick":
                memory["held"] = action.args[0]
            if action.name == "place" and tries["place"] < 3:  # let go, then not seen standing
                tries["place"] += 1
                memory["held"], memory["released"][action.args[0]] = None, action.args[1]
                return False, "not seen standing there"
            return True, ""
        return Skill(f"skill {action}", work)

    seen_states = []
    replan = _searching(domain, Step("lookfor", ("beaker",)), seen_states)

    build = lambda p: compile_plan(p, domain, factory, retries=2)  # noqa: E731
    executive = ReplanningExecutive(build(plan), build, replan, max_replans=1, observe=lambda s: observed_state(
        s, memory["held"], {}, memory["released"]))
    status, _, state = run(executive, init)
    assert status == Status.SUCCESS and executive.replans == 1
    assert ("holding", "beaker") not in seen_states[0] and ("handempty",) in seen_states[0]
    assert ("at", "beaker", "coaster") in seen_states[0] and ("saved", "beaker") not in seen_states[0]
    assert ("saved", "beaker") in state and ("handempty",) in state  # the new plan looked for it again


def test_replanning_is_bounded(domain, shelf_plan):
    from delta_bt.bt.replan import ReplanningExecutive
    from delta_bt.planning.search import GroundedSearch, Step

    plan, init = shelf_plan
    objects = {"item": ["beaker", "juice_bottle", "cola_bottle"], "location": ["home", "shelf", "coaster"]}
    skeleton = [Step("pick", ("beaker",)), Step("place", ("beaker", "coaster"))]

    def replan(state):
        return GroundedSearch(domain, objects).search(skeleton, state).plan, ""

    build = lambda p: compile_plan(p, domain, scripted({"pick": [False] * 20}, []), retries=2)  # noqa: E731
    executive = ReplanningExecutive(build(plan), build, replan, max_replans=2)
    status, _, _ = run(executive, init)
    assert status == Status.FAILURE and executive.replans == 2
    assert "failed after 2 replan(s)" in executive.feedback_message and "skill (pick" in executive.feedback_message


def test_bench_tick_json(capsys):
    import json

    from delta_bt.cli import main

    assert main(["bench", "tick", "--ticks", "50", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["ratio_vs_bare_py_trees"] > 0 and set(result["tasks"]) == {"tight_shelf", "chemical_lab",
                                                                              "grocery_stocking"}
