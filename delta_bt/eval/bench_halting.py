"""``delta-bt bench halting``: how fast a halted run stands the arm still.

Each trial runs the grocery-stocking tree on the kinematic simulator at real-time pace (SIMULATION:
trajectories take their own duration, as on an arm) and asks it to stop, from another thread as a
signal handler would (:class:`delta_bt.cancel.StopRequest`), at the first moment the arm moves
after a random delay of 1 to ``--latest`` s from the first tick. The halt latency is the time from
that request to the arm standing still (the running ``execute`` returned). The figures are
measured, never asserted.
"""

from __future__ import annotations

import random
import statistics
import threading
import time

import py_trees

from delta_bt import config
from delta_bt.bt.executive import run_tree
from delta_bt.bt.run_end import distance
from delta_bt.cancel import StopRequest
from delta_bt.eval.session import OpenedWorld

TREE = config.CONFIG_ROOT.parent / "trees" / "grocery_stocking.yaml"


def run(trials: int = 20, seed: int = 0, latest: float = 8.0) -> dict:
    """Halt ``trials`` runs at random moments (seeded by ``seed``)."""
    rng = random.Random(seed)
    latencies, moving, short = [], 0, []
    for _ in range(trials):
        py_trees.blackboard.Blackboard.clear()
        delay = rng.uniform(1.0, latest)
        stop = StopRequest()
        arm: list = []

        def ticked(executive, skills, state, tick, arm=arm) -> None:
            if not arm:
                arm.append(skills.arm)

        def request(stop=stop, arm=arm, delay=delay) -> None:
            while not arm:
                time.sleep(0.001)
            time.sleep(delay)
            while not arm[0].moving and not stop.is_set():  # the next motion after the moment
                time.sleep(0.0005)
            stop.request()

        threading.Thread(target=request, daemon=True).start()
        result = run_tree(TREE, None, world=OpenedWorld(real_time=True), observer=ticked, stop=stop)
        if result.halted is None:  # the run ended before the request
            continue
        latencies.append(result.halted.latency_ms)
        if result.halted.moving:
            moving += 1
            short.append(distance(result.halted.q, result.halted.commanded_end))
    return {"trials": trials, "halted": len(latencies), "halted_mid_motion": moving,
            "halt_latency_ms_median": round(statistics.median(latencies), 3) if latencies else None,
            "halt_latency_ms_max": round(max(latencies), 3) if latencies else None,
            "mid_motion_short_of_end_rad_median": round(statistics.median(short), 4) if short else None}


def report(result: dict) -> str:
    """The figures as text."""
    return (f"halting: {result['halted']} of {result['trials']} runs halted ({result['halted_mid_motion']} mid-motion, "
            f"those a median {result['mid_motion_short_of_end_rad_median']} rad short of their trajectory's end)\n"
            f"  request -> arm still: median {result['halt_latency_ms_median']} ms, "
            f"max {result['halt_latency_ms_max']} ms\n")
