"""The PDDL domain (``domains/delta.pddl``), parsed with the ``pddl`` library into action schemas.

Conventions the planner relies on (see ``domains/README.md``): STRIPS with typing; parameters
whose names start with ``?cur-`` are bound from the current state (the first state atom that
matches a precondition mentioning them), the others are given by the planner in order.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from pddl import parse_domain
from pddl.logic.base import And, Not
from pddl.logic.predicates import Predicate

from delta_bt import config
from delta_bt.errors import DomainError
from delta_bt.types import GroundAction

Atom = tuple[str, ...]


#: Goal conditions on the world that the domain does not model, with their argument types: the
#: colour a container's liquid shows, by the mixing rules of ``config/liquids.yaml``. They travel
#: with an instruction's goal (the tree file's ``goal``) and are judged after a run; a plan is
#: checked against the rest of the goal (for a colour, the pours that make it), and the PDDL
#: problem leaves them out.
RESULT_PREDICATES: dict[str, tuple[str, ...]] = {"liquid-color": ("item", "color")}


def planning_goal(goal) -> frozenset:
    """The atoms of ``goal`` a plan can be checked against (all but :data:`RESULT_PREDICATES`')."""
    return frozenset(a for a in goal if a[0] not in RESULT_PREDICATES)


def atom_text(atom: Atom) -> str:
    """An atom as PDDL text: ``(at beaker coaster)``."""
    return "(" + " ".join(atom) + ")"

DEFAULT_DOMAIN = config.CONFIG_ROOT.parent / "domains" / "delta.pddl"
#: Prefix of parameters bound from the state rather than given.
BOUND_PREFIX = "?cur-"
#: The paper's spelling of each primitive action.
PAPER_NAMES = {"lookforat": "LookForAt", "lookfor": "LookFor", "pick": "Pick", "pour": "Pour",
               "placeback": "PlaceBack", "place": "Place", "placebetween": "PlaceBetween",
               "placeinfront": "PlaceInFront", "face": "Face", "initpose": "InitPose"}
#: Object-manipulation (key) actions; every other action is a connecting action.
KEY_ACTIONS = frozenset({"pick", "pour", "placeback", "place", "placebetween", "placeinfront"})
#: Placement actions: a subtask ends at each (the hand is free afterwards).
PLACEMENT_ACTIONS = frozenset({"placeback", "place", "placebetween", "placeinfront"})


@dataclass(frozen=True)
class ActionSchema:
    """A STRIPS action: typed parameters, preconditions, add and delete lists of atom templates."""

    name: str
    parameters: tuple[tuple[str, str], ...]
    precondition: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]

    @property
    def paper_name(self) -> str:
        """The paper's spelling (``PlaceInFront``)."""
        return PAPER_NAMES.get(self.name, self.name)

    @cached_property
    def given(self) -> tuple[tuple[str, str], ...]:
        """The parameters the planner supplies, in order."""
        return tuple(p for p in self.parameters if not p[0].startswith(BOUND_PREFIX))

    @property
    def signature(self) -> str:
        """``PlaceInFront(o: item, r: item)``."""
        return f"{self.paper_name}({', '.join(f'{n[1:]}: {t}' for n, t in self.given)})"

    @property
    def is_key(self) -> bool:
        """Whether this is an object-manipulation (key) action."""
        return self.name in KEY_ACTIONS

    def bind(self, given: tuple[str, ...], state: frozenset[Atom]) -> tuple[dict[str, str], list[Atom]]:
        """Bind the given arguments and the ``?cur-`` parameters from ``state``.

        Returns:
            The binding, and the precondition templates whose state-bound parameters found no
            matching atom (with the unbound variables left as ``?name``).
        """
        binding = {name: value for (name, _), value in zip(self.given, given)}
        missing: list[Atom] = []
        for template in self.precondition:
            free = {t for t in template[1:] if t.startswith(BOUND_PREFIX) and t not in binding}
            if not free:
                continue
            candidates = sorted(a for a in state if _matches(template, a, binding, free))
            if candidates:
                binding.update({t: v for t, v in zip(template[1:], candidates[0][1:]) if t in free})
            else:
                missing.append(substitute(template, binding))
        return binding, missing

    def ground(self, binding: dict[str, str]) -> GroundAction:
        """The ground action for a complete binding."""
        return GroundAction(self.name, tuple(binding[p] for p, _ in self.parameters))


def _matches(template: Atom, atom: Atom, binding: dict[str, str], free: set[str]) -> bool:
    if atom[0] != template[0] or len(atom) != len(template):
        return False
    for term, value in zip(template[1:], atom[1:]):
        if term in free:
            continue
        if binding.get(term, term) != value:
            return False
    return True


def substitute(template: Atom, binding: dict[str, str]) -> Atom:
    """``template`` with bound variables replaced by their values."""
    return (template[0], *(binding.get(t, t) for t in template[1:]))


@dataclass(frozen=True)
class Domain:
    """A parsed domain: its types, predicates (name -> parameter types) and action schemas."""

    name: str
    source: str
    types: tuple[str, ...]
    predicates: dict[str, tuple[str, ...]]
    actions: dict[str, ActionSchema]
    text: str

    def action(self, name: str) -> ActionSchema | None:
        """The schema called ``name``, matched case-insensitively and ignoring ``_`` and ``-``."""
        key = name.lower().replace("_", "").replace("-", "")
        return self.actions.get(key)


def _atoms(formula: object, where: str) -> tuple[list[Atom], list[Atom]]:
    """Positive and negative atoms of a conjunction of literals."""
    parts = list(formula.operands) if isinstance(formula, And) else ([] if formula is None else [formula])
    positive, negative = [], []
    for part in parts:
        if isinstance(part, Not) and isinstance(part.argument, Predicate):
            negative.append((str(part.argument.name), *(str(t) for t in part.argument.terms)))
        elif isinstance(part, Predicate):
            positive.append((str(part.name), *(str(t) for t in part.terms)))
        else:
            raise DomainError(f"{where}: only conjunctions of literals are supported (STRIPS), got '{part}'")
    return positive, negative


def load_domain(path: str | Path = DEFAULT_DOMAIN) -> Domain:
    """Parse a PDDL domain file into schemas; errors name the file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DomainError(f"{path}: cannot read the domain: {exc.strerror or exc}") from None
    try:
        parsed = parse_domain(path)
    except Exception as exc:  # the pddl library raises several parser error types
        raise DomainError(f"{path}: invalid PDDL domain: {str(exc).strip()}") from None
    actions = {}
    for action in parsed.actions:
        where = f"{path}: action '{action.name}'"
        pre, negative_pre = _atoms(action.precondition, where)
        if negative_pre:
            raise DomainError(f"{where}: negative preconditions are not supported (STRIPS)")
        add, delete = _atoms(action.effect, where)
        params = tuple((str(p), next(iter(p.type_tags), "object")) for p in action.parameters)
        actions[str(action.name)] = ActionSchema(str(action.name), params, tuple(pre), tuple(add), tuple(delete))
    predicates = {str(p.name): tuple(next(iter(t.type_tags), "object") for t in p.terms) for p in parsed.predicates}
    return Domain(str(parsed.name), str(path), tuple(sorted(parsed.types)), predicates, actions, text)
