"""Message text: shortened at a word, never mid-word; quoted input cut to 80 characters."""

from delta_bt.text import quote, shorten


def test_a_long_reason_is_cut_at_a_word_with_an_ellipsis():
    reason = "6 tries failed: 4 tracking (final waypoint missed by 3.1 mm), 2 global (no collision-free path)"
    short = shorten(reason, 40)
    assert short == "6 tries failed: 4 tracking (final…" and len(short) <= 40
    assert reason.startswith(short[:-1]) and shorten(reason, 500) == reason


def test_a_word_longer_than_the_limit_is_cut_inside_it_rather_than_lost():
    assert shorten("a" * 50, 10) == "a" * 9 + "…"


def test_quoted_input_is_at_most_80_characters_and_says_how_long_it_was():
    text = "Put the " + "very " * 2000 + "red cup on the coaster"
    quoted = quote(text)
    assert quoted.startswith("'Put the very very") and quoted.endswith(f"…' ({len(text)} characters)")
    assert len(quoted.split("' (")[0]) <= 81 and quote("Pick up the beaker.") == "'Pick up the beaker.'"
