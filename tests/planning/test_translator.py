import pytest
from helpers import SCENES

from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.search import Step
from delta_bt.planning.translator import (
    RawStep,
    ReplyFormatError,
    TranslationError,
    parse_goal,
    parse_reply,
    translate,
    translate_goal,
)
from delta_bt.world.scene import load_scene


@pytest.fixture(scope="module")
def problem():
    return problem_from_scene(load_scene(SCENES / "tight_shelf.yaml"))


def test_reply_parsing_accepts_numbered_bulleted_and_fenced_lines():
    reply = "Plan:\n```\n1. Pick(cola_bottle)\n- Place(cola_bottle, 'shelf')\n3) InitPose()\n```\n"
    steps = parse_reply(reply)
    assert [str(s) for s in steps] == ["Pick(cola_bottle)", "Place(cola_bottle, shelf)", "InitPose()"]
    assert steps[0].line == 3


@pytest.mark.parametrize(("reply", "message"), [
    ("Plan:\n1. Pick(cola)\nThen put it away.\n", r"reply line 3: 'Then put it away.' is not an action"),
    ("Sure! Here you go.", r"reply line 1: 'Sure! Here you go.' is not an action"),
    ("Plan:\n", "the reply contains no actions"),
    ("1. Pick(__import__('os').system('true'))", "is not an action"),
])
def test_reply_parsing_is_strict(reply, message):
    with pytest.raises(ReplyFormatError, match=message):
        parse_reply(reply)


def test_translation_of_a_valid_skeleton(domain, problem):
    steps, resolved = translate(domain, problem, [RawStep("Pick", ("cola_bottle",)),
                                                  RawStep("place", ("cola_bottle", "shelf"))])
    assert steps == [Step("pick", ("cola_bottle",)), Step("place", ("cola_bottle", "shelf"))]
    assert resolved == {}


def test_paraphrased_names_resolve_to_scene_objects(domain, problem):
    steps, resolved = translate(domain, problem, [RawStep("Pick", ("cola_on_the_shelf",))])
    assert steps == [Step("pick", ("cola_bottle",))] and resolved == {"cola_on_the_shelf": "cola_bottle"}


def test_translation_errors_use_the_papers_form(domain, problem):
    skeleton = [RawStep("Grab", ("cola_bottle",)), RawStep("Pick", ("cola_bottle", "shelf")),
                RawStep("Pick", ("teapot",)), RawStep("Place", ("shelf", "cola_bottle")),
                RawStep("Pick", ("bottle",))]
    with pytest.raises(TranslationError) as err:
        translate(domain, problem, skeleton)
    messages = err.value.messages
    assert messages[0].startswith("Failed to create Grab instance: 'Grab' is not a primitive action; "
                                  "the primitive actions are ")
    assert "PlaceInFront(o: item, r: item)" in messages[0] and messages[0].endswith(".")
    assert messages[1] == "Failed to create Pick instance: expected 1 argument(s) (o: item), got 2."
    assert messages[2] == ("Failed to create Pick instance: unknown item 'teapot' for parameter o; known: "
                           "beaker, juice_bottle, cola_bottle.")
    assert messages[3] == ("Failed to create Place instance: 'shelf' is a location, but parameter o must be an "
                           "item; 'cola_bottle' is an item, but parameter l must be a location.")
    # "bottle" matches two objects equally: ambiguous, so it is not guessed.
    assert messages[4].startswith("Failed to create Pick instance: unknown item 'bottle'")


def test_a_goal_block_ends_the_plan_and_is_parsed_strictly():
    reply = "Plan:\n1. Pick(beaker)\n2. Place(beaker, coaster)\n\nGoal:\n```\n(at beaker coaster)\n- (handempty)\n```\n"
    assert [str(s) for s in parse_reply(reply)] == ["Pick(beaker)", "Place(beaker, coaster)"]
    assert [(str(a), a.line) for a in parse_goal(reply)] == [("(at beaker coaster)", 7), ("(handempty)", 8)]
    assert parse_goal("Plan:\n1. Pick(beaker)") is None  # no block: nothing stated
    with pytest.raises(ReplyFormatError, match=r"reply line 3: 'the beaker is on the coaster' is not a goal"):
        parse_goal("1. Pick(beaker)\nGoal:\nthe beaker is on the coaster")
    with pytest.raises(ReplyFormatError, match="Goal: block is empty"):
        parse_goal("1. Pick(beaker)\nGoal:\n")


def test_goal_translation_checks_predicates_arity_and_names(domain, problem):
    goal = parse_goal("Goal:\n(at beaker coaster)\n(poured beaker beaker)")
    assert translate_goal(domain, problem, goal) == {("at", "beaker", "coaster"), ("poured", "beaker", "beaker")}
    bad = parse_goal("Goal:\n(facing coaster)\n(at beaker)\n(at beaker kitchen)\n(holding coaster)")
    with pytest.raises(TranslationError) as err:
        translate_goal(domain, problem, bad)
    first, arity, place, kind = err.value.messages
    assert first.startswith("Failed to create goal (facing coaster): 'facing' is not a goal condition")
    assert arity == "Failed to create goal (at beaker): 'at' takes 2 argument(s), got 1."
    assert place.startswith("Failed to create goal (at beaker kitchen): 'kitchen' is not a location of the scene")
    assert kind.startswith("Failed to create goal (holding coaster): 'coaster' is not an item of the scene")
