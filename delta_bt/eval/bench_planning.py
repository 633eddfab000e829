"""``delta-bt bench planning``: grounded plan search against Fast Downward and pyperplan.

Problems of 1 to 10 objects are row-stocking tasks (each object moved from the staging area to
the shelf, each in front of the previous one), the hardest of the paper's task shapes for a
classical planner. The grounded search gets the skeleton of key actions, as it does from a
planner backend; Fast Downward and pyperplan (through unified-planning) solve the same PDDL
problem from scratch. The paper tasks are planned from their scenes' instructions. The language front end (the rules
backend: parse, name resolution, skeleton and goal) is timed over the instruction corpus
``tests/planning/instructions.yaml``.
"""

from __future__ import annotations

import itertools
import statistics
import time
from pathlib import Path

from delta_bt import config
from delta_bt.errors import ConfigError, DeltaBTError, PlanningError
from delta_bt.planning.backends.base import PlanningContext
from delta_bt.planning.backends.rules import RulesBackend
from delta_bt.planning.domain import Domain, load_domain
from delta_bt.planning.problem import Problem, problem_from_scene
from delta_bt.planning.search import GroundedSearch, Step
from delta_bt.planning.translator import translate
from delta_bt.world.scene import load_scene

PAPER_TASKS = ("tight_shelf", "chemical_lab", "grocery_stocking")
#: The instruction corpus the front end is timed over (in a source checkout).
CORPUS = config.CONFIG_ROOT.parent / "tests" / "planning" / "instructions.yaml"


def read_corpus(corpus: str | None = None) -> dict[str, list[dict]]:
    """The instruction corpus (default :data:`CORPUS`): scene name -> its entries, each with ``say``.

    Raises:
        ConfigError: naming the file (and the line and key of a bad entry).
    """
    path = CORPUS if corpus is None else Path(corpus)
    if not path.is_file():
        raise ConfigError("instruction corpus not found; pass --corpus FILE (a source checkout has "
                          "tests/planning/instructions.yaml)", source=str(path))
    doc = config.read_yaml(path)
    if not isinstance(doc.data, dict):
        raise ConfigError("an instruction corpus maps scene names to lists of {say: ...}", source=str(path))
    out = {}
    for name, entries in doc.data.items():
        if name == "goals":  # the anchors of goals written once
            continue
        for i, entry in enumerate(entries if isinstance(entries, list) else []):
            if not isinstance(entry, dict) or not isinstance(entry.get("say"), str):
                raise ConfigError("an entry needs say: <instruction>", source=str(path), key=f"{name}[{i}]",
                                  line=doc.lines.get((name, i)))
        out[name] = list(entries or [])
    return out


def front_end_ms(corpus: str | None = None, repeats: int = 5) -> dict:
    """The rules backend's time per instruction (ms) over the corpus: each instruction read,
    resolved and turned into a skeleton and goal ``repeats`` times, its median kept; refusals
    count too (they are read as far as the refusal)."""
    domain, backend, per_instruction = load_domain(), RulesBackend(), []
    for name, entries in read_corpus(corpus).items():
        scene = load_scene(config.CONFIG_ROOT / "scenes" / f"{name}.yaml")
        problem = problem_from_scene(scene)
        for entry in entries:
            context = PlanningContext(entry["say"], scene, problem, domain)

            def propose(c=context):
                try:
                    return backend.propose(c, [])
                except PlanningError:
                    return None

            per_instruction.append(_median_ms(propose, repeats)[0])
    return {"parse_ms_median": round(statistics.median(per_instruction), 3),
            "parse_ms_max": round(max(per_instruction), 3), "parse_instructions": len(per_instruction)}


def row_problem(n: int) -> tuple[Problem, list[Step]]:
    """A row-stocking problem with ``n`` objects and its skeleton."""
    items = tuple(f"bottle{i}" for i in range(1, n + 1))
    init = {("home-view", "home"), ("facing", "home"), ("arm-ready",), ("handempty",)}
    init |= {("at", item, "staging_area") for item in items} | {("container", item) for item in items}
    goal = {("at", item, "shelf") for item in items} | {("in-front-of", b, a) for a, b in itertools.pairwise(items)}
    skeleton = [Step("pick", (items[0],)), Step("place", (items[0], "shelf"))]
    for a, b in itertools.pairwise(items):
        skeleton += [Step("pick", (b,)), Step("placeinfront", (b, a))]
    return Problem(f"row-{n}", items, ("home", "staging_area", "shelf"), frozenset(init), frozenset(goal)), skeleton


def _median_ms(fn, repeats: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3, result


def _classical(domain: Domain, problem: Problem, engine: str, repeats: int) -> tuple[float, int | None]:
    try:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import OneshotPlanner, get_environment
    except ImportError:
        raise DeltaBTError("the planning benchmark needs unified-planning with up-fast-downward and "
                           "up-pyperplan: pip install 'delta-bt[bench]'") from None
    get_environment().credits_stream = None
    up_problem = PDDLReader().parse_problem_string(domain.text, problem.to_pddl(domain.name))

    def solve():
        with OneshotPlanner(name=engine) as planner:
            return planner.solve(up_problem)

    ms, result = _median_ms(solve, repeats)
    return ms, (len(result.plan.actions) if result.plan is not None else None)


def run(max_objects: int = 10, repeats: int = 5, classical_repeats: int = 3, pyperplan_limit_s: float = 10.0,
        corpus: str | None = None) -> dict:
    """Measure; returns the JSON-ready figures. Pyperplan's blind-ish search grows exponentially
    with the objects: once one size takes longer than ``pyperplan_limit_s``, larger sizes are
    skipped (reported as null)."""
    domain = load_domain()
    paper = {}
    for task in PAPER_TASKS:
        scene = load_scene(config.CONFIG_ROOT / "scenes" / f"{task}.yaml")
        problem = problem_from_scene(scene)
        context = PlanningContext(scene.instruction(), scene, problem, domain)
        steps, _ = translate(domain, problem, list(RulesBackend().propose(context, []).steps))
        search = GroundedSearch(domain, problem.objects)
        paper[task] = round(_median_ms(lambda s=search, st=steps, p=problem: s.search(st, p.init), repeats)[0], 3)
    sizes = []
    slow_pyperplan = pyperplan_over = False
    for n in range(1, max_objects + 1):
        problem, skeleton = row_problem(n)
        search = GroundedSearch(domain, problem.objects)
        grounded_ms, result = _median_ms(lambda s=search, k=skeleton, p=problem: s.search(k, p.init), repeats)
        fd_ms, fd_len = _classical(domain, problem, "fast-downward", classical_repeats)
        pp_ms, pp_len = None, None
        if not pyperplan_over:
            pp_ms, pp_len = _classical(domain, problem, "pyperplan", 1 if slow_pyperplan else classical_repeats)
            slow_pyperplan = pp_ms > 1000.0
            pyperplan_over = pp_ms > pyperplan_limit_s * 1000.0
        sizes.append({"objects": n, "grounded_ms": round(grounded_ms, 3), "fast_downward_ms": round(fd_ms, 1),
                      "pyperplan_ms": None if pp_ms is None else round(pp_ms, 1), "grounded_len": len(result.plan),
                      "fast_downward_len": fd_len, "pyperplan_len": pp_len, "grounded_ok": result.ok})
    return {"paper_tasks_ms": paper, "sizes": sizes, **front_end_ms(corpus, repeats)}


def report(result: dict) -> str:
    """The figures as text, one line each."""
    lines: list[str] = []
    lines.append(f"language front end over {result['parse_instructions']} instructions, ms per instruction: "
                 f"median {result['parse_ms_median']:.2f}, max {result['parse_ms_max']:.2f}")
    lines.append("grounded search on the paper tasks (rules skeleton), median ms: "
                 + ", ".join(f"{task} {ms:.2f}" for task, ms in result["paper_tasks_ms"].items()))
    lines.append(f"{'objects':>7} {'grounded ms':>12} {'FastDownward ms':>16} {'pyperplan ms':>13} "
                 f"{'speed-up vs FD':>15}"
                 f" {'plan lengths (ours/FD/pyperplan)':>34}")
    for row in result["sizes"]:
        pp = "skipped" if row["pyperplan_ms"] is None else f"{row['pyperplan_ms']:.1f}"
        lengths = f"{row['grounded_len']}/{row['fast_downward_len']}/{row['pyperplan_len'] or '-'}"
        lines.append(f"{row['objects']:>7} {row['grounded_ms']:>12.2f} {row['fast_downward_ms']:>16.1f} {pp:>13} "
                     f"{row['fast_downward_ms'] / row['grounded_ms']:>14.0f}x {lengths:>34}")
    return "\n".join(lines) + "\n"
