"""Clauses -> requests: what each clause asks of the robot, with its names resolved.

A clause's frame is chosen from its verb's classes (``lexicon.VERBS``) and its phrases:

* ``make``/``turn`` with a colour, or a wish for coloured liquid: **make** that colour in a container;
* ``mix`` the listed liquids or containers in a container: **pour** each into it;
* ``fill`` a container **with** a liquid or a container: **pour** (or **make** a colour no one holds);
* ``pour``/``empty``/``add`` a container or liquid (or ``from`` one) into a container: **pour**;
* ``arrange``/``line up``/``stock``, or a place verb with several objects or ``in a row``: a **row** on a
  location (each placed in front of the previous one; the goal holds the order only when a row was asked);
* a place verb (or a wish, or "X should be on Y") ``on``/``in``/``to`` a location: **place**; ``in front
  of`` an object: **front**; ``between`` two: **between**; ``back`` alone: **back** (where it was picked);
* a pick verb without a destination: **pick**.

Of two location phrases the first says where the objects are and the last where they go;
``from``/``off``/``out of`` always say where they are. "It" is the last single object named,
"them" the last several.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from delta_bt.planning.language.lexicon import ROWS, VERBS
from delta_bt.planning.language.resolve import Names, said
from delta_bt.planning.language.syntax import Clause, Item, LanguageError, Phrase, Prep

SOURCE = frozenset({"from", "off", "out_of"})
DEST = frozenset({"on", "onto", "in", "into", "inside", "at", "to", "back_on", "back_to", "over", "within",
                  "toward", "towards"})
#: spatial relations the domain cannot express, with what to say instead
UNSUPPORTED = {"behind": "in front of", "next_to": "in front of or between", "near": "in front of or between",
               "by": "in front of or between", "under": "on", "below": "on", "beneath": "on", "above": "on"}
_CHAINING = frozenset({"arrange", "line_up", "line", "lineup", "order", "organize", "organise"})


@dataclass(frozen=True)
class Request:
    """One thing asked, names resolved: ``pick`` (o), ``place`` (o, location), ``front`` (o, ref),
    ``between`` (o, a, b), ``back`` (o), ``pour`` (source, target), ``make`` (target; ``colour``) or
    ``row`` (objects...; ``target`` location, ``chained`` when the order is part of the goal)."""

    kind: str
    args: tuple[str, ...]
    colour: str = ""
    target: str = ""
    chained: bool = False


@dataclass
class _Discourse:
    """The objects named so far, in order, and those named by the clause being read."""

    mentioned: list[str] = field(default_factory=list)
    many: list[str] = field(default_factory=list)
    clause: list[str] = field(default_factory=list)

    def mention(self, names: list[str]) -> None:
        self.mentioned += names
        self.clause += names
        if len(names) > 1:
            self.many = list(names)

    def it(self, reflexive: bool) -> str | None:
        """"it": the last object named before this clause's own; "itself": this clause's last."""
        if reflexive:
            return self.clause[-1] if self.clause else None
        return next((n for n in reversed(self.mentioned) if n not in self.clause), None)

    @property
    def last(self) -> str | None:
        return self.mentioned[-1] if self.mentioned else None


class Interpreter:
    """Interprets the clauses of one instruction in one planning context."""

    def __init__(self, names: Names) -> None:
        self.names = names
        self.discourse = _Discourse()
        self.poured_into: str | None = None  # the last container poured or mixed into

    def requests(self, clauses: tuple[Clause, ...]) -> list[Request]:
        out: list[Request] = []
        previous: Clause | None = None
        for clause in clauses:
            if clause.kind == "gap":  # the verb (and, when it says none, the phrases) of the clause before
                if previous is None:
                    raise LanguageError(f"'{clause.theme.text}' has no verb: say what to do with it")
                clause = replace(previous, theme=clause.theme, particles=clause.particles or previous.particles,
                                 preps=clause.preps or previous.preps)
            out += self._clause(clause)
            previous = clause
        return out

    # -- phrases -------------------------------------------------------------------------------
    def _objects(self, phrase: Phrase, scope: str | None = None, away_from: str | None = None) -> list[str]:
        """The objects ``phrase`` names (a list, a plural or one)."""
        if phrase.pronoun is not None:
            if phrase.pronoun in ("it", "itself"):
                meant = self.discourse.it(phrase.pronoun == "itself")
                if meant is None:
                    raise LanguageError(f"'{phrase.pronoun}' does not refer to an object named before it")
                self.discourse.clause.append(meant)
                return [meant]
            if not self.discourse.many:
                raise LanguageError(f"'{phrase.pronoun}' does not refer to objects named before it")
            return list(self.discourse.many)
        if len(phrase.items) == 1 and self.names.is_plural(phrase.items[0]):
            found = self.names.many(phrase.items[0], scope, away_from)
        else:
            claims = self._claims(phrase.items, scope)
            found = [self.names.one(item, scope, frozenset(c for j, c in enumerate(claims) if j != i and c),
                                    self.discourse.last) for i, item in enumerate(phrase.items)]
        if len(set(found)) < len(found):
            raise LanguageError(f"'{phrase.text}' names {found[0]} more than once")
        self.discourse.mention(found)
        return found

    def _claims(self, items: tuple[Item, ...], scope: str | None) -> list[str | None]:
        """The object each item of a list names on its own (None where it is ambiguous): in a list
        with "cola bottle 2", "the cola bottle" is the other cola bottle."""
        out: list[str | None] = []
        for item in items:
            try:
                out.append(self.names.one(item, scope))
            except LanguageError:
                out.append(None)
        return out

    def _object(self, phrase: Phrase, scope: str | None = None) -> str:
        found = self._objects(phrase, scope)
        if len(found) != 1:
            raise LanguageError(f"'{phrase.text}' names {len(found)} objects ({', '.join(found)}); the robot has "
                                "one hand: name one of them, or say where to put them all")
        return found[0]

    def _location(self, phrase: Phrase) -> str | None:
        if phrase.pronoun is not None or len(phrase.items) != 1:
            return None
        return self.names.location(phrase.items[0])

    def _colour(self, phrase: Phrase) -> str | None:
        """The colour a liquid phrase names ("green liquid", "purple"); None when it names a thing;
        an unknown colour word before "liquid" is refused."""
        if phrase.pronoun is not None or len(phrase.items) != 1:
            return None
        item = phrase.items[0]
        if self.names.is_liquid(item):
            return self.names.colour_words(item)[-1] if self.names.colour_words(item) else None
        words = [w for w in item.words if w not in ("liquid",)]
        if "liquid" in item.words and len(words) == 1:
            raise LanguageError(f"unknown colour '{words[0]}'; known: {', '.join(sorted(self.names.colors))}")
        return None

    def _generic(self, phrase: Phrase) -> bool:
        """Whether ``phrase`` says "the liquid" without saying whose ("pour the liquid from the cup")."""
        return (phrase.pronoun is None and len(phrase.items) == 1 and self.names.is_liquid(phrase.items[0])
                and not self.names.colour_words(phrase.items[0]))

    def _holder(self, phrase: Phrase) -> list[str] | None:
        """The containers a liquid phrase means ("the blue" -> the one holding blue), or None."""
        colour = self._colour(phrase)
        if colour is None:
            return None
        holders = [n for n in self.names.items if self.names.liquid.get(n) == colour]
        return holders[:1] if holders else None

    # -- clauses -------------------------------------------------------------------------------
    def _clause(self, clause: Clause) -> list[Request]:
        self.discourse.clause = []
        for prep in clause.preps:
            if prep.word in UNSUPPORTED:
                raise LanguageError(f"the robot cannot place things '{said(prep.word)}' others: it places an object "
                                    f"on a location, in front of an object or between two; try "
                                    f"'{UNSUPPORTED[prep.word]}'")
        if clause.kind == "state_np":
            return self._make(clause.theme, clause.complement)
        kinds = VERBS[clause.verb] if clause.kind == "command" else frozenset({"place", "make"})
        dests = [p for p in clause.preps if p.word in DEST]
        sources = [p for p in clause.preps if p.word in SOURCE]
        theme = clause.theme
        if "make" in kinds and theme is not None and (self._colour(theme) or self._ends_in_colour(theme)):
            return self._make_in(theme, dests)
        if "mix" in kinds or ("pour" in kinds and self._pouring(theme, dests, kinds)):
            return self._pours(theme, dests, sources, clause)
        if "fill" in kinds:
            return self._fill(theme, clause.preps)
        if theme is None:
            raise LanguageError(f"'{said(clause.verb or '')}' what? say which object, e.g. "
                                f"'{said(clause.verb or 'put')} the {said(self.names.items[0])}'")
        rows = any(p.word in ROWS for p in clause.preps)
        if "arrange" in kinds or ("place" in kinds and (rows or self._several(theme))):
            return self._row(clause, theme, dests, sources, rows or (clause.verb in _CHAINING))
        if "place" in kinds:
            placed = self._place(clause, theme, dests, sources)
            if placed is not None:
                return placed
        if "pick" in kinds:
            scope = self._scope(sources, dests[:1])
            return [Request("pick", (self._object(theme, scope),))]
        raise LanguageError(f"say where to {said(clause.verb or 'put')} the {theme.text}: on a location "
                            f"({', '.join(self.names.locations)}), in front of an object or between two")

    def _several(self, theme: Phrase) -> bool:
        return theme.pronoun in ("them", "they") or len(theme.items) > 1 or (
            len(theme.items) == 1 and theme.pronoun is None and self.names.is_plural(theme.items[0]))

    def _ends_in_colour(self, theme: Phrase) -> bool:
        return (theme.pronoun is None and len(theme.items) == 1 and len(theme.items[0].words) > 1
                and theme.items[0].words[-1] in self.names.colors)

    def _scope(self, sources: list[Prep], extra: list[Prep] = ()) -> str | None:
        """Where the objects are said to be: a ``from`` phrase, or a location phrase in ``extra``."""
        for prep in [*sources, *extra]:
            where = self._location(prep.phrase)
            if where is None and prep in sources:
                raise LanguageError(f"no location matches '{prep.phrase.text}'; locations: "
                                    f"{', '.join(self.names.locations)}")
            if where is not None:
                return where
        return None

    def _make_in(self, theme: Phrase, dests: list[Prep]) -> list[Request]:
        colour = self._colour(theme)
        if colour is None:  # "make the cylinder green"
            item = theme.items[0]
            colour = item.words[-1]
            return [Request("make", (self._object(Phrase((Item(item.determiners, item.words[:-1]),))),), colour)]
        if not dests and self.poured_into is None:
            raise LanguageError(f"say where to make the {colour} liquid, e.g. 'in the "
                                f"{said(sorted(self.names.containers)[0])}'")
        target = self._object(dests[-1].phrase) if dests else self.poured_into  # "mix ... to make purple"
        self.poured_into = target
        return [Request("make", (target,), colour)]

    def _make(self, theme: Phrase, complement: Phrase) -> list[Request]:
        colour = self._colour(complement)
        if colour is None:
            raise LanguageError(f"'{complement.text}' is not a colour; known: {', '.join(sorted(self.names.colors))}")
        return [Request("make", (self._object(theme),), colour)]

    def _pouring(self, theme: Phrase | None, dests: list[Prep], kinds: frozenset[str]) -> bool:
        """A pour verb pours into a container; "transfer X to the shelf" places."""
        if "place" not in kinds:
            return True
        return bool(dests) and self._location(dests[-1].phrase) is None

    def _pours(self, theme: Phrase | None, dests: list[Prep], sources: list[Prep], clause: Clause) -> list[Request]:
        verb = clause.verb
        if not dests and not ("in" in clause.particles and self.poured_into):  # "pour the flask in too"
            raise LanguageError(f"say where to {said(verb or 'pour')} it, e.g. 'into the "
                                f"{said(sorted(self.names.containers)[-1])}'")
        if theme is not None and not self._generic(theme):
            givers = self._holder(theme) if self._colour(theme) else self._objects(theme)
            if givers is None:
                raise LanguageError(f"no container in the scene holds {self._colour(theme)} liquid; "
                                    f"containers: {', '.join(sorted(self.names.containers))}")
        elif sources:
            givers = self._objects(sources[0].phrase)
        else:
            raise LanguageError(f"say what to {said(verb or 'pour')}, e.g. 'pour the red cup into the mug'")
        target = self._object(dests[-1].phrase) if dests else self.poured_into
        self.poured_into = target
        if target in givers:
            raise LanguageError(f"the {said(target)} cannot be poured into itself")
        return [Request("pour", (g, target)) for g in givers]

    def _fill(self, theme: Phrase | None, preps: tuple[Prep, ...]) -> list[Request]:
        given = next((p.phrase for p in preps if p.word == "with"), None)
        if theme is None or given is None:
            raise LanguageError("say what to fill and with what, e.g. 'fill the mug with the red cup'")
        target = self._object(theme)
        self.poured_into = target
        colour = self._colour(given)
        if colour is not None and not self._holder(given):
            return [Request("make", (target,), colour)]
        givers = self._holder(given) or self._objects(given)
        if target in givers:
            raise LanguageError(f"the {said(target)} cannot be poured into itself")
        return [Request("pour", (g, target)) for g in givers]

    def _place(self, clause: Clause, theme: Phrase, dests: list[Prep], sources: list[Prep]) -> list[Request] | None:
        front = next((p for p in clause.preps if p.word == "in_front_of"), None)
        between = next((p for p in clause.preps if p.word == "between"), None)
        scope = self._scope(sources, dests[:-1] if (front or between) is None else dests)
        if between is not None:
            obj = self._object(theme, scope)
            pair = self._objects(between.phrase)
            if len(pair) != 2:
                raise LanguageError(f"'between' needs two objects, e.g. 'between the {said(self.names.items[0])} "
                                    f"and the {said(self.names.items[-1])}'")
            return [Request("between", (obj, *pair))]
        if front is not None:
            obj = self._object(theme, scope)
            return [Request("front", (obj, self._object(front.phrase)))]
        if dests:
            where = self._location(dests[-1].phrase)
            obj = self._object(theme, scope)
            if where is None:
                phrase = dests[-1].phrase
                if phrase.pronoun is not None or any(self.names.matches(i) for i in phrase.items):
                    raise LanguageError(f"the robot cannot put the {said(obj)} on or in the {phrase.text}: it places "
                                        f"objects on a location ({', '.join(self.names.locations)}), in front of "
                                        "an object or between two")
                raise LanguageError(f"no location matches '{phrase.text}'; locations: "
                                    f"{', '.join(self.names.locations)}")
            return [Request("place", (obj, where))]
        if "back" in clause.particles:
            return [Request("back", (self._object(theme, scope),))]
        return None

    def _row(self, clause: Clause, theme: Phrase, dests: list[Prep], sources: list[Prep], chained: bool):
        if clause.verb in ("stock", "restock") and self._location(theme) is not None:  # "stock the shelf with X"
            given = next((p.phrase for p in clause.preps if p.word == "with"), None)
            if given is None:
                raise LanguageError(f"say what to stock the {theme.text} with, e.g. 'with the bottles'")
            target, theme = self._location(theme), given
        elif dests and self._location(dests[-1].phrase) is not None:
            target = self._location(dests[-1].phrase)
            dests = dests[:-1]
        else:
            raise LanguageError(f"say where to put the {theme.text}: on a location "
                                f"({', '.join(self.names.locations)})")
        scope = self._scope(sources, dests)
        objects = self._objects(theme, scope, away_from=target)
        return [Request("row", tuple(objects), target=target, chained=chained)]
