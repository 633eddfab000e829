"""A *simulated* VLM planner: a seeded model of the planning errors the DeLTa paper reports of
foundation VLMs, for the planning ablations of the evaluation. It is not a language model.

Its intent is always the correct plan: the rules parser's skeleton of the instruction, completed
by the grounded plan search (so it writes every LookFor, Face and InitPose a single-arm
eye-in-hand robot needs). It writes that plan with errors drawn from :class:`ErrorModel`, one
kind per failure the paper describes (Sec. III-B and the ablations (3)-(4)):

* omitted steps: a LookFor, LookForAt or PlaceBack left out;
* ignored eye-in-hand and joint constraints: a Face or InitPose left out (it perceives or acts
  on a location the camera no longer faces, or after a pour left the wrist turned);
* ignored single-arm constraint: it picks the next object before putting the held one down;
* wrong order: two neighbouring actions swapped;
* invalid names or arity: a verb that is no primitive (``Grab`` for ``Pick``), an argument left
  out or one too many;
* a partial goal: its reply ends with the goal its plan achieves (``Goal:``, the rules parser's
  goal of the instruction), and with probability ``goal_omit`` one of a goal's several conditions
  is left out of that block (a plan that misses it then passes the goal check).

On feedback (a translation error or an unmet precondition, as the refinement loop words them)
it finds the action the message names and, with probability ``fix``, repairs the difference from
its intent nearest before that action; otherwise it makes a wrong edit next to it. Each
revision may also introduce a new error elsewhere (``drift``: the paper's observation that a VLM
drifts from the task while resolving constraints). The probabilities were set once from the
paper's qualitative account (VLMs "often overlook robot-specific constraints" and "may omit
steps"); they are modelling assumptions, not fitted to its Table I. The same seed and the same
sequence of calls give the same replies.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

import numpy as np

from delta_bt.errors import PlanningError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext, Proposal
from delta_bt.planning.backends.rules import RulesBackend
from delta_bt.planning.domain import atom_text
from delta_bt.planning.search import GroundedSearch
from delta_bt.planning.translator import RawStep, TranslationError, parse_goal, parse_reply, translate


@dataclass(frozen=True)
class ErrorModel:
    """Probabilities of each error kind (per eligible action of a draft) and of the revisions.

    Attributes:
        omit: a LookFor, LookForAt or PlaceBack is left out.
        ignore_view: a Face or InitPose is left out (eye-in-hand camera, joint configuration).
        single_arm: a Pick is written before the previously held object is put down.
        swap: an action is swapped with the next one.
        bad_name: an action is written with a verb that is no primitive.
        bad_arity: an action is written with one argument too few or too many.
        goal_omit: one condition of a goal of several is left out of the reply's goal (drawn once,
            after the first draft's other errors).
        fix: on feedback, the named error is repaired (else a wrong edit is made next to it).
        drift: each revision also introduces one new error.
    """

    omit: float = 0.15
    ignore_view: float = 0.25
    single_arm: float = 0.2
    swap: float = 0.05
    bad_name: float = 0.04
    bad_arity: float = 0.03
    goal_omit: float = 0.1
    fix: float = 0.7
    drift: float = 0.2

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not 0.0 <= value <= 1.0:
                raise PlanningError(f"simulated VLM error model: {name} = {value} is not a probability in [0, 1]")


#: Verbs a VLM writes for each primitive that are not primitives themselves.
SYNONYMS = {"Pick": "Grab", "Place": "PlaceOn", "PlaceBack": "ReturnObject", "PlaceInFront": "PlaceBefore",
            "PlaceBetween": "PutBetween", "Pour": "PourInto", "LookFor": "Detect", "LookForAt": "Scan",
            "Face": "TurnTo", "InitPose": "ResetArm"}
OMITTABLE = ("LookFor", "LookForAt", "PlaceBack")
VIEW = ("Face", "InitPose")
PLACEMENTS = ("Place", "PlaceBack", "PlaceInFront", "PlaceBetween")
_NAMED = re.compile(r"(?:Failed to create|Precondition error:)\s*([A-Za-z_-]+)(?:\(([^()]*)\))?")


class SimulatedVLMBackend(PlannerBackend):
    """Seeded simulation of a VLM planner's errors (see the module docstring).

    Args:
        seed: the random seed of the error draws.
        errors: the error model.
    """

    name = "simulated_vlm"

    def __init__(self, seed: int = 0, errors: ErrorModel | None = None) -> None:
        self.seed = seed
        self.errors = errors if errors is not None else ErrorModel()
        self.rng = np.random.default_rng(seed)
        self._rules = RulesBackend()
        self._intent: tuple[RawStep, ...] = ()
        self._current: list[RawStep] = []
        self._goal: tuple[tuple[str, ...], ...] = ()  # the goal it writes
        self.injected: list[str] = []  # every error kind written so far, in order

    def propose(self, context: PlanningContext, feedback: list[str]) -> Proposal:
        """A first draft (no feedback), or a revision of the last reply that answers ``feedback``."""
        if not feedback or not self._current:
            self._intent = self.intended_plan(context)
            self._current = self._draft(list(self._intent))
            self._goal = self._draft_goal(sorted(self._rules.propose(context, []).goal))
        else:
            self._current = self._revise(self._current, feedback)
        text = "Plan:\n" + "\n".join(f"{i}. {s}" for i, s in enumerate(self._current, start=1))
        if self._goal:
            text += "\nGoal:\n" + "\n".join(atom_text(a) for a in self._goal)
        return Proposal(text, tuple(parse_reply(text)), raw_goal=parse_goal(text))

    def _draft_goal(self, goal: list[tuple[str, ...]]) -> tuple[tuple[str, ...], ...]:
        """The goal as it writes it: one of several conditions left out with ``goal_omit``."""
        if len(goal) > 1 and self._chance(self.errors.goal_omit):
            left = int(self.rng.integers(len(goal)))
            self.injected.append(f"partial goal: no {atom_text(goal[left])}")
            goal = goal[:left] + goal[left + 1:]
        return tuple(goal)

    def intended_plan(self, context: PlanningContext) -> tuple[RawStep, ...]:
        """The correct plan the simulated VLM means to write, in the paper's notation."""
        skeleton = self._rules.propose(context, [])
        try:
            steps, _ = translate(context.domain, context.problem, list(skeleton.steps))
        except TranslationError as exc:
            raise PlanningError(f"the simulated VLM has no correct plan to start from: {exc}") from None
        result = GroundedSearch(context.domain, context.problem.objects).search(steps, context.problem.init)
        if not result.ok:
            raise PlanningError("the simulated VLM has no correct plan to start from: "
                                f"{result.failure.describe(context.domain)}")
        return tuple(RawStep(context.domain.actions[s.name].paper_name, s.args) for s in result.steps)

    # -- errors --------------------------------------------------------------------------------
    def _chance(self, p: float) -> bool:
        return bool(self.rng.random() < p)

    def _draft(self, plan: list[RawStep]) -> list[RawStep]:
        """Write the intended plan with independent errors of every kind."""
        e = self.errors
        kept = []
        for step in plan:
            if step.name in OMITTABLE and self._chance(e.omit):
                self.injected.append(f"omitted {step}")
            elif step.name in VIEW and self._chance(e.ignore_view):
                self.injected.append(f"ignored the camera/joint constraint: no {step}")
            else:
                kept.append(step)
        plan = kept
        for index in range(len(plan)):
            if plan[index].name == "Pick" and self._chance(e.single_arm):
                plan = self._pick_before_placing(plan, index)
        for index in range(len(plan) - 1):
            if self._chance(e.swap):
                plan = self._swap(plan, index)
        for index in range(len(plan)):
            if self._chance(e.bad_name):
                plan = self._rename(plan, index)
            elif self._chance(e.bad_arity):
                plan = self._wrong_arity(plan, index)
        return plan

    def _pick_before_placing(self, plan: list[RawStep], index: int) -> list[RawStep]:
        """Move the placement before ``plan[index]`` (a Pick) to just after it."""
        before = [i for i in range(index) if plan[i].name in PLACEMENTS]
        if not before:
            return plan
        where = before[-1]
        moved = [*plan[:where], *plan[where + 1:index + 1], plan[where], *plan[index + 1:]]
        self.injected.append(f"ignored the single-arm constraint: {plan[index]} before {plan[where]}")
        return moved

    def _swap(self, plan: list[RawStep], index: int) -> list[RawStep]:
        if index + 1 >= len(plan) or plan[index] == plan[index + 1]:
            return plan
        self.injected.append(f"wrong order: {plan[index + 1]} before {plan[index]}")
        return [*plan[:index], plan[index + 1], plan[index], *plan[index + 2:]]

    def _rename(self, plan: list[RawStep], index: int) -> list[RawStep]:
        step = plan[index]
        wrong = RawStep(SYNONYMS.get(step.name, step.name + "Action"), step.args)
        self.injected.append(f"invalid name: {wrong} for {step}")
        return [*plan[:index], wrong, *plan[index + 1:]]

    def _wrong_arity(self, plan: list[RawStep], index: int) -> list[RawStep]:
        step = plan[index]
        if step.args and self._chance(0.5):
            args = step.args[:-1]
        else:
            args = (*step.args, step.args[-1] if step.args else "home")
        self.injected.append(f"invalid arity: {step.name}({', '.join(args)}) for {step}")
        return [*plan[:index], RawStep(step.name, tuple(args)), *plan[index + 1:]]

    def _any_error(self, plan: list[RawStep], near: int | None = None) -> list[RawStep]:
        """One new error of a random kind, at ``near`` (or anywhere)."""
        if not plan:
            return plan
        index = int(near if near is not None else self.rng.integers(len(plan)))
        index = min(max(index, 0), len(plan) - 1)
        kind = int(self.rng.integers(4))
        if kind == 0 and len(plan) > 1:
            self.injected.append(f"omitted {plan[index]}")
            return [*plan[:index], *plan[index + 1:]]
        if kind == 1 and index > 0:
            return self._swap(plan, index - 1)
        if kind == 2:
            return self._rename(plan, index)
        return self._wrong_arity(plan, index)

    # -- revisions -----------------------------------------------------------------------------
    def _named_index(self, plan: list[RawStep], feedback: list[str]) -> int | None:
        """The position of the first action a feedback message names (of those with that name,
        preferably one the intended plan does not have)."""
        intent = set(self._intent)
        for message in feedback:
            match = _NAMED.search(message)
            if match is None:
                continue
            name, args = match.group(1), match.group(2)
            wanted = None if args is None else tuple(a.strip() for a in args.split(",") if a.strip())
            found = [i for i, step in enumerate(plan) if step.name.lower() == name.lower()
                     and (wanted is None or step.args == wanted)]
            if found:
                return next((i for i in found if RawStep(plan[i].name, plan[i].args) not in intent), found[0])
        return None

    def _revise(self, plan: list[RawStep], feedback: list[str]) -> list[RawStep]:
        """Answer the feedback: fix the error it names (or not), maybe introduce a new one."""
        named = self._named_index(plan, feedback)
        current, intent = [str(s) for s in plan], [str(s) for s in self._intent]
        differences = [op for op in difflib.SequenceMatcher(None, current, intent, autojunk=False).get_opcodes()
                       if op[0] != "equal"]
        if differences and self._chance(self.errors.fix):
            at = len(plan) if named is None else named
            # The difference covering the named action, else the nearest one before it, else the first.
            before = [op for op in differences if op[1] <= at]
            covering = [op for op in before if at < max(op[2], op[1] + 1)]
            _, i1, i2, j1, j2 = covering[0] if covering else before[-1] if before else differences[0]
            plan = [*plan[:i1], *self._intent[j1:j2], *plan[i2:]]
        else:
            plan = self._any_error(plan, named)
        if self._chance(self.errors.drift):
            plan = self._any_error(plan)
        return plan
