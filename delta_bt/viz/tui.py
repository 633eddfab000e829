"""The terminal view of a run (``delta-bt run TREE --tui``): the tree with statuses, redrawn in place.

Actions that are not running and did not fail are folded to one line, so a whole task's tree fits
a terminal; the running action is unfolded down to its running leaf, with the leaf's feedback and
the action's parameters. On a terminal the view is redrawn in place (ANSI cursor movement) at most
every ``period`` s; when the output is not a terminal, a frame is printed only when a status changed.
"""

from __future__ import annotations

import shutil
import sys
import time

GLYPHS = {"RUNNING": "▶", "SUCCESS": "✔", "FAILURE": "✘", "INVALID": "·"}
_ANSI = {"RUNNING": "\x1b[1;36m", "SUCCESS": "\x1b[32m", "FAILURE": "\x1b[1;31m", "INVALID": "\x1b[90m"}
_RESET = "\x1b[0m"


def _is_action(snapshot: dict, node: dict) -> bool:
    children = node.get("children", [])
    return node.get("kind") == "sequence" and bool(children) and \
        snapshot["behaviours"].get(children[0], {}).get("kind") == "guard"


def tree_rows(snapshot: dict) -> list[tuple[int, dict, bool]]:
    """(depth, behaviour, on the running path) of the rows shown, in tree order."""
    behaviours, running = snapshot["behaviours"], set(snapshot.get("running_path", []))
    rows: list[tuple[int, dict, bool]] = []

    def walk(nid: str, depth: int) -> None:
        node = behaviours[nid]
        rows.append((depth, node, nid in running))
        folded = _is_action(snapshot, node) and nid not in running and node["status"] != "FAILURE"
        if not folded:
            for child in node.get("children", []):
                walk(child, depth + 1)

    walk(snapshot["root"], 0)
    return rows


def action_line(action: dict | None) -> str:
    """The current action, its parameters, attempt and feedback on one line."""
    if not action:
        return "action: none"
    params = ", ".join(f"{k}={v}" for k, v in action.get("parameters", {}).items())
    text = (f"action: {action['name']}({params}) {action['status'].lower()}, {action.get('phase') or '-'}, "
            f"attempt {action.get('attempt', 0) + 1}/{action.get('attempts', 1)}")
    return text + (f": {action['feedback']}" if action.get("feedback") else "")


def render(snapshot: dict, width: int = 100, height: int = 40, colour: bool = True) -> list[str]:
    """The frame of one snapshot: a header, the action line and the tree, at most ``height``
    lines of at most ``width`` characters."""
    status = snapshot["status"]
    head = f"{status}  tick {snapshot['tick']}  {snapshot['t']:.1f} s  replans {snapshot.get('replans', 0)}"
    if status != "RUNNING" and snapshot.get("feedback"):
        head += f"  {snapshot['feedback']}"
    rows = tree_rows(snapshot)
    body = []
    for depth, node, on_path in rows:
        feedback = node.get("data", {}).get("Feedback", "")
        text = "  " * depth + f"{GLYPHS.get(node['status'], '?')} {node['name']}"
        if feedback and (node["status"] == "FAILURE" or (on_path and not node.get("children"))):
            text += f"  — {feedback}"
        body.append((node["status"], text[:width]))
    room = max(1, height - 2)
    if len(body) > room:  # keep the running (or first failed) row in view
        focus = next((i for i, (d, n, p) in enumerate(rows) if p and not n.get("children")),
                     next((i for i, (s, _) in enumerate(body) if s == "FAILURE"), 0))
        start = min(max(0, focus - room // 2), len(body) - room)
        body = body[start:start + room]
    paint = (lambda s, t: f"{_ANSI[s]}{t}{_RESET}") if colour else (lambda s, t: t)
    return [paint(status, head[:width]), action_line(snapshot.get("action"))[:width]] + [paint(s, t) for s, t in body]


class TerminalView:
    """A view for :class:`delta_bt.viz.live.Watch` that draws :func:`render` frames on ``out``."""

    def __init__(self, out=None, period: float = 0.1) -> None:
        self.out = out if out is not None else sys.stderr
        self.period = period
        self.tty = self.out.isatty()
        self._lines = 0
        self._last = float("-inf")
        self._last_tree: list[str] | None = None

    def attach(self, skills) -> None:
        pass

    def show(self, snapshot: dict) -> None:
        final = snapshot["status"] != "RUNNING"
        now = time.monotonic()
        if not final and now - self._last < self.period:
            return
        self._last = now
        size = shutil.get_terminal_size((100, 40))
        lines = render(snapshot, size.columns - 1, size.lines - 1, colour=self.tty)
        if self.tty:
            up = f"\x1b[{self._lines}F" if self._lines else ""
            self.out.write(up + "".join(f"\x1b[2K{line}\n" for line in lines) + "\x1b[J")
            self._lines = len(lines)
        elif lines[2:] != self._last_tree or final:
            self.out.write("\n".join(lines) + "\n\n")
            self._last_tree = lines[2:]
        self.out.flush()
