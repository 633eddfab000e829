"""The viewer's command-line handlers, kept here so that ``delta_bt.cli`` stays thin:
``delta-bt run … --viz/--tui`` (:func:`watching`) and ``delta-bt view LOG`` (:func:`view`)."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

from delta_bt import config
from delta_bt.errors import ConfigError, DeltaBTError
from delta_bt.viz.live import LiveViewer, Watch
from delta_bt.viz.options import serving
from delta_bt.viz.tui import TerminalView


def _title(tree_path: str) -> str:
    try:
        data = config.read_yaml(tree_path).data
    except DeltaBTError:
        return str(tree_path)  # run_tree reports the unreadable file itself
    instruction = data.get("instruction", "") if isinstance(data, dict) else ""
    return f"{tree_path}: {instruction}" if instruction else str(tree_path)


@contextmanager
def watching(args: argparse.Namespace, world=None) -> Iterator[Watch | None]:
    """The observer for ``run_tree`` that ``run``'s options ask for (``None`` for none); the
    live viewer, if any, is served inside the ``with`` block. ``world`` (the opened world) lets the
    viewer show a simulation's truth beside the estimates."""
    if not args.viz:
        used = [flag for flag, value in (("--port", args.port), ("--host", args.host),
                                         ("--allow-remote", args.allow_remote and not args.groot2),
                                         ("--wait-viewer", args.wait_viewer), ("--linger", args.linger)) if value]
        if used:
            raise ConfigError(f"{used[0]} belongs to the live viewer: add --viz", key=used[0])
    if args.groot2_port is not None and not args.groot2:
        raise ConfigError("--groot2-port belongs to --groot2: add it", key="--groot2-port")
    views: list = []
    viewer = None
    groot2 = None
    if args.groot2:
        from delta_bt.viz.groot2 import DEFAULT_PORT, Groot2Server

        groot2 = Groot2Server(args.groot2_port or DEFAULT_PORT, args.allow_remote)
        views.append(groot2)  # first: a port in use is refused before the viewer starts
        where = "every interface" if args.allow_remote else "127.0.0.1"
        print(f"groot2: serving on {where}:{groot2.port} (and {groot2.port + 1})", file=sys.stderr, flush=True)
    if args.viz:
        host, port = serving(args)
        try:
            viewer = LiveViewer(host, port, args.allow_remote, title=_title(args.tree), world=world).start()
        except BaseException:
            if groot2 is not None:
                groot2.close()
            raise
        views.append(viewer)
        print(f"viewer: {viewer.url}", file=sys.stderr, flush=True)
    if args.tui:
        views.append(TerminalView())
    finished = False
    try:
        if viewer is not None and args.wait_viewer:
            print("waiting for a page to open (Ctrl-C to stop) ...", file=sys.stderr, flush=True)
            viewer.server.wait_for_page()
        yield Watch(*views) if views else None
        finished = True
    finally:
        if viewer is not None:
            viewer.close(linger=args.linger if finished else 0.0)
        if groot2 is not None:
            groot2.close()


def view(args: argparse.Namespace) -> int:
    """``delta-bt view LOG``: replay an execution log until Ctrl-C."""
    from delta_bt.viz.replay import ReplayViewer, RunLog

    log = RunLog(args.log)
    host, port = serving(args)
    viewer = ReplayViewer(log, host, port, args.allow_remote).start()
    note = " (its last line was cut off: the run was interrupted)" if log.truncated else ""
    if log.end is not None:
        note += f", which ended: {log.end['outcome']}" + (f" ({log.end['reason']})" if log.end.get("reason") else "")
    print(f"replaying {len(log)} snapshots of {args.log}{note} at {viewer.url} (Ctrl-C to stop)",
          file=sys.stderr, flush=True)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        viewer.close()
    return 0


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt  # a terminated `view` stops its servers as Ctrl-C does
