"""Instruction text -> clauses: the grammar (``grammar.lark``, LALR(1) over the lexicon's word
classes) and the frames its parse tree is turned into."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import lark
from lark.lexer import Lexer

from delta_bt.errors import PlanningError
from delta_bt.planning.language.lexicon import HEADLINE_VERBS, tokens


class LanguageError(PlanningError):
    """An instruction the offline front end cannot read, or whose words match nothing."""


@dataclass(frozen=True)
class Item:
    """One thing a noun phrase names: its determiners (``the``, ``all``, ``second``) and its
    content words (``cola``, ``bottle``, ``2``)."""

    determiners: tuple[str, ...]
    words: tuple[str, ...]

    @property
    def text(self) -> str:
        return " ".join(self.words)


@dataclass(frozen=True)
class Phrase:
    """A noun phrase: a pronoun, or one or more items ("the cola bottle, juice bottle and ...")."""

    items: tuple[Item, ...] = ()
    pronoun: str | None = None

    @property
    def text(self) -> str:
        return self.pronoun or ", ".join(i.text for i in self.items)


@dataclass(frozen=True)
class Prep:
    """A prepositional phrase (``on`` + the coaster), or a row modifier (``in_a_row``, no phrase)."""

    word: str
    phrase: Phrase | None = None


@dataclass(frozen=True)
class Clause:
    """One request: ``command`` (a verb with its phrases), ``wish`` ("I want X on Y"), ``state``
    ("X should be on Y"), ``state_np`` ("the cylinder should be green") or ``gap`` (a clause that
    shares the verb before it: "... and the cup in front of it")."""

    kind: str
    verb: str | None = None
    theme: Phrase | None = None
    particles: tuple[str, ...] = ()
    preps: tuple[Prep, ...] = ()
    complement: Phrase | None = None


class _Tokens(Lexer):
    """Hands the lexicon's tokens to the parser (the grammar declares its terminals)."""

    def __init__(self, conf: object) -> None:  # lark passes its lexer configuration
        pass

    def lex(self, data: list[lark.Token]):
        yield from data


class _Frames(lark.Transformer):
    def start(self, clauses):
        return tuple(clauses)

    def item(self, children):
        dets = tuple(str(c) for c in children if c.type == "DET")
        return Item(dets, tuple(str(c) for c in children if c.type != "DET"))

    def np(self, items):
        return Phrase(tuple(items))

    def pronoun(self, children):
        return Phrase(pronoun=str(children[0]))

    def prep(self, children):
        return Prep(str(children[0]), children[1])

    def row(self, children):
        return Prep(str(children[0]))

    def command(self, children):
        verb = str(children[0])
        theme = next((c for c in children[1:] if isinstance(c, Phrase)), None)
        particles = tuple(str(c) for c in children if isinstance(c, lark.Token) and c.type == "PARTICLE")
        return Clause("command", verb, theme, particles, tuple(c for c in children if isinstance(c, Prep)))

    def wish(self, children):
        theme = next(c for c in children if isinstance(c, Phrase))
        return Clause("wish", None, theme, (), tuple(c for c in children if isinstance(c, Prep)))

    def state(self, children):
        return Clause("state", None, children[0], (), tuple(c for c in children if isinstance(c, Prep)))

    def gap(self, children):
        particles = tuple(str(c) for c in children if isinstance(c, lark.Token) and c.type == "PARTICLE")
        return Clause("gap", None, children[0], particles, tuple(c for c in children if isinstance(c, Prep)))

    def state_np(self, children):
        return Clause("state_np", None, children[0], (), (), children[2])


@cache
def _parser() -> lark.Lark:
    grammar = (Path(__file__).with_name("grammar.lark")).read_text(encoding="utf-8")
    return lark.Lark(grammar, parser="lalr", lexer=_Tokens, transformer=_Frames())


def parse(text: str) -> tuple[Clause, ...]:
    """The clauses of instruction ``text``.

    Raises:
        LanguageError: when the words do not form a request the grammar knows, naming the word
            where reading stopped.
    """
    toks = tokens(text)
    if not toks:
        raise LanguageError(f"the rules planner found no request in '{text}': say what the robot should do, "
                            "e.g. 'Put the beaker on the coaster.'")
    try:
        return _parser().parse(toks)
    except lark.exceptions.UnexpectedToken as exc:
        raise LanguageError(_explain(text, toks, exc.token)) from None


def _explain(text: str, toks: list[lark.Token], token: lark.Token) -> str:
    said = f"the rules planner does not understand '{text}'"
    if token.type == "$END":
        return f"{said}: it stops after '{toks[-1]}', before saying where or what"
    at = token.column - 1
    start = max((i + 1 for i in range(at) if toks[i].type == "_SEP"), default=0)
    first = toks[start] if start < len(toks) else token
    if first.type == "WORD":
        return (f"{said}: '{first}' is not a verb it knows; it knows {', '.join(HEADLINE_VERBS)} and their synonyms "
                "(e.g. 'Put the beaker on the coaster.')")
    return f"{said}: it did not expect '{str(token).replace('_', ' ')}' (word {at + 1})"
