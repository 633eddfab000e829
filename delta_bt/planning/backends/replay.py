"""Planner backend that replays recorded replies (JSON Lines, one ``{"reply": text}`` per line,
as the openai backend's ``record`` option writes them), for reproducible runs."""

from __future__ import annotations

import json
from pathlib import Path

from delta_bt.errors import ConfigError, PlanningError
from delta_bt.planning.backends.base import PlannerBackend, PlanningContext, Proposal
from delta_bt.planning.translator import parse_goal, parse_reply


class ReplayBackend(PlannerBackend):
    """Returns the recorded replies in order, one per call."""

    name = "replay"

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.replies: list[str] = []
        try:
            lines = self.path.read_text(encoding="utf-8").splitlines()
        except OSError as exc:
            raise ConfigError(f"cannot read the replay file: {exc.strerror or exc}", source=str(path)) from None
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                raise ConfigError(f"not JSON: {exc.msg}", source=str(path), line=number) from None
            if not isinstance(record, dict) or not isinstance(record.get("reply"), str):
                raise ConfigError('expected an object with a text "reply"', source=str(path), line=number,
                                  key="reply")
            self.replies.append(record["reply"])
        self._next = 0

    def propose(self, context: PlanningContext, feedback: list[str]) -> Proposal:
        """The next recorded reply, parsed like a live one (its ``Goal:`` block, where it has one,
        checked by the refinement loop)."""
        if self._next >= len(self.replies):
            raise PlanningError(f"{self.path}: all {len(self.replies)} recorded replies are used up")
        text = self.replies[self._next]
        self._next += 1
        return Proposal(text, tuple(parse_reply(text)), raw_goal=parse_goal(text))
