"""``delta-bt bench viewer``: the tick-rate cost of an attached live viewer against none, in one run.

The chemical-lab task's compiled tree (behind the replanning executive) ticks on the simulated
robot with its first skill held working, as ``bench tick`` does, and the arm moves a little every
tick, so that every snapshot carries a new configuration for the 3D scene. Blocks of ticks
alternate between three set-ups, in one process and one run:

* ``none``: no observer (the executive alone);
* ``viewer``: the live viewer's observer (a snapshot per tick, published to the page stream and
  the 3D scene) with one page reading the stream (a separate process, as a browser is) and
  meshcat's server drawing;
* ``viewer_stalled``: the same, plus a page that connected and never reads;
* ``groot2``: the Groot2 server's observer (a snapshot per tick, statuses and the tree kept for
  the protocol) with a Groot2 client (a separate process) asking for the statuses 20 times a
  second, as Groot2 polls a running tree.

Each tick is followed by the executive's tick period (10 ms sleep), as in ``run_tree``: the
viewer's threads (page stream, meshcat drawing) run in those pauses as they do in a real run. The
figures: the tick rate reached in each set-up (median over rounds), and the median time of the
tick itself and of the observer call on the executive's thread.
"""

from __future__ import annotations

import socket
import statistics
import subprocess
import sys
import threading
import time

import numpy as np
import py_trees
from py_trees.common import Access, Status

from delta_bt import config
from delta_bt.bt.behaviours import STATE, Skill
from delta_bt.bt.compiler import compile_plan
from delta_bt.bt.executive import TICK_PERIOD
from delta_bt.bt.perception_stack import PerceptionSpec, build_stack
from delta_bt.bt.replan import ReplanningExecutive
from delta_bt.bt.robot_skills import RobotSkills
from delta_bt.eval.session import OpenedWorld
from delta_bt.planning.domain import load_domain
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.viz.live import LiveViewer, Watch
from delta_bt.world.scene import load_scene

MODES = ("none", "viewer", "viewer_stalled", "groot2")
ROUNDS = 3
#: A page in its own process: reads the stream to its end, prints how many snapshots it got.
_READER = """
import sys, urllib.request
count = 0
with urllib.request.urlopen(sys.argv[1] + "events") as stream:
    for line in stream:
        count += line.startswith(b"data:")
print(count)
"""
#: Groot2's side in its own process: the full tree once, then the statuses every 50 ms until killed.
_GROOT2 = """
import struct, sys, time, zmq
socket = zmq.Context().socket(zmq.REQ)
socket.connect(f"tcp://127.0.0.1:{sys.argv[1]}")
n = 0
for kind in "T" + "S" * 10**7:
    n += 1
    socket.send_multipart([struct.pack("<BBI", 2, ord(kind), n)])
    socket.recv_multipart()
    time.sleep(0.05)
"""


def _stalled_page(host: str, port: int) -> socket.socket:
    """A connection that asks for the stream and then never reads."""
    page = socket.create_connection((host, port))
    page.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    page.sendall(b"GET /events HTTP/1.1\r\nHost: bench\r\n\r\n")
    return page


def run(ticks: int = 200) -> dict:
    """Measure; returns the JSON-ready figures."""
    scene = load_scene(config.CONFIG_ROOT / "scenes" / "chemical_lab.yaml")
    domain = load_domain()
    plan = plan_instruction(scene.instruction(), scene, domain=domain).plan
    world = OpenedWorld()
    opened = world(scene, None)
    sim = world.truth.sim
    skills = RobotSkills(opened, scene.environment(), build_stack(PerceptionSpec(), scene.environment()))
    py_trees.blackboard.Blackboard.clear()
    board = py_trees.blackboard.Client(name="bench-viewer")
    board.register_key(STATE, access=Access.WRITE)
    board.set(STATE, problem_from_scene(scene).init)
    hold = threading.Event()
    tree = compile_plan(plan, domain, lambda a: Skill(f"skill {a}", lambda c, n: (hold.wait(120), "")))
    executive = ReplanningExecutive(tree, lambda p: tree, lambda s: (None, "benchmark"))
    executive.setup_with_descendants()
    nodes = len(list(executive.iterate()))

    viewer = LiveViewer(title="bench viewer", world=world).start()
    reader = subprocess.Popen([sys.executable, "-c", _READER, viewer.url], stdout=subprocess.PIPE, text=True)
    viewer.server.wait_for_page(30.0)
    watch = Watch(viewer)
    from delta_bt.viz.groot2 import Groot2Server, free_port_pair

    groot2 = Groot2Server(free_port_pair())
    groot2_watch = Watch(groot2)
    client = subprocess.Popen([sys.executable, "-c", _GROOT2, str(groot2.port)])
    home = sim.joint_positions()
    count = 0
    stalled = None
    rates: dict[str, list[float]] = {m: [] for m in MODES}
    tick_s: list[float] = []
    observe_s: dict[str, list[float]] = {m: [] for m in MODES[1:]}
    try:
        for _ in range(ROUNDS):
            for mode in MODES:
                if mode == "viewer_stalled" and stalled is None:
                    stalled = _stalled_page(viewer.server.host, viewer.server.port)
                started = time.perf_counter()
                for _ in range(ticks):
                    count += 1
                    sim.state.q = home + 0.05 * np.sin(0.01 * count + np.arange(len(home)))
                    t0 = time.perf_counter()
                    executive.tick_once()
                    t1 = time.perf_counter()
                    tick_s.append(t1 - t0)
                    if mode != "none":
                        (groot2_watch if mode == "groot2" else watch)(executive, skills, None, count)
                        observe_s[mode].append(time.perf_counter() - t1)
                    time.sleep(TICK_PERIOD)
                rates[mode].append(ticks / (time.perf_counter() - started))
        published, drawn = viewer.stream.version, viewer.publisher.draws if viewer.publisher else 0
        scene_error = viewer.publisher.error if viewer.publisher else ""
        groot2_requests = groot2.requests
    finally:
        client.kill()
        client.wait(10)
        groot2.close()
        viewer.close(drain=5.0)
        if stalled is not None:
            stalled.close()
        received = reader.communicate(timeout=30)[0].strip()
        hold.set()
        executive.stop(Status.INVALID)
        py_trees.blackboard.Blackboard.clear()
    median = {m: statistics.median(r) for m, r in rates.items()}
    return {
        "task": "chemical_lab", "nodes": nodes, "ticks_per_block": ticks, "rounds": ROUNDS,
        "tick_period_ms": TICK_PERIOD * 1e3,
        "tick_rate_hz": {m: round(v, 2) for m, v in median.items()},
        "tick_rate_cost": {m: round(1 - median[m] / median["none"], 4) for m in MODES[1:]},
        "tick_us_median": round(1e6 * statistics.median(tick_s), 1),
        "observer_us_median": {m: round(1e6 * statistics.median(v), 1) for m, v in observe_s.items()},
        "snapshots_published": published, "snapshots_received_by_page": int(received or 0),
        "scene_draws": drawn, "scene_error": scene_error, "groot2_requests_served": groot2_requests,
    }


def report(result: dict) -> str:
    """The figures as text, one line each."""
    rate, cost, observe = result["tick_rate_hz"], result["tick_rate_cost"], result["observer_us_median"]
    lines = [f"{result['task']} tree ({result['nodes']} nodes), {result['rounds']} rounds of "
             f"{result['ticks_per_block']} ticks per set-up, {result['tick_period_ms']:.0f} ms tick period "
             f"(medians of the rounds); a tick takes {result['tick_us_median']:.0f} us:",
             f"  no viewer:                     {rate['none']:.1f} ticks/s"]
    for mode, label in (("viewer", "viewer attached, page reading"), ("viewer_stalled", "viewer + a stalled page"),
                        ("groot2", "Groot2 client polling (20 Hz)")):
        lines.append(f"  {label + ':':<31}{rate[mode]:.1f} ticks/s ({-100 * cost[mode]:+.1f} % tick rate), "
                     f"observer {observe[mode]:.0f} us per tick")
    lines.append(f"  the page received {result['snapshots_received_by_page']} of {result['snapshots_published']} "
                 f"snapshots (the stream keeps only the newest); meshcat drew {result['scene_draws']} scene updates"
                 + (f"; 3D scene error: {result['scene_error']}" if result["scene_error"] else ""))
    return "\n".join(lines) + "\n"
