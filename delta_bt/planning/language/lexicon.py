"""The language front end's lexicon: the word classes the grammar reads, and each verb's class.

A verb's class says which frame it can start (``semantics.py``): ``pick`` (pick up, grab),
``place`` (put, move, set, bring), ``pour`` (pour, empty, add), ``fill``, ``mix``, ``make``
(make, turn), ``arrange`` (arrange, line up, stock). A word may belong to several verb classes
("take the beaker" picks, "take the beaker to the coaster" places); the phrases that follow it
decide.
"""

from __future__ import annotations

from lark import Token

from delta_bt.planning.language.normalise import normalise

#: verb -> the frames it can start.
VERBS: dict[str, frozenset[str]] = {
    **{v: frozenset({"pick"}) for v in ("pick_up", "pick", "grab", "grasp", "lift", "hold", "collect")},
    **{v: frozenset({"pick", "place"}) for v in ("take", "get", "remove", "retrieve", "fetch", "bring", "carry")},
    **{v: frozenset({"place"}) for v in ("put", "place", "move", "set", "relocate", "drop",
                                         "return", "stand", "shift", "position", "leave", "deliver", "lay")},
    "transfer": frozenset({"place", "pour"}),
    **{v: frozenset({"pour"}) for v in ("pour", "empty", "tip", "decant", "add", "dump", "tilt")},
    "fill": frozenset({"fill"}),
    **{v: frozenset({"mix"}) for v in ("mix", "combine", "blend")},
    **{v: frozenset({"make"}) for v in ("make", "create", "produce", "prepare", "turn", "colour", "color")},
    **{v: frozenset({"arrange"}) for v in ("arrange", "line_up", "organize", "organise", "order", "stock",
                                           "restock", "sort", "line", "lineup")},
}
#: the verbs an error message names, one or two per class
HEADLINE_VERBS = ("pick up", "put", "move", "pour", "fill", "mix", "make", "arrange", "line up")
WANT = frozenset({"i_want", "i_would_like"})
BE = frozenset({"should_be", "is", "are", "goes", "go", "belongs", "belong"})
PARTICLES = frozenset({"up", "down", "back", "away", "over"})
#: prepositions; "behind", "next_to" and "under" are read so that they can be refused by name.
PREPOSITIONS = frozenset({"on", "onto", "in", "into", "inside", "at", "to", "from", "off", "out_of", "with",
                          "in_front_of", "between", "behind", "next_to", "near", "by", "under", "below",
                          "beneath", "above", "back_on", "back_to", "toward", "towards", "within"})
ROWS = frozenset({"in_a_row", "as_shown_in_the_reference_image", "each_in_front_of_the_previous_one"})
#: determiners, quantifiers, counts and ordinals: read by `semantics.Description`.
QUANTIFIERS = frozenset({"all", "every", "each", "both", "any"})
COUNTS = {"one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6}
ORDINALS = {"first": 0, "second": 1, "third": 2, "fourth": 3, "fifth": 4, "sixth": 5, "last": -1, "other": None}
ARTICLES = frozenset({"the", "a", "an", "this", "that", "these", "those", "my", "your", "some"})
DETERMINERS = QUANTIFIERS | ARTICLES | frozenset(c for c in COUNTS if c != "one") | frozenset(ORDINALS)
PRONOUNS = frozenset({"it", "them", "they", "itself"})
_STARTS = frozenset(VERBS) | WANT
#: words that attach a description to a noun ("the beaker with blue liquid"), except after the
#: verbs whose "with" names what to use ("fill the mug with the red cup")
DESCRIBING = frozenset({"with", "containing", "holding"})
_WITH_VERBS = frozenset({"fill", "stock", "restock"})
_PARTICLE_PREPS = frozenset({"in", "into"})


def _kind(word: str) -> str:
    if word in VERBS:
        return "VERB"
    if word == "too":
        return "_TOO"
    for kind, words in (("WANT", WANT), ("BE", BE), ("PARTICLE", PARTICLES), ("PREP", PREPOSITIONS),
                        ("ROW", ROWS), ("DET", DETERMINERS)):
        if word in words:
            return kind
    if word in PRONOUNS:
        return "PRONOUN"
    return "NUMBER" if word.isdigit() else "WORD"


def tokens(text: str) -> list[Token]:
    """The grammar's tokens for instruction ``text``.

    A joining word (``,``, ``and``, ``then``) is read from what follows it:
    * before a verb or a wish it starts a new clause (``_SEP``);
    * before a preposition or a row phrase it only joins two phrases of one clause ("from the
      shelf and onto the coaster") and is dropped;
    * after a clause has had its preposition (other than "between A and B"), before a noun phrase,
      it starts a clause that shares the verb (``_GAP``): "put the mug on the staging area and the
      cup in front of it", "... and then the glass bottle", "... and the juice bottle too";
    * otherwise it joins the items of a list (``_COMMA``, ``_AND``; "the cola bottle, then the
      juice bottle").
    """
    words = normalise(text).split()
    out: list[Token] = []
    preps: list[str] = []  # the prepositions of the clause read so far
    verb = ""  # the clause's verb
    for i, word in enumerate(words):
        nxt = words[i + 1] if i + 1 < len(words) else "."
        if word in DESCRIBING and out and out[-1].type == "WORD" and verb not in _WITH_VERBS:
            continue  # "the beaker with (the) blue liquid": a description, read as "the blue liquid beaker"
        if word in ARTICLES and out and out[-1].type == "WORD" and words[i - 1] in DESCRIBING:
            continue
        if word == "to" and _kind(nxt) == "VERB":  # "... to make purple": a clause of its own
            word = "."
        if word in (",", "and", "then"):
            kind = _joiner(word, words[i + 1:], preps)
            if kind is None or (out and out[-1].type in ("_SEP", "_GAP")):  # ", and then": one break
                continue
        else:
            kind = "_SEP" if word == "." else _kind(word)
            if kind == "VERB" and out and out[-1].type == "DET":  # "the empty mug", "the place area"
                kind = "WORD"
            if kind == "PREP" and word in _PARTICLE_PREPS and (nxt in (".", ",", "and", "then", "too")):
                kind = "PARTICLE"  # "pour the beaker in (too)": in, where the clause before poured
        if kind in ("_SEP", "_GAP"):
            preps = []
        if kind == "_SEP":
            verb = ""
        elif kind == "VERB":
            verb = word
        elif kind == "PREP":
            preps.append(word)
        out.append(Token(kind, word, line=1, column=len(out) + 1))
    return out


def _joiner(word: str, rest: list[str], preps: list[str]) -> str | None:
    ahead = [w for w in rest if w not in (",", "and", "then")]
    nxt = ahead[0] if ahead else ""
    if not nxt or nxt == ".":
        return None
    if nxt in _STARTS:
        return "_SEP"
    if _kind(nxt) in ("PREP", "ROW"):
        return None
    if preps and preps[-1] != "between":
        return "_GAP"
    return "_AND" if word == "and" else "_COMMA"
