"""``delta-bt bench skills``: the skill matrix, every skill on every object and place it applies to.

For each task scene, the cells are:

- **pick**: each movable object, from where it stands ("Pick up the {object}.");
- **place**: each object on each other location it fits on, its footprint within the location's
  supporting surface ("Put the {object} on the {location}.");
- **pour**: each object holding liquid into each other container whose free capacity takes it
  ("Pour the {object} into the {container}."; the cell's ``location`` names the container).

Each cell's instruction is planned by the rules backend, compiled and run on the simulated robot
(SIMULATION: the kinematic world) in scene variations ``--seed`` to ``--seed + seeds - 1``, one
whole trial each, judged by the instruction's own goal, in fresh worker processes as ``delta-bt
eval`` runs its trials. As in ``delta-bt run --seed``, the objects the plan names are those of the
scene as written (a named object whose type the variation chooses keeps its name), their poses
the variation's. A place or a pour includes the pick before it: a cell's failures name the skill
that failed, and its ``failed_seeds`` the variations to rerun. An instruction the planner refuses
in the scene as written is listed under ``refused`` with the reason, not counted. Writes a PNG
heat map and returns ``{"cells": [{scene, object, skill, location, trials, success_rate, failures,
failed_seeds}], "overall": rate, ...}``.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from delta_bt.errors import ConfigError
from delta_bt.eval.methods import NO_ABLATION, TASKS
from delta_bt.eval.trial import TrialSpec, planner_seed, run_trial
from delta_bt.text import shorten

SKILLS = ("pick", "place", "pour")
#: Characters of a failure reason kept in a cell's summary (cut at a word).
REASON_CHARS = 160


@dataclass(frozen=True)
class Cell:
    """One entry of the matrix: a skill on an object at a location (a pour's: into a container),
    asked by ``instruction``."""

    scene: str
    object: str
    skill: str
    location: str
    instruction: str


def _words(name: str) -> str:
    return name.replace("_", " ")


def phrase(name: str, names) -> str:
    """How an instruction names the object ``name`` among ``names``: its name's words, or, when
    another's name is it numbered (``cola_bottle`` beside ``cola_bottle_2``), "first" and them."""
    numbered = any(other.startswith(f"{name}_") and other[len(name) + 1:].isdigit() for other in names)
    return f"first {_words(name)}" if numbered else _words(name)


def fits(radius: float, surface: tuple[float, ...]) -> bool:
    """An object of footprint ``radius`` (m) fits on a location whose supporting surface's
    horizontal extent is ``surface`` (m, m; a disc's diameter twice): its footprint's diameter
    within the surface's shorter side, so that it can stand there whole."""
    return 2.0 * radius <= min(surface[:2])


def cells_of(task: str, skills=SKILLS) -> list[Cell]:
    """The cells of the task scene ``task`` (as written, nominal variation) for ``skills``."""
    from delta_bt.world.facts import planning_locations
    from delta_bt.world.scene import load_scene

    scene = load_scene(TASKS[task])
    out: list[Cell] = []
    objects = sorted(scene.objects.values(), key=lambda o: o.name)
    names = [o.name for o in objects]
    for obj in objects:
        it = phrase(obj.name, names)
        if "pick" in skills:
            out.append(Cell(task, obj.name, "pick", obj.location, f"Pick up the {it}."))
        if "place" in skills:
            for name in (n for n in planning_locations(scene) if n in scene.locations):
                surface = scene.fixtures[scene.locations[name].fixture].box_size
                if name != obj.location and fits(obj.model.footprint_radius, surface):
                    out.append(Cell(task, obj.name, "place", name, f"Put the {it} on the {_words(name)}."))
        if "pour" in skills and obj.liquid.volume_ml > 0:
            for other in objects:
                room = other.model.capacity_ml - other.liquid.volume_ml if other.model.has_opening else 0.0
                if other.name != obj.name and room >= obj.liquid.volume_ml:
                    out.append(Cell(task, obj.name, "pour", other.name,
                                    f"Pour the {it} into the {phrase(other.name, names)}."))
    return out


def _refusal(cell: Cell) -> str:
    """Why the rules planner refuses ``cell``'s instruction in its scene as written ('' if it plans)."""
    from delta_bt.errors import PlanningError
    from delta_bt.planning.backends import make_backend
    from delta_bt.planning.refine import plan_instruction
    from delta_bt.world.scene import load_scene

    try:
        plan_instruction(cell.instruction, load_scene(TASKS[cell.scene]), make_backend("rules"), max_iterations=1)
    except PlanningError as exc:  # a RefinementError too
        return str(exc)
    return ""


def summarise_failures(records) -> dict[str, int]:
    """Failed trials counted by "category at node: reason" (the reason cut at a word), most first."""
    counts = Counter(f"{r.failure_category} at {r.failure_node}: {shorten(r.failure_reason, REASON_CHARS)}"
                     for r in records if not r.success)
    return dict(counts.most_common())


def run(seeds: int = 10, seed: int = 5000, scene: str = "all", skill: str = "all", workers: int = 2,
        max_seconds: float = 600.0, plot_path: str = "skills.png", trial_fn=run_trial) -> dict:
    """Measure the matrix (each trial with ``trial_fn``, a whole trial by default); returns the
    JSON-ready figures and writes the heat map to ``plot_path``."""
    from delta_bt.eval.campaign import run_local

    if scene != "all" and scene not in TASKS:
        raise ConfigError(f"--scene: unknown scene '{scene}'; valid: all, {', '.join(TASKS)}")
    if skill != "all" and skill not in SKILLS:
        raise ConfigError(f"--skill: unknown skill '{skill}'; valid: all, {', '.join(SKILLS)}")
    tasks = list(TASKS) if scene == "all" else [scene]
    skills = SKILLS if skill == "all" else (skill,)
    cells, refused = [], []
    for task in tasks:
        for cell in cells_of(task, skills):
            why = _refusal(cell)
            if why:
                refused.append({"scene": cell.scene, "instruction": cell.instruction, "reason": why})
            else:
                cells.append(cell)
    seeds_used = list(range(seed, seed + seeds))
    specs, owners = [], []
    for index, cell in enumerate(cells):
        for s in seeds_used:
            specs.append(TrialSpec(cell.scene, "ours", NO_ABLATION, len(specs), s, planner="rules",
                                   planner_seed=planner_seed(cell.scene, s), max_seconds=max_seconds,
                                   instruction=cell.instruction))
            owners.append(index)
    records: list = [None] * len(specs)

    def done(index: int, record) -> None:
        records[index] = record

    run_local(specs, workers, done, trial_fn)
    rows = []
    for index, cell in enumerate(cells):
        mine = [r for r, owner in zip(records, owners) if owner == index]
        rows.append({"scene": cell.scene, "object": cell.object, "skill": cell.skill, "location": cell.location,
                     "instruction": cell.instruction, "trials": len(mine),
                     "success_rate": round(sum(r.success for r in mine) / len(mine), 4) if mine else None,
                     "failures": summarise_failures(mine),
                     "failed_seeds": [r.seed for r in mine if not r.success],
                     "seconds_median": _median([r.total_s for r in mine])})
    trials = sum(row["trials"] for row in rows)
    successes = sum(r.success for r in records)
    result = {"seeds": seeds_used, "cells": rows, "refused": refused, "trials": trials,
              "overall": round(successes / trials, 4) if trials else None,
              "lowest_cell": min((r["success_rate"] for r in rows if r["trials"]), default=None)}
    result["plot"] = str(plot(result, plot_path)) if rows else None
    return result


def _into(skill: str) -> str:
    return "into " if skill == "pour" else ""


def _median(values: list[float]) -> float | None:
    if not values:
        return None
    ordered = sorted(values)
    mid = len(ordered) // 2
    return round(ordered[mid] if len(ordered) % 2 else (ordered[mid - 1] + ordered[mid]) / 2, 1)


def plot(result: dict, path: str | Path) -> Path:
    """The matrix as a PNG heat map: a row per scene and object, a column per skill and location."""
    import numpy as np
    from matplotlib.figure import Figure

    from delta_bt.eval.report import save_png

    rows = sorted({(c["scene"], c["object"]) for c in result["cells"]})
    cols = sorted({(c["skill"], c["location"]) for c in result["cells"]}, key=lambda k: (SKILLS.index(k[0]), k[1]))
    grid = np.full((len(rows), len(cols)), np.nan)
    for c in result["cells"]:
        if c["success_rate"] is not None:
            grid[rows.index((c["scene"], c["object"])), cols.index((c["skill"], c["location"]))] = c["success_rate"]
    fig = Figure(figsize=(2.0 + 1.1 * len(cols), 1.2 + 0.38 * len(rows)), dpi=120)
    ax = fig.subplots()
    image = ax.imshow(100 * grid, cmap="RdYlGn", vmin=0, vmax=100, aspect="auto")
    for (i, j), value in np.ndenumerate(grid):
        if not np.isnan(value):
            ax.text(j, i, f"{100 * value:.0f}", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(len(cols)), [f"{s}\n{_into(s)}{_words(loc)}" for s, loc in cols], fontsize=8)
    ax.set_yticks(range(len(rows)), [f"{_words(s)}: {_words(o)}" for s, o in rows], fontsize=8)
    fig.colorbar(image, ax=ax, label="success (%)")
    seeds = result["seeds"]
    ax.set_title(f"skill matrix, seeds {seeds[0]}-{seeds[-1]}, overall "
                 f"{100 * (result['overall'] or 0):.0f} % of {result['trials']} trials", fontsize=9)
    fig.tight_layout()
    return save_png(fig, path)


def report(result: dict) -> str:
    """A line per cell (with its failures), the refused instructions, then the overall rate."""
    seeds = result["seeds"]
    lines = [f"skill matrix on the simulated robot, scene variations {seeds[0]}-{seeds[-1]}:"]
    for c in result["cells"]:
        rate = "no trial" if c["success_rate"] is None else f"{100 * c['success_rate']:.0f} % of {c['trials']}"
        lines.append(f"  [{c['scene']}] {c['skill']} {c['object']} {_into(c['skill']) or 'at '}{c['location']}: {rate}")
        lines += [f"      {n} x {why}" for why, n in c["failures"].items()]
        if c["failed_seeds"]:
            lines.append(f"      failed at seeds {', '.join(map(str, c['failed_seeds']))}")
    lines += [f"  refused: [{r['scene']}] {r['instruction']} ({r['reason']})" for r in result["refused"]]
    overall = "no trial" if result["overall"] is None else f"{100 * result['overall']:.1f} %"
    lowest = "-" if result["lowest_cell"] is None else f"{100 * result['lowest_cell']:.0f} %"
    lines.append(f"overall: {overall} of {result['trials']} trials; lowest cell: {lowest}")
    if result.get("plot"):
        lines.append(f"heat map: {result['plot']}")
    return "\n".join(lines) + "\n"
