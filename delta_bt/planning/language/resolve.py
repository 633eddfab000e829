"""Noun phrases -> the scene's objects and locations.

An item's content words must all be found among an object's words: its name, type and category,
the colour of the liquid it holds (``the blue beaker``, ``the yellow one``), ``liquid`` or
``empty``, and its material (transparent objects are ``glass``, ``clear``, ``transparent``;
opaque ones ``opaque``, ``plastic``). A location's words are its name and its surface's. When
several objects fit, an ordinal picks among them in the order of their numbered names
(``the second cola bottle`` is ``cola_bottle_2``), ``other`` the one not just mentioned, and in a
list each item names a different object; otherwise the phrase is ambiguous and the error lists
the candidates and a way to name one.
"""

from __future__ import annotations

import re

from delta_bt.planning.backends.base import PlanningContext
from delta_bt.planning.language.lexicon import COUNTS, ORDINALS, QUANTIFIERS
from delta_bt.planning.language.syntax import Item, LanguageError
from delta_bt.planning.mesh_select import tokens

_MATERIAL = {"transparent": ("glass", "clear", "transparent"), "opaque": ("opaque", "plastic")}
#: words that say nothing about which object: "the blue one", "that thing"
_EMPTY_WORDS = frozenset({"one", "thing", "object", "item", "stuff"})


def _natural(name: str) -> tuple[str, int]:
    """Sort key of numbered names: ``cola_bottle`` before ``cola_bottle_2`` before ``cola_bottle_10``."""
    m = re.fullmatch(r"(.*?)_?(\d+)", name)
    return (m.group(1), int(m.group(2))) if m else (name, 1)


#: how close (RGB distance, 0-1 per channel) an opaque object's colour must be to a named colour to
#: be called by it: the juice bottle (0.95, 0.55, 0.10) is "orange" (0.07 away); the cola bottle
#: (0.55, 0.08, 0.05) is 0.23 from brown and gets no colour word.
BODY_COLOUR_DISTANCE = 0.15


def body_colour(rgba, named: dict) -> str:
    """The named colour of ``named`` (name -> RGB) closest to ``rgba`` within
    ``BODY_COLOUR_DISTANCE``, or '' (``clear`` is a liquid's, never a body's)."""
    best = min(((sum((a - b) ** 2 for a, b in zip(rgba[:3], rgb)) ** 0.5, n) for n, rgb in named.items()
                if n != "clear"), default=(1.0, ""))
    return best[1] if best[0] <= BODY_COLOUR_DISTANCE else ""


def said(name: str) -> str:
    """How a person says a scene name: ``cola_bottle_2`` -> ``cola bottle 2``."""
    return name.replace("_", " ")


class Names:
    """The objects and locations of one planning context, and how phrases name them."""

    def __init__(self, context: PlanningContext) -> None:
        scene, problem = context.scene, context.problem
        self.colors = frozenset(scene.colors.colors)
        self.items = tuple(problem.items)
        self.locations = tuple(n for n in problem.locations if n in scene.locations)
        self.containers = frozenset(a[1] for a in problem.init if a[0] == "container")
        self.liquid: dict[str, str] = {}
        self.words: dict[str, frozenset[str]] = {}
        self.types = {name: scene.objects[name].type for name in self.items}
        for name in self.items:
            obj = scene.objects[name]
            color = obj.liquid.color(scene.colors)
            self.liquid[name] = color
            spec = obj.model.spec
            extra = [obj.type, spec.category, *_MATERIAL.get(spec.material, ()),
                     *([body_colour(spec.color, scene.colors.colors)] if spec.material == "opaque" else [])]
            if name in self.containers:
                extra += [color, "liquid"] if color else ["empty"]
            self.words[name] = tokens(name) | frozenset(t for w in extra for t in tokens(w))
        fixtures = {n: loc.fixture.split("/")[0] for n, loc in scene.locations.items()}
        self.place_words = {loc: tokens(loc) | tokens(fixtures.get(loc, "")) for loc in self.locations}
        # where each object stood when the instruction was given, and where it stands now
        self.at: dict[str, set[str]] = {n: {scene.objects[n].location} for n in self.items}
        for atom in problem.init:
            if atom[0] == "at" and atom[1] in self.at:
                self.at[atom[1]].add(atom[2])

    # -- words ---------------------------------------------------------------------------------
    @staticmethod
    def content(item: Item) -> frozenset[str]:
        return tokens(" ".join(item.words)) - _EMPTY_WORDS

    def is_plural(self, item: Item) -> bool:
        """Whether ``item`` names several objects: a quantifier, a count, or a plural noun."""
        if any(d in QUANTIFIERS or d in COUNTS for d in item.determiners):
            return True
        last = next((w for w in reversed(item.words) if not w.isdigit()), "")
        return bool(last) and tokens(last) != frozenset({last}) and last not in self.colors

    def colour_words(self, item: Item) -> tuple[str, ...]:
        return tuple(w for w in item.words if w in self.colors)

    def is_liquid(self, item: Item) -> bool:
        """Whether ``item`` describes a liquid rather than a thing ("the blue", "green liquid")."""
        rest = self.content(item) - self.colors - {"liquid", "water", "solution", "mixture", "content"}
        return not rest and bool(self.content(item))

    # -- objects -------------------------------------------------------------------------------
    def matches(self, item: Item) -> list[str]:
        """Every object whose words hold all of ``item``'s content words, in the scene's order."""
        wanted = self.content(item)
        return [n for n in self.items if wanted and wanted <= self.words[n]]

    def location(self, item: Item) -> str | None:
        """The location ``item`` names (by its own name's words, else also by its fixture's), or None."""
        wanted = self.content(item)
        for words in ({loc: tokens(loc) for loc in self.locations}, self.place_words):
            found = [loc for loc in self.locations if wanted and wanted <= words[loc]]
            if found:
                return found[0] if len(found) == 1 else None
        return None

    def one(self, item: Item, scope: str | None = None, exclude: frozenset[str] = frozenset(),
            previous: str | None = None) -> str:
        """The one object ``item`` names (at location ``scope`` when given)."""
        found = self._found(item, scope)
        if len(found) > 1 and exclude and [n for n in found if n not in exclude]:
            found = [n for n in found if n not in exclude]
        ordinal = next((d for d in item.determiners if d in ORDINALS), None)
        if ordinal is not None and ordinal != "other" and not -len(found) <= ORDINALS[ordinal] < len(found):
            raise LanguageError(f"there is no {ordinal} '{item.text}': only {len(found)} ({', '.join(found)})")
        if len(found) > 1 and ordinal is not None:
            ordered = sorted(found, key=_natural)
            if ordinal == "other":
                rest = [n for n in ordered if n != previous]
                if previous in found and len(rest) == 1:
                    return rest[0]
            else:
                return ordered[ORDINALS[ordinal]]
        if len(found) > 1:
            raise self._ambiguous(item, found)
        return found[0]

    def many(self, item: Item, scope: str | None = None, away_from: str | None = None) -> list[str]:
        """All the objects a plural ``item`` names: at ``scope`` when given, else those not
        already at ``away_from``."""
        found = self._found(item, scope)
        if scope is None and away_from is not None:
            found = [n for n in found if away_from not in self.at[n] or len(self.at[n]) > 1]
            if not found:
                raise LanguageError(f"the {item.text} are all at the {said(away_from)} already")
        count = next((COUNTS[d] for d in item.determiners if d in COUNTS), 2 if "both" in item.determiners else None)
        if count is not None and count != len(found):
            raise LanguageError(f"'{' '.join((*item.determiners, *item.words))}' names {count}, but "
                                f"{len(found)} fit: {', '.join(found)}")
        return found

    def _found(self, item: Item, scope: str | None) -> list[str]:
        """The objects ``item`` describes, at ``scope`` when given; none is an error."""
        found = self.matches(item)
        if not found:
            raise self._unknown(item)
        here = found if scope is None else [n for n in found if scope in self.at[n]]
        if not here:
            where = ", ".join(f"{said(n)} at {said(sorted(self.at[n])[0])}" for n in found)
            raise LanguageError(f"no '{item.text}' is at the {said(scope)}: {where}")
        return here

    def _unknown(self, item: Item) -> LanguageError:
        if self.location(item) is not None:
            return LanguageError(f"'{item.text}' is a location, not an object the robot can move; objects: "
                                 f"{', '.join(self.items)}")
        return LanguageError(f"no object in the scene matches '{item.text}'; objects: {', '.join(self.items)}")

    def _ambiguous(self, item: Item, found: list[str]) -> LanguageError:
        examples = [f"the {said(n)}" for n in sorted(found) if self._names_one(said(n)) == n][:1]
        if len({self.types[n] for n in found}) == 1:  # alike but for their names: an ordinal tells them apart
            examples.insert(0, f"the first {item.text}")
        hint = f"; name one of them (e.g. {' or '.join(repr(e) for e in examples)})" if examples else ""
        return LanguageError(f"'{item.text}' is ambiguous: it could be {', '.join(sorted(found))}{hint}")

    def _names_one(self, text: str) -> str | None:
        found = self.matches(Item((), tuple(text.split())))
        return found[0] if len(found) == 1 else None
