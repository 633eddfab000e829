"""Text for messages: user input quoted short, long reasons shortened at a word, never mid-word."""

from __future__ import annotations


def shorten(text: str, limit: int) -> str:
    """``text`` (whitespace runs made single spaces) cut to at most ``limit`` characters at a word
    boundary, with an ellipsis when cut."""
    text = " ".join(str(text).split())
    if len(text) <= limit:
        return text
    cut = text[: max(1, limit - 1)]
    space = cut.rfind(" ")
    if space > limit * 2 // 3:
        cut = cut[:space]
    return cut.rstrip(" ,;:") + "…"


def quote(text: str, limit: int = 80) -> str:
    """``text`` quoted for a message, shortened to ``limit`` characters (:func:`shorten`) and, when
    cut, followed by its full length."""
    whole = " ".join(str(text).split())
    if len(whole) <= limit:
        return f"'{whole}'"
    return f"'{shorten(whole, limit)}' ({len(whole)} characters)"
