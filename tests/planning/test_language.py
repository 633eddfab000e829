"""The language front end's parts: normalisation, word classes and joining words, the grammar's
errors, and name resolution (ordinals, plurals, colours, locations)."""

from __future__ import annotations

import pytest
from helpers import SCENES

from delta_bt.planning.backends.base import PlanningContext
from delta_bt.planning.language.lexicon import tokens
from delta_bt.planning.language.normalise import normalise
from delta_bt.planning.language.resolve import Names, body_colour
from delta_bt.planning.language.syntax import Item, LanguageError, parse
from delta_bt.planning.problem import problem_from_scene
from delta_bt.world.scene import load_scene


def kinds(text: str) -> list[str]:
    return [f"{t.type}:{t}" if t.type.startswith("_") else t.type for t in tokens(text)]


def test_normalise_drops_filler_by_whole_words_and_joins_multiword_expressions():
    assert normalise("Could you please put some beaker in front of the mug, thanks!") == \
        "put some beaker in_front_of the mug"  # "some" keeps its "me"; "so" is not dropped inside a word
    assert normalise("First pick up the cup. After that, fill up the mug") == "pick_up the cup . fill the mug"
    assert normalise("pick up the cup, then fill the mug") == "pick_up the cup then fill the mug"
    assert normalise("I'd like the beaker on the coaster") == "i_would_like the beaker on the coaster"


def test_a_joining_word_starts_a_clause_joins_a_list_or_shares_the_verb():
    assert kinds("pick up the cup and put it on the shelf") == [
        "VERB", "DET", "WORD", "_SEP:and", "VERB", "PRONOUN", "PREP", "DET", "WORD"]
    assert kinds("put the cup and the mug on the shelf")[3] == "_AND:and"  # before any preposition: a list
    assert kinds("put the mug between the cup and the jar")[6] == "_AND:and"  # inside "between A and B"
    assert kinds("put the mug on the shelf and the cup too")[6] == "_GAP:and"  # after one: the verb is shared
    assert "and" not in [str(t) for t in tokens("take the cup off the shelf and onto the mat")]  # two phrases


def test_a_verb_after_a_determiner_is_a_name_word():
    assert kinds("put the empty mug on the place area") == ["VERB", "DET", "WORD", "WORD", "PREP", "DET", "WORD",
                                                             "WORD"]


def test_grammar_errors_name_the_word_where_reading_stopped():
    with pytest.raises(LanguageError, match="'juggle' is not a verb it knows"):
        parse("Juggle the cup")
    with pytest.raises(LanguageError, match="it stops after 'on'"):
        parse("put the cup on")
    with pytest.raises(LanguageError, match=r"it did not expect 'in front of' \(word 5\)"):
        parse("put the cup on in front of the mug")


def test_body_colour_names_only_near_colours_and_never_clear():
    named = {"orange": (0.95, 0.50, 0.05), "brown": (0.40, 0.25, 0.10), "clear": (0.85, 0.90, 0.95)}
    assert body_colour((0.95, 0.55, 0.10, 1.0), named) == "orange"  # 0.071 away
    assert body_colour((0.55, 0.08, 0.05, 1.0), named) == ""  # 0.232 from brown, over the limit
    assert body_colour((0.85, 0.90, 0.95, 1.0), named) == ""


@pytest.fixture(scope="module")
def grocery(domain):
    scene = load_scene(SCENES / "grocery_stocking.yaml")
    return Names(PlanningContext("", scene, problem_from_scene(scene), domain))


def item(text: str) -> Item:
    words = text.split()
    dets = tuple(w for w in words if w in ("the", "second", "first", "last", "other", "all", "both", "two"))
    return Item(dets, tuple(w for w in words if w not in dets))


def test_ordinals_count_in_the_order_of_numbered_names(grocery):
    assert grocery.one(item("the first cola bottle")) == "cola_bottle"
    assert grocery.one(item("the second cola bottle")) == "cola_bottle_2"
    assert grocery.one(item("the last cola bottle")) == "cola_bottle_2"
    assert grocery.one(item("the other cola bottle"), previous="cola_bottle") == "cola_bottle_2"
    with pytest.raises(LanguageError, match="'cola bottle' is ambiguous"):
        grocery.one(item("the cola bottle"))
    assert grocery.one(item("the cola bottle"), exclude=frozenset({"cola_bottle_2"})) == "cola_bottle"


def test_plurals_quantifiers_and_counts(grocery):
    assert grocery.is_plural(item("the bottles")) and grocery.is_plural(item("all the bottle"))
    assert not grocery.is_plural(item("the glass bottle")) and not grocery.is_plural(item("the glass"))
    assert grocery.many(item("both cola bottles")) == ["cola_bottle", "cola_bottle_2"]
    with pytest.raises(LanguageError, match="names 2, but 4 fit"):
        grocery.many(item("two bottles"))
    assert grocery.many(item("the bottles"), scope="staging_area") == list(grocery.items)


def test_materials_and_colours_describe_objects(grocery):
    assert grocery.one(item("the transparent bottle")) == "glass_bottle"
    assert grocery.one(item("the orange bottle")) == "juice_bottle"  # its body colour


def test_a_location_is_named_by_its_own_words_before_its_fixtures(domain):
    scene = load_scene(SCENES / "chemical_lab.yaml")  # both locations lie on the lab bench
    names = Names(PlanningContext("", scene, problem_from_scene(scene), domain))
    assert names.location(item("the lab area")) == "lab_area"
    assert names.location(item("the staging area")) == "staging_area"
    assert names.location(item("the bench")) is None  # both: ambiguous
