"""Name matching by token similarity: a planner's parameter (``cola_on_the_shelf``) -> the
problem object or mesh-database entry it means (``cola_bottle``).

Tokens are the lower-case words of a name (split at ``_``, ``-``, spaces and case changes), with
stop words (and any words the caller ignores, such as location names) removed and plurals
folded. The score of a candidate is the share of the query's tokens it contains; the best
candidate wins when it scores at least ``MIN_SCORE`` (by default every query word must match:
``wine glass`` never silently becomes ``glass_bottle``) and strictly better than every other.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping

from delta_bt.errors import UnknownNameError

MIN_SCORE = 1.0
_STOP = frozenset({"the", "a", "an", "on", "in", "at", "of", "from", "to", "into", "onto", "with", "and", "object"})
_SPLIT = re.compile(r"[^A-Za-z0-9]+|(?<=[a-z])(?=[A-Z])")


def tokens(name: str) -> frozenset[str]:
    """The content words of ``name``, singular and lower-case."""
    out = set()
    for word in _SPLIT.split(name.strip()):
        word = word.lower()
        if not word or word in _STOP:
            continue
        if len(word) > 3 and word.endswith("es") and word[:-2].endswith(("s", "x", "ch", "sh")):
            word = word[:-2]
        elif len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
            word = word[:-1]
        out.add(word)
    return frozenset(out)


def score(query: str, candidate_tokens: frozenset[str], ignore: frozenset[str] = frozenset()) -> float:
    """Share of the query's tokens (less ``ignore``) found among ``candidate_tokens`` (0 to 1)."""
    wanted = tokens(query) - ignore
    return len(wanted & candidate_tokens) / len(wanted) if wanted else 0.0


def ranked(query: str, candidates: Iterable[str] | Mapping[str, Iterable[str]],
           ignore: frozenset[str] = frozenset()) -> list[tuple[float, str]]:
    """Candidates with their scores, best first. A mapping gives extra words per candidate
    (for example an object's type and category)."""
    if isinstance(candidates, Mapping):
        table = {name: tokens(name) | frozenset(t for word in extra for t in tokens(word))
                 for name, extra in candidates.items()}
    else:
        table = {name: tokens(name) for name in candidates}
    return sorted(((score(query, toks, ignore), name) for name, toks in table.items()), key=lambda x: (-x[0], x[1]))


def best_match(query: str, candidates: Iterable[str] | Mapping[str, Iterable[str]],
               ignore: frozenset[str] = frozenset(), min_score: float = MIN_SCORE) -> str | None:
    """The clearly best candidate for ``query``, or None when none scores high enough or there is a tie."""
    scores = ranked(query, candidates, ignore)
    if not scores or scores[0][0] < min_score or (len(scores) > 1 and scores[1][0] == scores[0][0]):
        return None
    return scores[0][1]


def select_mesh(parameter: str, meshes: Mapping[str, Iterable[str]], ignore: Iterable[str] = ()) -> str:
    """The mesh-database entry an action parameter refers to (the paper's mesh selection).

    Args:
        parameter: the planner's name for the object, e.g. ``cola_on_the_shelf``.
        meshes: mesh name -> descriptive words (category, description).
        ignore: names whose words say where the object is rather than what (the scene's locations).

    Raises:
        UnknownNameError: when no entry matches clearly.
    """
    match = best_match(parameter, meshes, frozenset(t for name in ignore for t in tokens(name)))
    if match is None:
        raise UnknownNameError("mesh for", parameter, list(meshes))
    return match
