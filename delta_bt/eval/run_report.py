"""What ``delta-bt run`` prints when a run ends: a report (JSON) and its one-line summary."""

from __future__ import annotations

import json
import sys

from delta_bt.bt.run_end import distance
from delta_bt.planning.domain import atom_text


def run_report(result, seed: int | None, failure: dict | None) -> dict:
    """The report of a :class:`delta_bt.bt.executive.RunResult` whose task check gave ``failure``
    (None: passed; not looked at for a halted run)."""
    halted = result.halted
    outcome = "interrupted" if halted is not None else ("success" if failure is None else "failure")
    report = {"success": outcome == "success", "outcome": outcome,
              "task": result.scene.spec.task.family if result.scene.spec.task else None,
              "seed": seed, "failure": None if halted is not None else failure,
              "goal": [atom_text(a) for a in sorted(result.goal)], "duration_s": round(result.seconds, 2),
              "replans": result.replans, "ticks": result.ticks}
    if halted is not None:
        report["halt"] = halted.to_dict()
    return report


def summary(report: dict) -> str:
    """One line: SUCCESS (with what was achieved), FAILED at the node, or INTERRUPTED (where the arm stopped)."""
    took = f"{report['duration_s']:.1f} s, {report['ticks']} ticks, {report['replans']} replan(s)"
    if report["outcome"] == "success":
        goal = ", ".join(report["goal"])
        return f"SUCCESS in {took}: " + (f"goal met: {goal}" if goal else "the task check passed")
    if report["outcome"] == "failure":
        failure = report["failure"]
        return f"FAILED at {failure['node']}: {failure['reason']}"
    halt = report["halt"]
    if halt["moving"] and halt["commanded_end"] is not None:
        short = distance(halt["q"], halt["commanded_end"])
        where = f"mid-motion, {short:.3f} rad short of its trajectory's end"
    else:
        where = "it was not moving"
    return (f"INTERRUPTED by {halt['signal']} after {took}: the arm stood still "
            f"{halt['halt_latency_ms']:.1f} ms after the request, {where}")


def verdict_record(report: dict) -> dict:
    """The verdict a viewer's badge shows for ``report``: the task check's, or an interruption's."""
    from delta_bt.bt.snapshot import task_check_record

    if report["outcome"] == "interrupted":
        return task_check_record(False, {"node": "interrupted", "reason": summary(report)}) | {"interrupted": True}
    return task_check_record(report["success"], report["failure"])


def print_result(report: dict, as_json: bool) -> None:
    """Print ``report`` as one JSON object or as its summary line (stdout)."""
    if as_json:
        print(json.dumps(report), flush=True)
        return
    if sys.stderr.isatty():
        print(file=sys.stderr)
    print(summary(report), flush=True)
