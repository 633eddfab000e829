"""How a run ends: halting it (a stop request or Ctrl-C) and the ``end`` record every execution log
closes with.

The end record (``{"schema": "delta-bt.run-end", "event": "end", "outcome": ...}``) says how the
run ended: ``success`` or ``failure`` (the task check's verdict when the caller judged the run,
else the tree's status) or ``interrupted`` (which signal, where the arm stopped, how long the halt
took). ``delta-bt view`` shows it on the last snapshot.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from py_trees.common import Status

END_SCHEMA = "delta-bt.run-end"
END_VERSION = 1
#: Longest wait (s) for a running motion to end after a halt; a simulated or real arm's stop
#: lands within a control period, so this only bounds a world that ignores stop().
HALT_WAIT_S = 2.0


@dataclass(frozen=True)
class Halt:
    """A halted run: what stopped it (``SIGINT``, ``SIGTERM``, ``request``), whether the arm was
    moving, where it stopped (rad) against the end of the trajectory it was running, and the time
    from the stop request to the arm standing still (ms)."""

    signal: str
    moving: bool
    q: tuple[float, ...]
    commanded_end: tuple[float, ...] | None
    latency_ms: float

    def to_dict(self) -> dict:
        return {"signal": self.signal, "moving": self.moving, "q": list(self.q),
                "commanded_end": None if self.commanded_end is None else list(self.commanded_end),
                "halt_latency_ms": round(self.latency_ms, 2)}


def halt(executive, arm, signal: str, at: float | None) -> Halt:
    """Halt ``executive`` (its running skill is cancelled) with ``arm`` (a
    :class:`delta_bt.world.guarded_arm.GuardedArm`) frozen; ``at`` is when the stop was asked
    (``time.perf_counter()``; default now)."""
    at = time.perf_counter() if at is None else at
    arm.freeze()
    moving = bool(arm.frozen_moving)
    executive.stop(Status.INVALID)  # halts the running leaf: its skill's token is set
    still = arm.wait_still(HALT_WAIT_S)
    done = arm.motion_ended if moving and still and arm.motion_ended is not None else time.perf_counter()
    end = arm.commanded_end
    return Halt(signal, moving, tuple(round(float(v), 6) for v in arm.joint_positions()),
                None if end is None else tuple(round(float(v), 6) for v in end), max(0.0, done - at) * 1000.0)


def end_record(status: Status, reason: str, ticks: int, seconds: float, halted: Halt | None = None,
               task_check: dict | None = None) -> dict:
    """The last line of an execution log; its ``outcome`` is the task check's when there is one (what
    ``delta-bt run`` printed), else the tree's."""
    succeeded = task_check["success"] if task_check is not None else status == Status.SUCCESS
    outcome = "interrupted" if halted is not None else ("success" if succeeded else "failure")
    record = {"schema": END_SCHEMA, "version": END_VERSION, "event": "end", "outcome": outcome,
              "status": status.name, "reason": reason, "ticks": ticks, "t": round(seconds, 4),
              "timestamp": round(time.time(), 4)}
    if halted is not None:
        record["halt"] = halted.to_dict()
    if task_check is not None:
        record["task_check"] = task_check
    return record


def distance(a, b) -> float:
    """Largest joint difference (rad) between two configurations."""
    return float(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)).max())
