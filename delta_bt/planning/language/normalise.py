"""Instruction text -> the token string the grammar reads.

Lower-cases, keeps commas and sentence ends as tokens, joins the multi-word expressions the
grammar treats as one word (``in front of`` -> ``in_front_of``, ``pick up`` -> ``pick_up``),
turns sequence words (``then``, ``after that``, ``first``) into sentence breaks and drops
politeness and filler (``please``, ``could you``, ``for me``). Each rule is a whole-word
regular expression; they apply in order, longer phrases first.
"""

from __future__ import annotations

import re

#: (phrase pattern, replacement), applied in order on the lower-cased, spaced text.
PHRASES: tuple[tuple[str, str], ...] = (
    # politeness and filler
    (r"(?:hey|hi|ok|okay|so|now|robot)\s*,", ""),
    (r"i(?: would|'d) like you to|i want you to|i need you to|would you mind|do you think you could"
     r"|(?:can|could|would|will) you(?: please)?(?: kindly)?|go ahead and|try to|please|kindly|just"
     r"|for me|thanks|thank you|carefully|gently|slowly|now|robot|hey|ok|okay|me|us|directly|right|exactly"
     r"|neatly|quickly", ""),
    (r"i(?: would|'d) like|i'd love|i would love", "i_would_like"),
    (r"i want|i wanna|i need|i wish", "i_want"),
    (r"make sure(?: that)?", "i_want"),
    (r"next to|close to|beside|alongside", "next_to"),
    # sequence words: "then" joins clauses, or the items of a list ("the cola bottle, then the juice bottle")
    (r",?\s*(?:and )?(?:then|after that|afterwards|afterward|next|finally|after this|once done|when done)\s*,?",
     " then "),
    (r"(?:^|(?<=\. ))(?:first(?: of all)?|to start|start by)\s*,?", ""),
    (r"as well|also", "too"),
    # rows
    (r",?\s*(?:(?:placing|putting|with) )?each (?:one )?(?:bottle |object |item )?(?:directly |right |just )?"
     r"in front of the (?:previous|last|one before)(?: one)?", " each_in_front_of_the_previous_one "),
    (r"as shown in the (?:reference )?(?:image|picture|photo)", "as_shown_in_the_reference_image"),
    (r"in a (?:straight )?(?:row|line)", "in_a_row"),
    (r"one (?:behind|in front of) the other|(?:from )?front to back", "in_a_row"),
    # multi-word words
    (r"in front of|in the front of|ahead of", "in_front_of"),
    (r"on top of|onto the top of", "onto"),
    (r"out of|off of|away from", "out_of"),
    (r"pick up|pick out|take out|lift up|grab hold of|get hold of", "pick_up"),
    (r"line up", "line_up"),
    (r"(fill|empty|tip|pour) (?:up|out)", r"\1"),
    (r"should be|must be|needs to be|need to be|has to be|have to be|should go|should end up|should stand"
     r"|ends? up", "should_be"),
    (r"back on|back onto", "back_on"),
    (r"back to|back into|back in", "back_to"),
    (r"all of them|both of them|each of them|all three|all four", "them"),
    (r"all of the|all the", "all"),
    (r"both of the|both the", "both"),
)

_COMPILED = tuple((re.compile(rf"(?<![\w'])(?:{p})(?![\w'])"), r) for p, r in PHRASES)
_PUNCT = re.compile(r"[^a-z0-9_',.\s]")


def normalise(text: str) -> str:
    """The grammar's token string for ``text`` (words, ``,`` and ``.`` separated by one space)."""
    s = text.lower().replace("\u2019", "'").replace("\u2018", "'")
    s = re.sub(r"[.?!;:]+", " . ", s)
    s = s.replace(",", " , ")
    s = _PUNCT.sub(" ", s)
    s = " ".join(s.split())
    for pattern, replacement in _COMPILED:
        s = " ".join(pattern.sub(f" {replacement} " if replacement else " ", s).split())
    s = re.sub(r"(?:(?:[.,]|then) )*\.(?: (?:[.,]|then))*", ".", s)  # runs of breaks: one break
    s = re.sub(r"(?:^|(?<= ))(\.|,)(?: \1)+", r"\1", s)
    s = re.sub(r"^(?:then |[.,] )+|(?: then| [.,])+$", "", s)
    return s.strip(" .,")
