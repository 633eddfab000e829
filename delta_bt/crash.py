"""Crash reports: an exception delta-bt did not expect becomes one line for the user and a file
holding the traceback, the command and the versions, to attach to a bug report."""

from __future__ import annotations

import platform
import sys
import tempfile
import time
import traceback
from pathlib import Path

from delta_bt.files import write_text_atomic
from delta_bt.text import shorten
from delta_bt.user_data import data_dir

#: Most stack frames a crash report holds.
TRACEBACK_FRAMES = 200


def report_crash(exc: BaseException, argv: list[str]) -> str:
    """Write the crash report of ``exc`` (raised by the command ``argv``) and return the line to
    print: what happened and where the report is."""
    from delta_bt import __version__

    text = (f"delta-bt {__version__} crashed at {time.strftime('%Y-%m-%d %H:%M:%S')}\n"
            f"command: {' '.join(argv)}\npython: {sys.version.split()[0]} on {platform.platform()}\n\n"
            # every frame, whatever sys.tracebacklimit (the pddl parser leaves it at 0 after an error)
            + "".join(traceback.format_exception(exc, limit=TRACEBACK_FRAMES)))
    name = f"crash-{time.strftime('%Y%m%d-%H%M%S')}.txt"
    path = None
    for folder in (data_dir() / "crashes", Path(tempfile.gettempdir())):
        try:
            path = write_text_atomic(folder / name, text)
            break
        except OSError:
            continue
    where = f"the traceback is in {path}" if path is not None else "no crash report could be written"
    summary = shorten(str(exc), 200)
    return (f"delta-bt: internal error: {type(exc).__name__}: {summary} (a bug in delta-bt, not in the input: "
            f"{where}; please attach it to an issue)")
