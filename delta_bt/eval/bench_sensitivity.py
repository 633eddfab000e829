"""``delta-bt bench sensitivity``: task success of the three tasks against the scale of the
learned-stereo stand-in's calibrated error model (0, 0.5, 1, 2 and 4 times ``config/perception.yaml``'s
``learned_stereo``; 0 is the image-based reconstruction alone).

Each point is ``--trials`` whole trials of ``ours`` (the default stack otherwise) with the rules
planner, on scene variations ``--seed`` to ``--seed + trials - 1``: the same variations at every
scale, so the curve shows what the depth error alone costs. Trials run in fresh processes
(``--workers`` at a time). Writes a PNG plot and returns ``{"scales": [...], "tasks": {task:
[success rate per scale]}}`` (with the trial count, the seeds and the plot's path).
"""

from __future__ import annotations

from pathlib import Path

from delta_bt.eval.methods import NO_ABLATION, TASKS
from delta_bt.eval.trial import TrialSpec, planner_seed
from delta_bt.text import shorten

SCALES = (0.0, 0.5, 1.0, 2.0, 4.0)


def specs(trials: int, seed: int, scales=SCALES) -> list[TrialSpec]:
    """The trials of the benchmark: every task, scale and seed."""
    return [TrialSpec(task, "ours", NO_ABLATION, i, seed + i, planner="rules",
                      planner_seed=planner_seed(task, seed + i), depth_error_scale=scale)
            for task in TASKS for scale in scales for i in range(trials)]


def plot(result: dict, path: str | Path) -> Path:
    """The success-rate curves as a PNG."""
    from matplotlib.figure import Figure

    from delta_bt.eval.report import save_png

    fig = Figure(figsize=(6, 4), dpi=120)
    ax = fig.subplots()
    for task, rates in result["tasks"].items():
        ax.plot(result["scales"], [100 * r for r in rates], marker="o", label=task.replace("_", " "))
    ax.set_xlabel("learned-stereo error scale (x the calibrated model)")
    ax.set_ylabel("task success (%)")
    ax.set_ylim(-5, 105)
    ax.set_xticks(result["scales"])
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"{result['trials']} trials per point, seeds {result['seed']}-{result['seed'] + result['trials'] - 1}")
    fig.tight_layout()
    return save_png(fig, path)


def run(trials: int = 3, seed: int = 2000, workers: int = 2, plot_path: str = "sensitivity.png") -> dict:
    """Measure; returns the JSON-ready figures."""
    from delta_bt.errors import ConfigError
    from delta_bt.eval.campaign import run_local

    for name, value in (("--trials", trials), ("--workers", workers)):
        if value < 1:
            raise ConfigError(f"must be at least 1, got {value}", key=name)
    todo = specs(trials, seed)
    records = {}
    run_local(todo, workers, lambda index, record: records.__setitem__(index, record))
    tasks = {task: [] for task in TASKS}
    failures = {task: [] for task in TASKS}
    for task in TASKS:
        for scale in SCALES:
            mine = [records[i] for i, s in enumerate(todo) if s.task == task and s.depth_error_scale == scale]
            tasks[task].append(round(sum(r.success for r in mine) / len(mine), 3))
            failures[task].append([f"{r.seed}: {r.failure_category} {shorten(r.failure_reason, 120)}" for r in mine
                                   if not r.success])
    result = {"scales": list(SCALES), "tasks": tasks, "trials": trials, "seed": seed, "failures": failures}
    result["plot"] = str(plot(result, plot_path))
    return result


def report(result: dict) -> str:
    """The figures as text."""
    head = "scale      " + "".join(f"{s:>7g}" for s in result["scales"])
    lines = [f"task success against the learned-stereo error scale ({result['trials']} trials per point, "
             f"seeds {result['seed']}-{result['seed'] + result['trials'] - 1}, rules planner)", head]
    for task, rates in result["tasks"].items():
        lines.append(f"{task:<11}" + "".join(f"{100 * r:>6.0f}%" for r in rates))
    lines.append(f"plot: {result['plot']}")
    return "\n".join(lines) + "\n"
