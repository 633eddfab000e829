"""Plan translation: a skeleton plan (action names and arguments, as a planner backend wrote
them) -> planner steps over the domain's primitive actions, with the paper's error messages.

Checks, per action: that it is a defined primitive, that it has the right number of arguments,
and that every argument names an object or location of the problem of the right type. Item
names a planner paraphrases (``cola_on_the_shelf``) are resolved to the problem's objects by
token similarity when one object matches clearly best.

A reply may end with the goal its plan achieves (``Goal:``, one PDDL atom per line):
:func:`parse_goal` reads it and :func:`translate_goal` checks it against the domain's goal
predicates (:data:`GOAL_PREDICATES`) and the problem's objects, with messages in the same style.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from delta_bt.errors import PlanningError
from delta_bt.planning.domain import RESULT_PREDICATES, Domain
from delta_bt.planning.mesh_select import best_match, tokens
from delta_bt.planning.problem import Problem
from delta_bt.planning.search import Step
from delta_bt.text import quote

_GOAL_LINE = re.compile(r"^\s*(?:[-*]\s*)?\(\s*([a-z][a-z_-]*)((?:\s+[A-Za-z0-9][A-Za-z0-9_-]*)*)\s*\)\s*$")
#: What an instruction may ask for: the world's state after the task. The domain's other
#: predicates are the robot's own bookkeeping (the camera's view, saved poses, maps) or fixed.
GOAL_PREDICATES = ("at", "holding", "handempty", "poured", "in-front-of", "between", "liquid-color")
_ACTION_LINE = re.compile(r"^\s*(?:(?:\d+)\s*[.):]\s*|[-*]\s*)?([A-Za-z][A-Za-z_-]*)\s*\(([^()]*)\)\s*[.;,]?\s*$")


@dataclass(frozen=True)
class RawStep:
    """One action as a planner wrote it: ``name(args...)``, and where (line of its reply)."""

    name: str
    args: tuple[str, ...]
    line: int = 0

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"


class ReplyFormatError(PlanningError):
    """A planner's reply is not a plan in the required format."""


class TranslationError(PlanningError):
    """Some actions of a skeleton cannot be translated; ``messages`` has one per bad action."""

    def __init__(self, messages: list[str]) -> None:
        self.messages = messages
        super().__init__(" ".join(messages))


def parse_reply(text: str) -> list[RawStep]:
    """Strictly parse a planner reply: after an optional line ``Plan:``, one action per line,
    ``Name(arg, arg)``, optionally numbered (``1.``) or bulleted; code fences and blank lines are
    ignored. Nothing in the reply is evaluated.

    Raises:
        ReplyFormatError: naming the first line that is not an action.
    """
    lines = text.splitlines()
    start = next((i + 1 for i, line in enumerate(lines) if line.strip().lower().rstrip(":") == "plan"), 0)
    end = _goal_line(lines)
    steps = []
    for number, line in enumerate(lines[start:end], start=start + 1):
        stripped = line.strip()
        if not stripped or stripped.startswith("```"):
            continue
        match = _ACTION_LINE.match(stripped)
        if match is None:
            raise ReplyFormatError(f"reply line {number}: {quote(stripped)} is not an action; expected one action "
                                   "per line written Name(arg, ...), e.g. 1. Pick(cola)")
        args = tuple(a.strip().strip("'\"") for a in match.group(2).split(",") if a.strip())
        steps.append(RawStep(match.group(1), args, number))
    if not steps:
        raise ReplyFormatError("the reply contains no actions; expected one action per line, e.g. 1. Pick(cola)")
    return steps


def _goal_line(lines: list[str]) -> int:
    """The index of a reply's ``Goal:`` line (its plan ends there), or the number of lines."""
    return next((i for i, line in enumerate(lines) if line.strip().lower().rstrip(":") == "goal"), len(lines))


@dataclass(frozen=True)
class RawAtom:
    """One goal condition as a planner wrote it: ``(predicate args...)``, and where (line)."""

    predicate: str
    args: tuple[str, ...]
    line: int = 0

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"


def parse_goal(text: str) -> tuple[RawAtom, ...] | None:
    """Strictly parse the ``Goal:`` block of a planner reply: after that line, one PDDL atom per
    line, ``(predicate arg ...)``, optionally bulleted; code fences and blank lines are ignored.
    None when the reply has no ``Goal:`` line.

    Raises:
        ReplyFormatError: naming the first line that is not an atom, or an empty block.
    """
    lines = text.splitlines()
    start = _goal_line(lines)
    if start == len(lines):
        return None
    atoms = []
    for number, line in enumerate(lines[start + 1:], start=start + 2):
        stripped = line.strip()
        if not stripped or stripped.startswith("```"):
            continue
        match = _GOAL_LINE.match(stripped)
        if match is None:
            raise ReplyFormatError(f"reply line {number}: {quote(stripped)} is not a goal condition; expected one "
                                   "per line written (predicate argument ...), e.g. (at beaker coaster)")
        atoms.append(RawAtom(match.group(1), tuple(match.group(2).split()), number))
    if not atoms:
        raise ReplyFormatError("the reply's Goal: block is empty; expected one condition per line, "
                               "e.g. (at beaker coaster)")
    return tuple(atoms)


def goal_predicates(domain: Domain) -> dict[str, tuple[str, ...]]:
    """The conditions a goal may use, with their argument types: the domain's goal predicates and
    the result conditions (:data:`~delta_bt.planning.domain.RESULT_PREDICATES`)."""
    return {p: domain.predicates.get(p, RESULT_PREDICATES.get(p)) for p in GOAL_PREDICATES
            if p in domain.predicates or p in RESULT_PREDICATES}


def translate_goal(domain: Domain, problem: Problem, goal: tuple[RawAtom, ...],
                   colors: tuple[str, ...] = ()) -> frozenset[tuple[str, ...]]:
    """The goal atoms of ``goal``: each a goal predicate of the domain with its arity, over the
    problem's objects of the right types (exact names: a goal is not paraphrased) and the scene's
    liquid ``colors``.

    Raises:
        TranslationError: with ``Failed to create goal (...): {error}.`` for each bad atom.
    """
    conditions = goal_predicates(domain)
    known = ", ".join(f"({p}{''.join(' ?' + t for t in types)})" for p, types in conditions.items())
    by_type = {"item": list(problem.items), "location": list(problem.locations), "color": sorted(colors)}
    errors, atoms = [], set()
    for raw in goal:
        types = conditions.get(raw.predicate)
        if types is None:
            errors.append(f"Failed to create goal {raw}: '{raw.predicate}' is not a goal condition; a goal may "
                          f"use {known}.")
            continue
        if len(raw.args) != len(types):
            errors.append(f"Failed to create goal {raw}: '{raw.predicate}' takes {len(types)} argument(s), "
                          f"got {len(raw.args)}.")
            continue
        wrong = [f"'{value}' is not {_a(kind)} of the scene (known: {', '.join(by_type.get(kind, [])) or 'none'})"
                 for value, kind in zip(raw.args, types) if value not in by_type.get(kind, [])]
        if wrong:
            errors.append(f"Failed to create goal {raw}: {'; '.join(wrong)}.")
            continue
        atoms.add((raw.predicate, *raw.args))
    if errors:
        raise TranslationError(errors)
    return frozenset(atoms)


def translate(domain: Domain, problem: Problem, skeleton: list[RawStep]) -> tuple[list[Step], dict[str, str]]:
    """Translate a skeleton into steps.

    Returns:
        The steps, and the paraphrased names resolved on the way (given -> problem object).

    Raises:
        TranslationError: with ``Failed to create {action} instance: {error}.`` for each bad action.
    """
    errors, steps, resolved = [], [], {}
    primitives = ", ".join(s.signature for s in domain.actions.values())
    by_type = {"item": list(problem.items), "location": list(problem.locations)}
    for raw in skeleton:
        schema = domain.action(raw.name)
        if schema is None:
            errors.append(f"Failed to create {raw.name} instance: '{raw.name}' is not a primitive action; "
                          f"the primitive actions are {primitives}.")
            continue
        if len(raw.args) != len(schema.given):
            params = ", ".join(f"{n[1:]}: {t}" for n, t in schema.given) or "none"
            errors.append(f"Failed to create {schema.paper_name} instance: expected {len(schema.given)} "
                          f"argument(s) ({params}), got {len(raw.args)}.")
            continue
        args, problems = [], []
        for value, (param, kind) in zip(raw.args, schema.given):
            name, problem_text = _argument(value, param[1:], kind, by_type)
            if problem_text:
                problems.append(problem_text)
            else:
                if name != value:
                    resolved[value] = name
                args.append(name)
        if problems:
            errors.append(f"Failed to create {schema.paper_name} instance: {'; '.join(problems)}.")
            continue
        steps.append(Step(schema.name, tuple(args)))
    if errors:
        raise TranslationError(errors)
    return steps, resolved


def _a(word: str) -> str:
    return f"an {word}" if word[:1] in "aeiou" else f"a {word}"


def _argument(value: str, param: str, kind: str, by_type: dict[str, list[str]]) -> tuple[str, str]:
    """The problem object ``value`` stands for, or an error text."""
    if value in by_type.get(kind, []):
        return value, ""
    for other, names in by_type.items():
        if other != kind and value in names:
            return value, f"'{value}' is {_a(other)}, but parameter {param} must be {_a(kind)}"
    candidates = by_type.get(kind, [])
    # Location words in an item's paraphrase (cola_on_the_shelf) say where it is, not what it is.
    ignore = frozenset(t for loc in by_type.get("location", []) for t in tokens(loc)) if kind == "item" else frozenset()
    match = best_match(value, candidates, ignore)
    if match is not None:
        return match, ""
    return value, f"unknown {kind} '{value}' for parameter {param}; known: {', '.join(candidates) or '(none)'}"
