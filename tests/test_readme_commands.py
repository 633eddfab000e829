"""The README's command table against the parser: every command has a row, every option a row
names exists, and every argument of every command has help text (a test fails when they drift)."""

import argparse
import re

from helpers import SCENES

from delta_bt.cli import build_parser

README = SCENES.parents[1] / "README.md"


def _commands(parser: argparse.ArgumentParser, prefix: tuple = ()) -> dict[tuple, argparse.ArgumentParser]:
    out = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                out[(*prefix, name)] = sub
                out.update(_commands(sub, (*prefix, name)))
    return out


def _leaves() -> dict[tuple, argparse.ArgumentParser]:
    commands = _commands(build_parser())
    return {path: sub for path, sub in commands.items()
            if not any(other[:len(path)] == path and other != path for other in commands)}


def _synopses() -> list[str]:
    section = README.read_text().split("## Commands", 1)[1].split("\n## ", 1)[0]
    rows = [line.split(" | ", 1)[0] for line in section.splitlines() if line.startswith("| `delta-bt")]
    return [s for row in rows for s in re.findall(r"`(delta-bt [^`]+)`", row)]


def _path_of(synopsis: str, leaves) -> tuple:
    words = synopsis.split()[1:]
    for n in range(len(words), 0, -1):
        if tuple(words[:n]) in leaves:
            return tuple(words[:n])
    raise AssertionError(f"README synopsis names no command: {synopsis}")


def test_every_command_has_a_row_and_every_option_a_row_names_exists():
    leaves = _leaves()
    seen = set()
    top = {o for a in build_parser()._actions for o in a.option_strings}
    for synopsis in _synopses():
        if synopsis.split()[1] in top or synopsis.startswith("delta-bt …"):  # delta-bt --version
            continue
        path = _path_of(synopsis, leaves)
        seen.add(path)
        options = {o for a in leaves[path]._actions for o in a.option_strings}
        for flag in re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", synopsis.replace("\\|", "|")):
            assert flag in options, f"README: `{synopsis}` names {flag}, which `delta-bt {' '.join(path)}` lacks"
    assert set(leaves) - seen == set(), f"commands without a README row: {sorted(set(leaves) - seen)}"


def test_every_argument_of_every_command_has_help_text():
    for path, sub in _leaves().items():
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"delta-bt {' '.join(path)}: {action.option_strings or action.dest} has no help"


def test_the_top_level_help_is_plain_text():
    text = build_parser().format_help()
    assert "``" not in text and ":mod:" not in text and ":class:" not in text
