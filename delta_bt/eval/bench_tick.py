"""``delta-bt bench tick``: per-tick cost of the compiled trees against bare py_trees trees.

For each paper task the compiled tree runs until its first skill is working (a tick then walks
the guard, the retry and the running skill, as the executive's ticks do while a skill works);
a bare py_trees tree of the same shape (memory sequences, ``Success`` for guards and effects,
``Retry``, a ``Running`` leaf for each skill) is ticked the same way. Both are timed over many
ticks in one run; the ratio is reported.
"""

from __future__ import annotations

import statistics
import threading
import time

import py_trees
from py_trees.common import Access

from delta_bt import config
from delta_bt.bt.behaviours import STATE, Skill
from delta_bt.bt.compiler import compile_plan
from delta_bt.bt.yaml_io import to_data
from delta_bt.planning.domain import load_domain
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.world.scene import load_scene

TASKS = ("tight_shelf", "chemical_lab", "grocery_stocking")


def _bare(data: dict) -> py_trees.behaviour.Behaviour:
    kind = data["type"]
    if kind == "sequence":
        return py_trees.composites.Sequence(data["name"], memory=True, children=[_bare(c) for c in data["children"]])
    if kind == "retry":
        return py_trees.decorators.Retry("retry", _bare(data["child"]), data["attempts"])
    if kind == "skill":
        return py_trees.behaviours.Running("skill")
    return py_trees.behaviours.Success(kind)


def _time_ticks(tree, ticks: int) -> float:
    tree.tick_once()  # reach the running leaf
    times = []
    for _ in range(ticks):
        t0 = time.perf_counter()
        tree.tick_once()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run(ticks: int = 2000) -> dict:
    """Measure; returns the JSON-ready figures."""
    domain = load_domain()
    block = threading.Event()
    rows = {}
    for task in TASKS:
        scene = load_scene(config.CONFIG_ROOT / "scenes" / f"{task}.yaml")
        plan = plan_instruction(scene.instruction(), scene, domain=domain).plan
        py_trees.blackboard.Blackboard.clear()
        board = py_trees.blackboard.Client(name="bench")
        board.register_key(STATE, access=Access.WRITE)
        board.set(STATE, problem_from_scene(scene).init)
        compiled = compile_plan(plan, domain, lambda a: Skill(f"skill {a}", lambda c, n: (block.wait(60), "")))
        compiled.setup_with_descendants()
        bare = _bare(to_data(compiled))
        nodes = len(list(compiled.iterate()))
        ours, theirs = _time_ticks(compiled, ticks), _time_ticks(bare, ticks)
        rows[task] = {"nodes": nodes, "tick_us_median": round(ours * 1e6, 2),
                      "bare_tick_us_median": round(theirs * 1e6, 2), "ratio": round(ours / theirs, 3)}
        compiled.stop(py_trees.common.Status.INVALID)
    block.set()
    py_trees.blackboard.Blackboard.clear()
    ratio = max(r["ratio"] for r in rows.values())
    return {"ratio_vs_bare_py_trees": ratio, "tasks": rows}


def report(result: dict) -> str:
    """The figures as text, one line each."""
    lines: list[str] = []
    for task, row in result["tasks"].items():
        lines.append(f"{task}: {row['nodes']} nodes, tick median {row['tick_us_median']} us against "
                     f"{row['bare_tick_us_median']} us for a bare py_trees tree of the same shape: {row['ratio']}x")
    lines.append(f"worst ratio: {result['ratio_vs_bare_py_trees']}x")
    return "\n".join(lines) + "\n"
