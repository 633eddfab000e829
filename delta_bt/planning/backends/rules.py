"""The embedded offline planner backend: a deterministic parser of instructions.

It understands the paper's three task families and generic pick/place/pour phrasings (see
``FORMS``) and writes a *skeleton* of key actions only; LookFor, Face and InitPose are left to
the grounded search.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable

from delta_bt.errors import PlanningError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext, Proposal
from delta_bt.planning.domain import Atom
from delta_bt.planning.mesh_select import MIN_SCORE, ranked
from delta_bt.planning.translator import RawStep

#: The instruction forms the rules backend understands, as shown in its error message.
FORMS = (
    "Place the <object> from the <location> onto the <location>.",
    "Can you make <colour> liquid in the <container>?",
    "Arrange the <objects> on the <location> to the <location> in a straight row ..., placing each one "
    "directly in front of the previous one.",
    "Pick up the <object>.",
    "Put/Place the <object> on/onto/in/at the <location>.",
    "Put/Place the <object> in front of the <object>.",
    "Put/Place the <object> between the <object> and the <object>.",
    "Pour the <container> into the <container>.",
)

_THE = r"(?:the\s+)?"


def _sole(scores: list[tuple[float, str]]) -> str | None:
    """The best-scored name of ``scores`` (best first) when it matches well enough and no other ties it."""
    if not scores or scores[0][0] < MIN_SCORE or (len(scores) > 1 and scores[1][0] == scores[0][0]):
        return None
    return scores[0][1]


class RulesBackend(PlannerBackend):
    """Deterministic instruction parser (the offline default)."""

    name = "rules"

    def __init__(self) -> None:
        self._forms: list[tuple[re.Pattern, Callable]] = [
            (re.compile(rf"^place {_THE}(?P<obj>.+?) from {_THE}(?P<src>.+?) (?:onto|on|to|into|in) "
                        rf"{_THE}(?P<dst>.+)$"), self._move),
            (re.compile(rf"^(?:can you )?make (?P<color>[a-z]+) liquid in {_THE}(?P<target>.+)$"), self._mix),
            (re.compile(rf"^arrange {_THE}(?P<objs>.+?) (?:on|at|in) {_THE}(?P<src>.+?) (?:to|onto|on) {_THE}"
                        rf"(?P<dst>.+?) in a (?:straight )?row\b.*$"), self._row),
            (re.compile(rf"^(?:pick up|pick|grab|grasp) {_THE}(?P<obj>.+)$"), self._pick),
            (re.compile(rf"^(?:put|place|move) {_THE}(?P<obj>.+?) (?:directly )?in front of {_THE}(?P<ref>.+)$"),
             self._in_front),
            (re.compile(rf"^(?:put|place|move) {_THE}(?P<obj>.+?) between {_THE}(?P<a>.+?) and {_THE}(?P<b>.+)$"),
             self._between),
            (re.compile(rf"^(?:put|place|move) {_THE}(?P<obj>.+?) (?:onto|on|into|in|at|to) {_THE}(?P<dst>.+)$"),
             self._move),
            (re.compile(rf"^pour {_THE}(?P<src>.+?) (?:into|in|onto) {_THE}(?P<dst>.+)$"), self._pour),
        ]

    def propose(self, context: PlanningContext, feedback: list[str]) -> Proposal:
        """Parse the instruction into a skeleton (feedback cannot change a deterministic parse)."""
        text = " ".join(context.instruction.strip().split())
        sentence = text.rstrip(".?!").strip().lower()
        sentence = re.sub(r"^(?:please|robot,?)\s+", "", sentence)
        for pattern, build in self._forms:
            match = pattern.match(sentence)
            if match:
                steps, goal = build(context, **match.groupdict())
                return Proposal("\n".join(f"{i + 1}. {s}" for i, s in enumerate(steps)), tuple(steps), frozenset(goal))
        raise PlanningError(f"the rules planner does not understand '{text}'; supported forms: "
                            + " | ".join(FORMS))

    # -- name resolution -----------------------------------------------------------------------
    @staticmethod
    def _describe(context: PlanningContext) -> dict[str, list[str]]:
        return {name: [obj.type, obj.model.spec.category, obj.liquid.color(context.scene.colors)]
                for name, obj in context.scene.objects.items() if name in context.problem.items}

    def _item(self, context: PlanningContext, phrase: str) -> str:
        scores = ranked(phrase, self._describe(context))
        if not scores or scores[0][0] < MIN_SCORE:
            raise PlanningError(f"no object in the scene matches '{phrase}'; objects: "
                                f"{', '.join(context.problem.items)}")
        if len(scores) > 1 and scores[1][0] == scores[0][0]:
            tied = [n for s, n in scores if s == scores[0][0]]
            said = [t.replace("_", " ") for t in tied if self._unique(context, t.replace("_", " ")) == t]
            hint = f"; name one of them (e.g. 'the {said[0]}')" if said else ""
            raise PlanningError(f"'{phrase}' is ambiguous: it could be {', '.join(tied)}{hint}")
        return scores[0][1]

    def _unique(self, context: PlanningContext, phrase: str) -> str | None:
        """The one object ``phrase`` names unambiguously, or None."""
        return _sole(ranked(phrase, self._describe(context)))

    def _items(self, context: PlanningContext, phrase: str, location: str) -> list[str]:
        # the objects the instruction meant: those at the location when it was given (the scene's
        # initial state; mid-task some have left it) and those there now
        at = {a[1] for a in context.problem.init if a[0] == "at" and a[2] == location} | {
            n for n, obj in context.scene.objects.items() if obj.location == location and n in context.problem.items}
        scores = [(s, n) for s, n in ranked(phrase, self._describe(context)) if n in at]
        best = max((s for s, _ in scores), default=0.0)
        chosen = [n for n in context.problem.items if n in at and (best >= MIN_SCORE and (best, n) in scores)]
        if not chosen:
            raise PlanningError(f"no '{phrase}' stand at {location}; there: {', '.join(sorted(at)) or 'nothing'}")
        return chosen

    @staticmethod
    def _location(context: PlanningContext, phrase: str) -> str:
        name = _sole(ranked(phrase, list(context.problem.locations)))
        if name is None:
            raise PlanningError(f"no location matches '{phrase}'; locations: {', '.join(context.problem.locations)}")
        return name

    def _place_target(self, context: PlanningContext, phrase: str) -> tuple[str, str]:
        """('location', name) or ('item', name) for a destination phrase."""
        try:
            return "location", self._location(context, phrase)
        except PlanningError:
            return "item", self._item(context, phrase)

    # -- forms ---------------------------------------------------------------------------------
    @staticmethod
    def _take(context: PlanningContext, name: str) -> list[RawStep]:
        """Pick ``name``, unless the robot already holds it."""
        return [] if ("holding", name) in context.problem.init else [RawStep("Pick", (name,))]

    def _pick(self, context: PlanningContext, obj: str) -> tuple[list[RawStep], list[Atom]]:
        name = self._item(context, obj)
        return [RawStep("Pick", (name,))], [("holding", name)]

    def _move(self, context: PlanningContext, obj: str, dst: str, src: str | None = None) -> tuple[list, list]:
        name = self._item(context, obj)
        kind, target = self._place_target(context, dst)
        if kind == "item":  # "put the flask on the tray-like object": place in front of it
            steps = [*self._take(context, name), RawStep("PlaceInFront", (name, target))]
            return steps, [("in-front-of", name, target)]
        return [*self._take(context, name), RawStep("Place", (name, target))], [("at", name, target), ("handempty",)]

    def _in_front(self, context: PlanningContext, obj: str, ref: str) -> tuple[list, list]:
        name, other = self._item(context, obj), self._item(context, ref)
        return [*self._take(context, name), RawStep("PlaceInFront", (name, other))], [("in-front-of", name, other)]

    def _between(self, context: PlanningContext, obj: str, a: str, b: str) -> tuple[list, list]:
        name, first, second = self._item(context, obj), self._item(context, a), self._item(context, b)
        return ([*self._take(context, name), RawStep("PlaceBetween", (name, first, second))],
                [("between", name, first, second)])

    def _pour(self, context: PlanningContext, src: str, dst: str) -> tuple[list, list]:
        source, target = self._item(context, src), self._item(context, dst)
        return self._pour_steps(context, [source], target)

    def _pour_steps(self, context: PlanningContext, sources: list[str], target: str) -> tuple[list, list]:
        steps, goal = [], []
        for source in sources:  # each source is put back, but the instruction asks only for the pour
            steps += [*self._take(context, source), RawStep("Pour", (source, target)), RawStep("PlaceBack", (source,))]
            goal.append(("poured", source, target))
        return steps, goal

    def _mix(self, context: PlanningContext, color: str, target: str) -> tuple[list, list]:
        colors = context.scene.colors
        if color not in colors.colors:
            raise PlanningError(f"unknown colour '{color}'; known: {', '.join(sorted(colors.colors))}")
        container = self._item(context, target)
        components = next((rule.of for rule in colors.mixes if rule.gives == color and "clear" not in rule.of),
                          (color,))
        present = set(context.scene.objects[container].liquid.volumes)
        sources = []
        for component in components:
            if component in present:
                continue
            holders = [n for n, o in context.scene.objects.items() if n != container and n in context.problem.items
                       and o.liquid.color(colors) == component]
            if not holders:
                raise PlanningError(f"to make {color} the {target} needs {component} liquid, "
                                    "but no container in the scene holds it")
            sources.append(holders[0])
        if not sources:
            raise PlanningError(f"the {target} already holds {' and '.join(components)}: nothing to pour")
        return self._pour_steps(context, sources, container)

    def _row(self, context: PlanningContext, objs: str, src: str, dst: str) -> tuple[list, list]:
        source, target = self._location(context, src), self._location(context, dst)
        names = self._items(context, objs, source)
        try:  # a row already begun (replanning mid-task) goes on from its front
            placed = self._items(context, objs, target)
        except PlanningError:
            placed = []
        behind = {a[2] for a in context.problem.init if a[0] == "in-front-of"}
        front = next((n for n in placed if n not in behind), None)
        if front is None:
            steps = [RawStep("Pick", (names[0],)), RawStep("Place", (names[0], target))]
        else:
            steps = [RawStep("Pick", (names[0],)), RawStep("PlaceInFront", (names[0], front))]
        goal: list[Atom] = [("at", names[0], target)]
        for previous, name in itertools.pairwise(names):
            steps += [RawStep("Pick", (name,)), RawStep("PlaceInFront", (name, previous))]
            goal += [("in-front-of", name, previous), ("at", name, target)]
        return steps, goal
