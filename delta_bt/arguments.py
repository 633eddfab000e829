"""Command-line argument types, checked when the arguments are parsed: a bad value is one line
naming the argument and what would be valid, and exit status 2 (never a traceback later on)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from delta_bt.text import quote


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line: ``delta-bt run: error: argument --seed: ...``
    and the command to get help, not the usage block."""

    def error(self, message: str):
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)


def natural(text: str) -> int:
    """A whole number ≥ 0 (seeds, counts)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {quote(text)}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {value}")
    return value


def positive(text: str) -> int:
    """A whole number ≥ 1 (attempts, iterations, workers)."""
    value = natural(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {value}")
    return value


def _finite(text: str, wanted: str, ok) -> float:
    """``text`` as a finite number for which ``ok(value)``, else an error saying it wanted ``wanted``."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or not ok(value):
        raise argparse.ArgumentTypeError(f"expected {wanted}, got {quote(text)}")
    return value


def seconds(text: str) -> float:
    """A finite duration ≥ 0 (s)."""
    return _finite(text, "seconds (a finite number >= 0)", lambda v: v >= 0)


def scale(text: str) -> float:
    """A finite number > 0 (a scale factor)."""
    return _finite(text, "a number > 0", lambda v: v > 0)


def port(text: str) -> int:
    """A TCP port: 1 to 65535, or 0 for a free one."""
    value = natural(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"expected a TCP port (1 to 65535; 0 picks a free one), got {value}")
    return value


def output_file(text: str) -> str:
    """A file to write: not a folder, its folder existing or creatable (created now)."""
    path = Path(text).expanduser()
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder; give a file name in it, e.g. {path / 'run.jsonl'}")
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise argparse.ArgumentTypeError(f"cannot create the folder {folder}: {exc.strerror}") from None
    return text
