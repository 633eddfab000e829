"""The embedded offline planner backend: a grammar-based reading of the instruction.

The language front end (:mod:`delta_bt.planning.language`) parses the instruction and resolves
its names into requests (pick, place, place in front of or between, put back, pour, make a
colour, a row); this backend turns them, in order, into a *skeleton* of key actions (LookFor,
Face and InitPose are left to the grounded search) and the goal the instruction states, tracking
what the hand holds from one request to the next. A request that puts something down (place,
front, between, back, a row) adds ``(handempty)`` to the goal, dropped again by a later pick; a
pour's put-back is the robot's own tidying and adds nothing.
"""

from __future__ import annotations

import itertools

from delta_bt.errors import PlanningError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext, Proposal
from delta_bt.planning.domain import Atom
from delta_bt.planning.language.resolve import Names, said
from delta_bt.planning.language.semantics import Interpreter, Request
from delta_bt.planning.language.syntax import parse
from delta_bt.planning.translator import RawStep


class _Draft:
    """The skeleton and goal built so far, and what the hand holds after them."""

    def __init__(self, context: PlanningContext, names: Names) -> None:
        self.context, self.names = context, names
        self.steps: list[RawStep] = []
        self.goal: list[Atom] = []
        init = context.problem.init
        self.held = next((a[1] for a in init if a[0] == "holding"), None)
        self.asked = False  # whether the instruction itself took what the hand holds
        self.picked_from = {a[1]: a[2] for a in init if a[0] == "picked-from"}
        self.placed: set[str] = set()  # set down by this instruction: its pose is saved then

    def look(self, *names: str) -> None:
        """Look for the reference objects ``names`` of a place before taking what goes beside
        them: with a free hand, nothing held hides them from the eye-in-hand camera. One set down
        earlier in the instruction is known where it was left."""
        for name in names:
            if name not in self.placed and name != self.held and RawStep("LookFor", (name,)) not in self.steps:
                self.steps.append(RawStep("LookFor", (name,)))

    def forget(self, name: str) -> None:
        """Drop the goal atoms that said where ``name`` is (it is moved again)."""
        self.goal = [a for a in self.goal if not (len(a) > 1 and a[1] == name and a[0] in
                                                   ("at", "holding", "in-front-of", "between"))]

    def add(self, *atoms: Atom) -> None:
        self.goal += [a for a in atoms if a not in self.goal]

    def take(self, name: str) -> None:
        """Pick ``name`` unless the hand already holds it. Two objects the instruction takes one
        after the other without putting the first down are refused (the robot has one hand); what
        the hand held before the instruction (a replan mid-task) is the grounded search's to put
        down, or the replan's tail search's to skip to."""
        if self.held == name:
            return
        if self.held is not None and self.asked:
            raise PlanningError(f"the robot holds the {said(self.held)}: say where to put it before it takes "
                                f"the {said(name)} (it has one hand)")
        self.steps.append(RawStep("Pick", (name,)))
        self.picked_from[name] = sorted(self.names.at[name])[0]
        self.held, self.asked = name, True
        self.goal = [a for a in self.goal if a != ("handempty",)]

    def release(self, name: str, step: RawStep, *atoms: Atom) -> None:
        """Take ``name`` and put it down by ``step``: the goal gains ``atoms`` and an empty hand
        (until a later request takes something again)."""
        self.take(name)
        self.steps.append(step)
        self.held = None
        self.placed.add(name)
        self.forget(name)
        self.add(*atoms, ("handempty",))

    def pour(self, source: str, target: str) -> None:
        for name in (source, target):
            if name not in self.names.containers:
                raise PlanningError(f"the {said(name)} is not a container: nothing can be poured from or into it")
        if not self.names.liquid.get(source):
            raise PlanningError(f"the {said(source)} is empty: there is nothing to pour from it")
        if ("poured", source, target) in self.goal:
            return
        self.take(source)
        self.steps += [RawStep("Pour", (source, target)), RawStep("PlaceBack", (source,))]
        self.held = None
        self.forget(source)
        self.add(("poured", source, target))


class RulesBackend(PlannerBackend):
    """Grammar-based instruction reader (the offline default)."""

    name = "rules"

    def propose(self, context: PlanningContext, feedback: list[str]) -> Proposal:
        """Parse the instruction into a skeleton and its goal (feedback cannot change a deterministic parse)."""
        text = " ".join(context.instruction.strip().split())
        names = Names(context)
        requests = Interpreter(names).requests(parse(text))
        draft = _Draft(context, names)
        for request in requests:
            self._apply(draft, request)
        if not draft.steps:
            raise PlanningError(f"nothing to do: '{text}' is already so")
        steps = tuple(draft.steps)
        return Proposal("\n".join(f"{i + 1}. {s}" for i, s in enumerate(steps)), steps, frozenset(draft.goal))

    def _apply(self, draft: _Draft, request: Request) -> None:
        args = request.args
        if request.kind == "pick":
            draft.take(args[0])
            draft.forget(args[0])
            draft.add(("holding", args[0]))
        elif request.kind == "place":
            draft.release(args[0], RawStep("Place", args), ("at", *args))
        elif request.kind == "front":
            draft.look(args[1])
            draft.release(args[0], RawStep("PlaceInFront", args), ("in-front-of", *args))
        elif request.kind == "between":
            draft.look(*args[1:])
            draft.release(args[0], RawStep("PlaceBetween", args), ("between", *args))
        elif request.kind == "back":
            if draft.held != args[0]:
                raise PlanningError(f"the robot does not hold the {said(args[0])}: 'back' puts back what it "
                                    "has picked up")
            draft.release(args[0], RawStep("PlaceBack", args), ("at", args[0], draft.picked_from[args[0]]))
        elif request.kind == "pour":
            draft.pour(*args)
        elif request.kind == "make":
            for source in self._sources(draft.context, draft.names, args[0], request.colour):
                draft.pour(source, args[0])
            draft.add(("liquid-color", args[0], request.colour))
        else:
            self._row(draft, request)

    @staticmethod
    def _sources(context: PlanningContext, names: Names, target: str, color: str) -> list[str]:
        """The containers to pour into ``target`` so that it shows ``color`` (by the mixing rules of
        ``config/liquids.yaml``), one per missing component."""
        colors = context.scene.colors
        if color not in colors.colors:
            raise PlanningError(f"unknown colour '{color}'; known: {', '.join(sorted(colors.colors))}")
        if target not in names.containers:
            raise PlanningError(f"the {said(target)} is not a container: no liquid can be made in it")
        components = next((rule.of for rule in colors.mixes if rule.gives == color and "clear" not in rule.of),
                          (color,))
        present = set(context.scene.objects[target].liquid.volumes)
        sources = []
        for component in components:
            if component in present:
                continue
            holders = [n for n in names.items if n != target and names.liquid.get(n) == component]
            if not holders:
                raise PlanningError(f"to make {color} the {said(target)} needs {component} liquid, "
                                    "but no container in the scene holds it")
            sources.append(holders[0])
        if not sources:
            raise PlanningError(f"the {said(target)} already holds {' and '.join(components)}: nothing to pour")
        return sources

    @staticmethod
    def _row(draft: _Draft, request: Request) -> None:
        """Each object on the location, each placed in front of the one before it."""
        names, target = list(request.args), request.target
        draft.release(names[0], RawStep("Place", (names[0], target)), ("at", names[0], target))
        for previous, name in itertools.pairwise(names):
            draft.release(name, RawStep("PlaceInFront", (name, previous)), ("at", name, target),
                          *([("in-front-of", name, previous)] if request.chained else []))
