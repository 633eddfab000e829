"""``delta-bt run TREE``: run a tree file on a world's robot, judge it, print the result.

The run halts on Ctrl-C or SIGTERM (:func:`delta_bt.cancel.on_signals`): the arm stops, the log
ends with its ``end`` record, the result is printed before any ``--linger``, and the exit status
is 130 / 143.
"""

from __future__ import annotations

import argparse
import sys

from delta_bt.eval.outcome import run_failure
from delta_bt.eval.run_report import print_result, run_report, verdict_record
from delta_bt.eval.session import OpenedWorld


def run_command(args: argparse.Namespace) -> int:
    """``delta-bt run TREE``: the exit status (0 success, 1 failure, 130 / 143 halted by a signal)."""
    from delta_bt.bt.executive import run_tree
    from delta_bt.bt.snapshot import task_check_record
    from delta_bt.cancel import StopRequest, on_signals
    from delta_bt.viz.commands import watching

    shown = [""]

    def show(executive) -> None:  # the running action, redrawn in place (a line each when not a terminal)
        running = [n.name for n in executive.iterate() if n.status.name == "RUNNING" and not n.children]
        label = running[0][:70] if running else ""
        if args.json or not label or label == shown[0]:
            return
        shown[0] = label
        end = "" if sys.stderr.isatty() else "\n"
        print(f"\r{label:<70}" if end == "" else label, end=end, file=sys.stderr, flush=True)

    world = OpenedWorld(args.world, real_time=args.real_time)
    perception = {"depth": args.depth, "segmenter": args.segmenter, "pose": args.pose, "meshes": args.meshes}
    verdict: dict = {}

    def judge(result) -> dict:
        verdict["failure"] = run_failure(result, world.truth)
        return task_check_record(verdict["failure"] is None, verdict["failure"])

    stop = StopRequest()
    with watching(args, world) as observer:
        with on_signals(stop):  # Ctrl-C and SIGTERM halt the run: the arm stops, the log ends, the result prints
            result = run_tree(args.tree, args.seed, progress=None if args.tui else show, log_path=args.log,
                              observer=observer, perception=perception, world=world, oracles=world.oracles,
                              stop=stop, judge=judge)
        if result.halted is None and "failure" not in verdict:
            judge(result)
        report = run_report(result, args.seed, verdict.get("failure"))
        if observer is not None:  # the viewer's badge shows the command's verdict, not only the tree's
            observer.verdict(verdict_record(report))
        print_result(report, args.json)  # before any --linger, so that a Ctrl-C there loses nothing
    if result.halted is not None:
        return stop.exit_code
    return 0 if report["success"] else 1
