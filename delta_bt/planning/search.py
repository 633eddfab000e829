"""Grounded plan search (the paper's Algorithm 1).

The skeleton is split into subtasks at placement actions. Within a subtask the key actions
(object manipulation) are validated in order by simulating preconditions and effects, each first
after the connecting steps the skeleton lists before it, in its order; when one fails, a backward
breadth-first search inserts connecting actions (LookFor, Face, InitPose, ...) and
order-independent actions (PlaceBack of the held object) in front of the first failing step
until the sequence is executable, tracking visited plans V and the actions U used on each branch,
and giving up after ``max_nodes`` expansions. A continuous feasibility hook (for example IK
reachability from the motion layer) can veto a symbolically valid step and name the atoms that
would make it feasible (``("arm-ready",)`` asks for an InitPose).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from itertools import product

from delta_bt.planning.domain import KEY_ACTIONS, PLACEMENT_ACTIONS, Atom, Domain, atom_text, substitute
from delta_bt.types import GroundAction

#: Feasibility hook: given a symbolically applicable ground action, the state before it and the
#: ground actions before it, return None when feasible, else the atoms that would make it
#: feasible (``("arm-ready",)`` asks for an InitPose first) or a reason string (not repairable).
Feasibility = Callable[[GroundAction, frozenset[Atom], tuple[GroundAction, ...]], "tuple[Atom, ...] | str | None"]

#: Key actions that may be inserted anywhere to free the hand (order-independent actions A_s).
ORDER_INDEPENDENT = ("placeback",)
DEFAULT_MAX_NODES = 500


@dataclass(frozen=True)
class Step:
    """A planner-level action: a schema name and the arguments the planner gives, e.g. Pick(cola)."""

    name: str
    args: tuple[str, ...] = ()

    def paper(self, domain: Domain) -> str:
        """The paper's notation, ``Pick(cola)``."""
        schema = domain.actions.get(self.name)
        return f"{schema.paper_name if schema else self.name}({', '.join(self.args)})"


@dataclass(frozen=True)
class StepFailure:
    """Why ``step`` (at ``index`` of the simulated sequence) cannot run in ``state``."""

    index: int
    step: Step
    unmet: tuple[Atom, ...]
    state: frozenset[Atom]
    reason: str = ""

    def describe(self, domain: Domain) -> str:
        """One line: the action and its unmet preconditions."""
        unmet = ", ".join(atom_text(a) for a in self.unmet)
        detail = f"unmet precondition {unmet}" if unmet else ""
        if self.reason:
            detail = f"{detail}; {self.reason}" if detail else self.reason
        return f"{self.step.paper(domain)}: {detail}"


@dataclass(frozen=True)
class SearchResult:
    """Outcome of the grounded search: the executable plan, or the failure and the partial plan."""

    steps: tuple[Step, ...]
    plan: tuple[GroundAction, ...]
    failure: StepFailure | None = None
    failed_key: Step | None = None
    nodes: int = 0
    final_state: frozenset[Atom] = field(default_factory=frozenset)
    failed_sequence: tuple[Step, ...] = ()  # the searched sequence the failure belongs to

    @property
    def ok(self) -> bool:
        """Whether a complete executable plan was found."""
        return self.failure is None


def simulate(domain: Domain, steps: Iterable[Step], state: frozenset[Atom], feasibility: Feasibility | None = None,
             ) -> tuple[list[GroundAction], frozenset[Atom], StepFailure | None]:
    """Apply ``steps`` from ``state``: s_{t+1} = EFF(a, s_t), valid if PRE(a, s_t) holds."""
    plan: list[GroundAction] = []
    for index, step in enumerate(steps):
        schema = domain.actions[step.name]
        binding, missing = schema.bind(step.args, state)
        unmet = tuple(a for a in (substitute(t, binding) for t in schema.precondition)
                      if a not in state and (a in missing or not any(v.startswith("?") for v in a[1:])))
        if unmet:
            return plan, state, StepFailure(index, step, unmet, state)
        action = schema.ground(binding)
        if feasibility is not None:
            verdict = feasibility(action, state, tuple(plan))
            if verdict:
                needed = () if isinstance(verdict, str) else tuple(verdict)
                reason = verdict if isinstance(verdict, str) else "the joint configuration does not suit it"
                return plan, state, StepFailure(index, step, needed, state, reason)
        state = (state - {substitute(t, binding) for t in schema.delete}) | {substitute(t, binding) for t in schema.add}
        plan.append(action)
    return plan, state, None


def split_subtasks(steps: list[Step]) -> list[list[Step]]:
    """Split a skeleton after each placement action."""
    subtasks, current = [], []
    for step in steps:
        current.append(step)
        if step.name in PLACEMENT_ACTIONS:
            subtasks.append(current)
            current = []
    if current:
        subtasks.append(current)
    return subtasks


class GroundedSearch:
    """Algorithm 1 over a domain and the typed objects of one problem.

    Args:
        domain: the parsed domain.
        objects: type name -> object names of the problem.
        max_nodes: expansions allowed per key action.
        feasibility: optional continuous feasibility hook.
    """

    def __init__(self, domain: Domain, objects: dict[str, list[str]], max_nodes: int = DEFAULT_MAX_NODES,
                 feasibility: Feasibility | None = None) -> None:
        self.domain = domain
        self.max_nodes = max_nodes
        self.feasibility = feasibility
        self._connecting = [Step(schema.name, values) for schema in domain.actions.values()
                            if schema.name not in KEY_ACTIONS
                            for values in product(*(objects.get(t, []) for _, t in schema.given))]

    def relevant(self, failure: StepFailure) -> list[Step]:
        """A_s: connecting actions whose effects achieve an unmet precondition, and the
        order-independent actions that apply in the failing state (PlaceBack of the held object)."""
        found = []
        for step in self._connecting:
            schema = self.domain.actions[step.name]
            binding, _ = schema.bind(step.args, failure.state)  # state-bound parameters as they are now
            adds = [substitute(a, binding) for a in schema.add]
            if any(_unifies(add, atom) for add in adds for atom in failure.unmet):
                found.append(step)
        for name in ORDER_INDEPENDENT:
            for atom in sorted(failure.state):
                if atom[0] == "holding":
                    found.append(Step(name, (atom[1],)))
        return found

    def search(self, skeleton: list[Step], init: frozenset[Atom]) -> SearchResult:
        """Ground ``skeleton`` from state ``init`` (Algorithm 1)."""
        plan: list[GroundAction] = []
        done_steps: list[Step] = []
        state = init
        nodes = 0
        for subtask in split_subtasks(list(skeleton)):
            key_actions = [s for s in subtask if s.name in KEY_ACTIONS]
            connecting = [s for s in subtask if s.name not in KEY_ACTIONS]
            if not key_actions:  # a subtask of connecting actions only: keep those that apply
                key_actions, connecting = connecting, []
            current: list[Step] = []
            before = _connecting_before(subtask)
            for key in key_actions:
                # the skeleton's own connecting steps before this key action first, in its order
                # (a LookFor of a place's reference before the pick: seen with a free hand), then
                # the key action alone; the search inserts what either lacks
                seeds = [[*current, *before.get(key, ()), key], [*current, key]]
                queue = deque((seed, frozenset()) for seed in seeds)
                visited: set[tuple[Step, ...]] = set()
                expanded, found, last_failure, last_size, last_candidate = 0, None, None, 0, []
                while queue:
                    candidate, used = queue.popleft()
                    if tuple(candidate) in visited:
                        continue
                    visited.add(tuple(candidate))
                    _, _, failure = simulate(self.domain, candidate, state, self.feasibility)
                    if failure is None:
                        found = candidate
                        break
                    # U holds (action, state it was inserted in): an action may recur in another state
                    # (Face the coaster again after an InitPose), never twice in the same one.
                    place = failure.state
                    successors = [[*candidate[:failure.index], extra, *candidate[failure.index:]]
                                  for extra in self._update_queue(failure, connecting, used, place)]
                    successors = [s for s in successors if tuple(s) not in visited]
                    # Report the failure of the key action closest to satisfied, else the first one.
                    at_key = failure.step == key and (last_failure is None or last_failure.step != key
                                                      or len(failure.unmet) < last_size)
                    if last_failure is None or at_key:
                        last_failure, last_size, last_candidate = failure, len(failure.unmet), candidate
                    queue.extend((s, used | {(s[failure.index], place)}) for s in successors)
                    expanded += 1
                    nodes += 1
                    if expanded >= self.max_nodes:
                        break
                if found is None:
                    partial, _, _ = simulate(self.domain, done_steps + current, init, self.feasibility)
                    failure = _shift(last_failure, len(done_steps))
                    return SearchResult(tuple(done_steps + current), tuple(partial), failure, key, nodes, state,
                                        tuple(done_steps + last_candidate))
                current = found
            ground, state, _ = simulate(self.domain, current, state, self.feasibility)
            plan.extend(ground)
            done_steps.extend(current)
        return SearchResult(tuple(done_steps), tuple(plan), None, None, nodes, state)

    def _update_queue(self, failure: StepFailure, connecting: list[Step], used: frozenset,
                      place: frozenset[Atom]) -> list[Step]:
        candidates = [s for s in connecting if (s, place) not in used]
        candidates += [s for s in self.relevant(failure) if (s, place) not in used and s not in candidates]
        return candidates


def _connecting_before(subtask: list[Step]) -> dict[Step, tuple[Step, ...]]:
    """Each key action of ``subtask`` -> the connecting steps the skeleton lists between the key
    action before it and it."""
    out, pending = {}, []
    for step in subtask:
        if step.name in KEY_ACTIONS:
            out.setdefault(step, tuple(pending))
            pending = []
        else:
            pending.append(step)
    return out


def _unifies(template: Atom, atom: Atom) -> bool:
    """Whether ``template`` (variables start with '?') can equal ``atom`` (which may hold variables too)."""
    if template[0] != atom[0] or len(template) != len(atom):
        return False
    return all(t == a or t.startswith("?") or a.startswith("?") for t, a in zip(template[1:], atom[1:]))


def _shift(failure: StepFailure, offset: int) -> StepFailure:
    return StepFailure(failure.index + offset, failure.step, failure.unmet, failure.state, failure.reason)
