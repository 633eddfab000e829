"""The viewer's command-line options (argparse only: building the parser imports nothing heavy)."""

from __future__ import annotations

import argparse

from delta_bt.arguments import port, seconds
from delta_bt.errors import ConfigError

DEFAULT_PORT = 8765


def add_serve_options(parser: argparse.ArgumentParser) -> None:
    """--port, --host, --allow-remote: where a viewer serves."""
    parser.add_argument("--port", type=port, default=None,
                        help=f"viewer port (default {DEFAULT_PORT}; 0 picks a free one)")
    parser.add_argument("--host", default=None, help="viewer address (default 127.0.0.1, this machine only)")
    parser.add_argument("--allow-remote", action="store_true",
                        help="allow a --host that other machines can reach (the page shows the whole run)")


def add_run_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``delta-bt run`` that watch the run."""
    parser.add_argument("--viz", action="store_true", help="serve a live page of the tree and the 3D scene")
    add_serve_options(parser)
    parser.add_argument("--wait-viewer", action="store_true", help="with --viz: start once a page is open")
    parser.add_argument("--linger", type=seconds, default=0.0,
                        help="with --viz: seconds to keep serving after the run (default 0)")
    parser.add_argument("--tui", action="store_true", help="draw the tree with statuses in the terminal")
    parser.add_argument("--groot2", action="store_true",
                        help="serve the running tree to Groot2 (BehaviorTree.CPP's Groot2 protocol, ZeroMQ)")
    parser.add_argument("--groot2-port", type=port, default=None,
                        help="with --groot2: its port (default 1667; the next one is its publisher)")


def serving(args: argparse.Namespace) -> tuple[str, int]:
    """(host, port) the options ask for."""
    port = DEFAULT_PORT if args.port is None else args.port
    if not 0 <= port <= 65535:
        raise ConfigError(f"--port {port} is not a TCP port (0 to 65535; 0 picks a free one)", key="--port")
    return args.host or "127.0.0.1", port
