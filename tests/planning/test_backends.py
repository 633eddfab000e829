import json
import logging
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
from helpers import SCENES

from delta_bt.errors import ConfigError, PlanningError, UnknownNameError
from delta_bt.planning.backends import BACKENDS, make_backend
from delta_bt.planning.backends.base import PlannerBackend, Proposal
from delta_bt.planning.backends.openai import OpenAIBackend, OpenAIConfig
from delta_bt.planning.language.lexicon import HEADLINE_VERBS
from delta_bt.planning.refine import RefinementError, plan_instruction
from delta_bt.planning.translator import RawStep
from delta_bt.world.scene import load_scene

SECRET = "sk-test-not-a-real-key-1234567890"


@pytest.fixture(scope="module")
def lab():
    return load_scene(SCENES / "chemical_lab.yaml")


@pytest.fixture(scope="module")
def shelf():
    return load_scene(SCENES / "tight_shelf.yaml")


def test_registry_feeds_the_choices():
    assert set(BACKENDS) == {"rules", "openai", "replay", "simulated_vlm"}
    with pytest.raises(UnknownNameError, match="unknown planner 'gpt'; known: openai, replay, rules, simulated_vlm"):
        make_backend("gpt")


@pytest.mark.parametrize(("instruction", "skeleton"), [
    ("Pick up the mug.", ["Pick(mug)"]),
    ("Put the mug on the staging area", ["Pick(mug)", "Place(mug, staging_area)"]),
    ("Place the red cup in front of the mug.", ["LookFor(mug)", "Pick(red_cup)", "PlaceInFront(red_cup, mug)"]),
    ("Put the mug between the red cup and the cylinder.",
     ["LookFor(red_cup)", "LookFor(cylinder)", "Pick(mug)", "PlaceBetween(mug, red_cup, cylinder)"]),
    ("Pour the red cup into the mug", ["Pick(red_cup)", "Pour(red_cup, mug)", "PlaceBack(red_cup)"]),
    ("please can you make green liquid in the cylinder?",
     ["Pick(blue_beaker)", "Pour(blue_beaker, cylinder)", "PlaceBack(blue_beaker)",
      "Pick(yellow_flask)", "Pour(yellow_flask, cylinder)", "PlaceBack(yellow_flask)"]),
])
def test_rules_forms(domain, lab, instruction, skeleton):
    outcome = plan_instruction(instruction, lab, domain=domain)
    assert [s.paper(domain) for s in outcome.skeleton] == skeleton
    assert not any(s.name in ("face", "initpose") for s in outcome.skeleton)
    # a place's references are looked for before the pick, with a free hand
    plan = [a.name for a in outcome.plan]
    for look in (s for s in outcome.skeleton if s.name == "lookfor"):
        assert plan.index("pick") > next(i for i, a in enumerate(outcome.plan) if a.name == "lookfor"
                                         and a.args[0] == look.args[0])


def test_rules_rejects_an_unknown_verb_naming_it_and_the_verbs_it_knows(domain, lab):
    with pytest.raises(PlanningError) as err:
        plan_instruction("Juggle the beaker", lab, domain=domain)
    assert "does not understand 'Juggle the beaker': 'juggle' is not a verb it knows" in str(err.value)
    assert all(verb in str(err.value) for verb in HEADLINE_VERBS)


@pytest.mark.parametrize(("instruction", "message"), [
    ("Pick up the teapot", "no object in the scene matches 'teapot'"),
    ("Can you make teal liquid in the cylinder?", "unknown colour 'teal'"),
    ("Can you make blue liquid in the blue beaker?", "the blue beaker already holds blue: nothing to pour"),
])
def test_rules_errors_name_the_problem(domain, lab, instruction, message):
    with pytest.raises(PlanningError, match=message):
        plan_instruction(instruction, lab, domain=domain)


def test_rules_needs_a_source_of_each_colour(domain, shelf):
    with pytest.raises(PlanningError, match="needs blue liquid, but no container in the scene holds it"):
        plan_instruction("Can you make green liquid in the beaker?", shelf, domain=domain)


def test_replay_refines_after_translation_errors(domain, shelf, tmp_path, caplog):
    replies = tmp_path / "replies.jsonl"
    replies.write_text(json.dumps({"reply": "Plan:\n1. Grab(beaker)\n2. Place(beaker, coaster)"}) + "\n"
                       + json.dumps({"reply": "Plan:\n1. Pick(beaker)\n2. Place(beaker, coaster)"}) + "\n")
    with caplog.at_level(logging.INFO, logger="delta_bt.planning.refine"):
        outcome = plan_instruction("Place the beaker from the shelf onto the coaster.", shelf, "replay",
                                   domain=domain, replay=str(replies))
    assert [i.number for i in outcome.iterations] == [1, 2]
    assert outcome.iterations[0].errors[0].startswith("Failed to create Grab instance:")
    assert "planning iteration 1: translation failed" in caplog.text
    assert [a.name for a in outcome.plan] == ["face", "lookfor", "pick", "face", "lookforat", "place"]


def test_replay_runs_out_and_bad_files_name_the_line(domain, shelf, tmp_path):
    replies = tmp_path / "replies.jsonl"
    replies.write_text(json.dumps({"reply": "1. Place(beaker, coaster)"}) + "\n")
    with pytest.raises(RefinementError) as err:
        plan_instruction("x", shelf, "replay", domain=domain, replay=str(replies))
    assert "recorded replies are used up" in err.value.iterations[-1].errors[0]
    replies.write_text('{"reply": "1. Pick(beaker)"}\n{"text": 3}\n')
    with pytest.raises(ConfigError, match=r"replies.jsonl:2: key 'reply'"):
        make_backend("replay", replay=str(replies))


def test_unrepairable_plans_exhaust_the_refinement_budget(domain, shelf, tmp_path):
    replies = tmp_path / "replies.jsonl"
    replies.write_text("".join(json.dumps({"reply": f"1. Place(beaker, coaster)\n{i}. Pick(beaker)"}) + "\n"
                               for i in range(2, 5)))
    with pytest.raises(RefinementError) as err:
        plan_instruction("x", shelf, "replay", domain=domain, replay=str(replies), max_iterations=3)
    assert len(err.value.iterations) == 3
    assert "Precondition error: Place(beaker, coaster): unmet precondition (holding beaker)" in str(err.value)


class _Scripted(PlannerBackend):
    """Proposes the given skeletons in turn, each with the instruction's goal."""

    name = "scripted"

    def __init__(self, goal, *skeletons):
        self.goal, self.skeletons, self.feedback = frozenset(goal), list(skeletons), []

    def propose(self, context, feedback):
        self.feedback.append(list(feedback))
        steps = self.skeletons.pop(0)
        return Proposal("\n".join(f"{i + 1}. {s}" for i, s in enumerate(steps)), tuple(steps), self.goal)


def test_a_plan_that_runs_but_misses_the_goal_is_refused_and_its_unmet_atoms_fed_back(domain, shelf):
    goal = {("at", "beaker", "coaster"), ("handempty",)}
    backend = _Scripted(goal, [RawStep("Pick", ("beaker",))],
                        [RawStep("Pick", ("beaker",)), RawStep("Place", ("beaker", "coaster"))])
    outcome = plan_instruction("Place the beaker from the shelf onto the coaster.", shelf, backend, domain=domain)
    assert [i.number for i in outcome.iterations] == [1, 2]
    assert backend.feedback[1] == [outcome.iterations[0].errors[0]]
    assert outcome.iterations[0].errors[0] == ("Goal error: the plan leaves the goal unmet: (at beaker coaster), "
                                               "(handempty). Plan: (face shelf home) (lookfor beaker shelf) "
                                               "(pick beaker shelf).")
    assert outcome.goal == frozenset(goal) and [a.name for a in outcome.plan][-1] == "place"
    # a backend that keeps missing it: no plan, a planning failure that names the unmet goal
    stuck = _Scripted(goal, [RawStep("Pick", ("beaker",))], [RawStep("Pick", ("beaker",))])
    with pytest.raises(RefinementError, match=r"Goal error: the plan leaves the goal unmet: \(at beaker coaster\)"):
        plan_instruction("Place the beaker from the shelf onto the coaster.", shelf, stuck, domain=domain)


class FakeChat:
    """An OpenAI-compatible chat-completions endpoint on loopback, answering scripted replies."""

    def __init__(self, replies, status=200):
        self.replies, self.status, self.requests = list(replies), status, []
        fake = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                fake.requests.append({"path": self.path, "headers": dict(self.headers), "body": body})
                if fake.status != 200:
                    self.send_response(fake.status)
                    self.end_headers()
                    self.wfile.write(b'{"error": "overloaded"}')
                    return
                answer = {"choices": [{"message": {"role": "assistant", "content": fake.replies.pop(0)}}]}
                data = json.dumps(answer).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, *args):
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.server.shutdown()
        self.server.server_close()


def _backend(url, record=None):
    return OpenAIBackend(OpenAIConfig(base_url=url, model="test-vlm", api_key_env="DELTA_BT_TEST_KEY", timeout_s=5,
                                      record=record))


def test_openai_backend_round_trip_with_refinement(domain, shelf, tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("DELTA_BT_TEST_KEY", SECRET)
    image = tmp_path / "view.png"
    image.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 16)
    record = tmp_path / "record.jsonl"
    replies = ["Plan:\n1. Pick(beaker, shelf)\n2. Place(beaker, coaster)\nGoal:\n(at beaker coaster)",
               "Plan:\n1. Pick(beaker)\n2. Place(beaker, coaster)\nGoal:\n(at beaker coaster)"]
    with FakeChat(replies) as chat, caplog.at_level(logging.DEBUG):
        outcome = plan_instruction("Place the beaker from the shelf onto the coaster.", shelf,
                                   _backend(chat.url, str(record)), domain=domain, images=[image])
    assert len(outcome.iterations) == 2 and outcome.plan[-1].name == "place"
    assert outcome.goal == {("at", "beaker", "coaster")}  # the reply's own goal
    first, second = chat.requests
    assert first["path"] == "/v1/chat/completions" and first["body"]["model"] == "test-vlm"
    assert first["headers"]["Authorization"] == f"Bearer {SECRET}"
    system, user = first["body"]["messages"]
    assert system["role"] == "system" and "eye-in-hand" in system["content"]
    text = user["content"][0]["text"]
    for section in ("Robot state:", "Primitive actions", "PlaceInFront(o: item, r: item)", "Environment:",
                    "Known locations: home, shelf, coaster", "Task: Place the beaker from the shelf onto the coaster."):
        assert section in text
    assert user["content"][1]["image_url"]["url"].startswith("data:image/png;base64,")
    retry = second["body"]["messages"][1]["content"][0]["text"]
    assert "Your previous plan could not be executed" in retry
    assert "Failed to create Pick instance: expected 1 argument(s) (o: item), got 2." in retry
    assert "1. Pick(beaker, shelf)" in retry
    # The key goes only into the request header: never into logs, records or results.
    assert SECRET not in caplog.text and SECRET not in record.read_text() and SECRET not in repr(outcome)


def test_openai_errors_never_show_the_key(domain, shelf, monkeypatch):
    with pytest.raises(PlanningError, match="environment variable DELTA_BT_TEST_KEY"):
        plan_instruction("x", shelf, _backend("http://127.0.0.1:9/v1"), domain=domain)
    monkeypatch.setenv("DELTA_BT_TEST_KEY", SECRET)
    with FakeChat([], status=503) as chat, pytest.raises(PlanningError) as err:
        plan_instruction("x", shelf, _backend(chat.url), domain=domain)
    assert "HTTP 503" in str(err.value) and SECRET not in str(err.value)


def test_openai_reply_that_is_not_a_plan_is_fed_back(domain, shelf, monkeypatch):
    monkeypatch.setenv("DELTA_BT_TEST_KEY", SECRET)
    replies = ["I think you should pick up the beaker.",
               "1. Pick(beaker)\n2. Place(beaker, coaster)\nGoal:\n(at beaker coaster)"]
    with FakeChat(replies) as chat:
        outcome = plan_instruction("x", shelf, _backend(chat.url), domain=domain)
    assert "is not an action" in outcome.iterations[0].errors[0]
    assert "is not an action" in chat.requests[1]["body"]["messages"][1]["content"]


def test_openai_goal_block_is_asked_for_and_checked_like_the_plan(domain, shelf, monkeypatch):
    monkeypatch.setenv("DELTA_BT_TEST_KEY", SECRET)
    plan = "Plan:\n1. Pick(beaker)\n2. Place(beaker, coaster)\n"
    replies = [plan,  # no goal
               plan + "Goal:\n(on beaker coaster)",  # not a goal predicate
               plan + "Goal:\n(at beaker shelf)",  # a goal this plan does not reach
               plan + "Goal:\n(at beaker coaster)\n(handempty)"]
    with FakeChat(replies) as chat:
        outcome = plan_instruction("Put the beaker on the coaster.", shelf, _backend(chat.url), domain=domain)
    errors = [r.errors[0] for r in outcome.iterations[:3]]
    assert "the reply has no Goal: block" in errors[0]
    assert errors[1].startswith("Failed to create goal (on beaker coaster): 'on' is not a goal condition; a goal "
                                "may use (at ?item ?location)")
    assert errors[2].startswith("Goal error: the plan leaves the goal unmet: (at beaker shelf).")
    assert outcome.goal == {("at", "beaker", "coaster"), ("handempty",)}
    prompt = chat.requests[0]["body"]["messages"][1]["content"]
    assert "Goal:\n(at object_name location_name)" in prompt and "- (poured object_name object_name)" in prompt


@pytest.mark.parametrize("instruction, message", [
    ("", "the instruction is empty: say what the robot should do"),
    (" \n\t ", "the instruction is empty"),
    ("pick up the beaker " * 600, "the instruction is 11399 characters long; at most 1000 are accepted"),
])
def test_empty_and_overlong_instructions_are_refused_without_repeating_them(domain, shelf, instruction, message):
    with pytest.raises(PlanningError, match=message) as err:
        plan_instruction(instruction, shelf, "rules", domain=domain)
    assert len(str(err.value)) < 120


def test_an_ambiguous_name_lists_the_candidates_and_a_way_to_say_one(domain):
    grocery = load_scene(SCENES / "grocery_stocking.yaml")
    with pytest.raises(PlanningError) as err:
        plan_instruction("Pick up the bottle.", grocery, "rules", domain=domain)
    # the example given must itself name one object: 'the cola bottle' would be ambiguous again
    assert str(err.value) == ("'bottle' is ambiguous: it could be cola_bottle, cola_bottle_2, glass_bottle, "
                              "juice_bottle; name one of them (e.g. 'the cola bottle 2')")
    assert [a.name for a in plan_instruction("Pick up the cola bottle 2.", grocery, "rules", domain=domain).plan][-1] \
        == "pick"


def test_a_scene_name_that_is_also_a_pddl_name_is_refused_in_one_line(domain, write_scene):
    from helpers import OPEN_TABLE

    scene = load_scene(write_scene(OPEN_TABLE.replace("name: cup,", "name: container,")))
    with pytest.raises(PlanningError, match="scene 'open_table': container also name"):
        plan_instruction("Pick up the beaker.", scene, domain=domain)
