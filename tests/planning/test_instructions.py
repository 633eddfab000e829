"""The language front end against its corpus (``instructions.yaml``): every instruction gives its
hand-written goal, and its plan validates against that goal with unified-planning; every request
that must not be guessed at is refused in one line that says why."""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import pytest
import yaml
from helpers import SCENES, up_validate

from delta_bt.errors import PlanningError
from delta_bt.planning.domain import atom_text
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.world.scene import load_scene

CORPUS_FILE = Path(__file__).with_name("instructions.yaml")
CORPUS = yaml.safe_load(CORPUS_FILE.read_text(encoding="utf-8"))
CORPUS_SCENES = ("tight_shelf", "chemical_lab", "grocery_stocking", "demo_table")
CASES = [pytest.param(scene, entry, id=f"{scene}: {entry['say'][:60]}") for scene in CORPUS_SCENES
         for entry in CORPUS[scene]]


@cache
def scene(name: str):
    return load_scene(SCENES / f"{name}.yaml")


def test_the_corpus_has_200_instructions_over_every_scene_with_the_paper_instructions():
    assert len(CASES) >= 200
    for name in CORPUS_SCENES:
        entries = CORPUS[name]
        assert all(set(e) <= {"say", "goal", "refuse", "run"} and ("goal" in e) != ("refuse" in e) for e in entries)
        assert sum("goal" in e for e in entries) >= 8 and sum("refuse" in e for e in entries) >= 3
    for name in ("tight_shelf", "chemical_lab", "grocery_stocking"):
        said = {" ".join(e["say"].split()) for e in CORPUS[name]}
        assert scene(name).instruction() in said
        assert len({e["say"] for e in CORPUS[name]}) == len(CORPUS[name])  # each said once per scene


@pytest.mark.parametrize(("name", "entry"), CASES)
def test_an_instruction_gives_its_goal_and_a_plan_that_unified_planning_validates(domain, name, entry):
    if "refuse" in entry:
        with pytest.raises(PlanningError, match=re.escape(entry["refuse"])) as err:
            plan_instruction(entry["say"], scene(name), domain=domain)
        assert "\n" not in str(err.value)
        return
    outcome = plan_instruction(entry["say"], scene(name), domain=domain)
    assert sorted(atom_text(a) for a in outcome.goal) == sorted(entry["goal"])
    problem = problem_from_scene(scene(name)).with_goal(outcome.goal)
    assert up_validate(domain, problem, outcome.plan) == "VALID"
