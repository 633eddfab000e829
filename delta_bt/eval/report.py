"""Reports of a campaign's ``results.csv``: a Markdown table laid out like the paper's Table I, the
failure breakdown and stage times, a bar chart of success rates with failure breakdown (PNG), and
the README's "Results" section."""

from __future__ import annotations

import io
import statistics
import textwrap
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from delta_bt.errors import ConfigError
from delta_bt.eval.campaign import RESULTS, read_rows
from delta_bt.eval.methods import NO_ABLATION, PAPER, STUDY, TASKS, label, setup_for
from delta_bt.eval.outcome import CATEGORIES
from delta_bt.files import write_bytes_atomic, write_text_atomic

TASK_TITLES = {"tight_shelf": "Task 1: tight shelf", "chemical_lab": "Task 2: chemical lab",
               "grocery_stocking": "Task 3: grocery stocking"}
COLORS = {"success": "#4c9a2a", "planning": "#4c73c7", "perception": "#e57c25", "motion": "#c7a04c",
          "execution": "#c0392b", "task": "#7f8c8d", "spill": "#8e5ea2"}
HEADING = "## Results"


@dataclass
class Cell:
    """One row's trials on one task."""

    trials: int = 0
    successes: int = 0
    failures: Counter = field(default_factory=Counter)
    times: dict = field(default_factory=lambda: {"plan_s": [], "perception_s": [], "motion_s": [], "execute_s": []})
    iterations: list = field(default_factory=list)

    def rate(self) -> float:
        """Success rate (%)."""
        return 100.0 * self.successes / self.trials if self.trials else 0.0


def summarise(rows: list[dict]) -> tuple[dict, str]:
    """``{(method, ablation, planner): {task: Cell}}`` in the study's order, and the planner most
    rows used (row labels name the planner only where it differs)."""
    order = {pair: i for i, pair in enumerate(STUDY)}
    cells: dict = {}
    for row in sorted(rows, key=lambda r: (order.get((r["method"], r["ablation"]), len(order)), r["planner"])):
        cell = cells.setdefault((row["method"], row["ablation"], row["planner"]), {}).setdefault(row["task"], Cell())
        cell.trials += 1
        if row["success"] in (True, "True"):
            cell.successes += 1
        else:
            cell.failures[row["failure_category"]] += 1
        for key in cell.times:
            cell.times[key].append(float(row[key]))
        cell.iterations.append(int(row["vlm_iterations"]))
    planners = Counter(row["planner"] for row in rows)
    return cells, planners.most_common(1)[0][0] if planners else ""


def _mark(value, default, name: str | None = None) -> str:
    return "✓" if value == default else (name if name is not None else str(value))


def markdown(rows: list[dict]) -> str:
    """The tables: success rates (Table I's layout), failure breakdown, median stage times."""
    cells, usual = summarise(rows)
    tasks = [t for t in TASKS if any(t in by_task for by_task in cells.values())]
    out = [f"Success rate per task (successful / trials); planner: {usual}, unless the row names another. "
           "Paper: the real-world rates of Table I (Task 1/2/3).", "",
           "| Method | Depth | 6D pose | Collision checking | Plan refinement | Plan search | "
           + " | ".join(TASK_TITLES[t] for t in tasks) + " | Paper |",
           "|---" * (7 + len(tasks)) + "|"]
    for (method, ablation, planner), by_task in cells.items():
        setup = setup_for(method, ablation)
        name = label(method, ablation, planner, usual)
        rates = [f"{by_task[t].rate():.0f} % ({by_task[t].successes}/{by_task[t].trials})" if t in by_task else "–"
                 for t in tasks]
        paper = "/".join(str(v) for v in PAPER[(method, ablation)]) if (method, ablation) in PAPER else "–"
        bold = (method, ablation) == ("ours", NO_ABLATION)
        out.append("| " + " | ".join([
            f"**{name}**" if bold else name, _mark(setup.depth, "sim_learned_stereo"), _mark(setup.pose, "default"),
            "✓" if setup.collision_checking else "", "✓" if setup.refinement else "", "✓" if setup.search else "",
            *rates, paper]) + " |")
    out += ["", "Failures by category (trials):", "",
            "| Method | " + " | ".join(TASK_TITLES[t] for t in tasks) + " |", "|---" * (1 + len(tasks)) + "|"]
    for (method, ablation, planner), by_task in cells.items():
        parts = []
        for t in tasks:
            counts = by_task[t].failures if t in by_task else Counter()
            parts.append(", ".join(f"{c} {counts[c]}" for c in CATEGORIES if counts[c]) or "–")
        out.append(f"| {label(method, ablation, planner, usual)} | " + " | ".join(parts) + " |")
    out += ["", "Median time per stage (s: planning / perception / motion / whole run) and mean planner "
            "iterations:", "", "| Method | " + " | ".join(TASK_TITLES[t] for t in tasks) + " |",
            "|---" * (1 + len(tasks)) + "|"]
    for (method, ablation, planner), by_task in cells.items():
        parts = []
        for t in tasks:
            if t not in by_task:
                parts.append("–")
                continue
            c = by_task[t]
            times = " / ".join(f"{statistics.median(c.times[k]):.1f}" for k in c.times)
            parts.append(f"{times}; {statistics.mean(c.iterations):.1f} it.")
        out.append(f"| {label(method, ablation, planner, usual)} | " + " | ".join(parts) + " |")
    return "\n".join(out) + "\n"


def save_png(figure, path: str | Path) -> Path:
    """Write the matplotlib ``figure`` to ``path`` as a PNG (its folder made, the file replaced whole)."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, buffer.getvalue())
    return path


def chart(rows: list[dict]) -> bytes:
    """A PNG: per task, one stacked bar per row: the share of trials that succeeded and of each
    failure category."""
    from matplotlib.figure import Figure

    cells, usual = summarise(rows)
    tasks = [t for t in TASKS if any(t in by_task for by_task in cells.values())]
    figure = Figure(figsize=(1.6 + 3.6 * max(len(tasks), 1), 4.8), layout="constrained")
    axes = figure.subplots(1, max(len(tasks), 1), sharey=True, squeeze=False)[0]
    names = [label(m, a, p, usual) for m, a, p in cells]
    for ax, task in zip(axes, tasks):
        bottoms = [0.0] * len(cells)
        for part in ("success", *CATEGORIES):
            heights = []
            for by_task in cells.values():
                c = by_task.get(task, Cell())
                count = c.successes if part == "success" else c.failures[part]
                heights.append(100.0 * count / c.trials if c.trials else 0.0)
            ax.bar(range(len(cells)), heights, bottom=bottoms, color=COLORS[part], width=0.7,
                   label=part if part == "success" else f"failed: {part}")
            bottoms = [b + h for b, h in zip(bottoms, heights)]
        trials = max((by_task[task].trials for by_task in cells.values() if task in by_task), default=0)
        ax.set_title(f"{TASK_TITLES[task]} ({trials} trials)", fontsize=10)
        ax.set_xticks(range(len(cells)), names, rotation=35, ha="right", fontsize=8)
        ax.set_ylim(0, 100)
    axes[0].set_ylabel("trials (%)")
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside right upper", fontsize=8, frameon=False)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()


def write_reports(out: str | Path) -> tuple[Path, Path, str]:
    """Write ``results.md`` and ``results.png`` next to ``results.csv`` in ``out``.

    Returns:
        The two paths and the Markdown text.
    """
    out = Path(out)
    rows = read_rows(out / RESULTS)
    if not rows:
        raise ConfigError("no results to report: run delta-bt eval with this --out first", source=str(out / RESULTS))
    text = markdown(rows)
    table = write_text_atomic(out / "results.md", "# delta-bt eval results\n\n" + text)
    png = write_bytes_atomic(out / "results.png", chart(rows))
    return table, png, text


def readme_section(out: str | Path, commands: list[str], shown: str | None = None) -> str:
    """The README's "Results" section from the results in ``out``; ``commands`` are the campaigns
    that produced them, ``shown`` is ``out`` as the README names it (relative to the README)."""
    out = Path(out)
    shown = shown if shown is not None else out.as_posix()
    rows = read_rows(out / RESULTS)
    if not rows:
        raise ConfigError("no results to report", source=str(out / RESULTS))
    trials = Counter((r["task"], r["method"], r["ablation"], r["planner"]) for r in rows)
    ran = "\n".join(commands) if commands else "(the commands were not recorded)"
    low, high = min(trials.values()), max(trials.values())
    intro = textwrap.fill(
        "Measured in the kinematic simulator (simulation, not the paper's real robot), "
        f"{low if low == high else f'{low} to {high}'} seeded trial(s) per task and row, each a variation of "
        "object instances and poses with the paper's instruction, through the whole pipeline (plan, compile, run, "
        "task check). The planner `simulated_vlm` is a seeded model of a VLM's planning errors "
        "(`delta_bt/planning/backends/simulated_vlm.py`), not a language model. Perception runs from the "
        "simulated camera's images through simulated stand-ins with calibrated error models (learned stereo, "
        "open-vocabulary segmentation) and the mesh database's reconstructions; see \"What is simulated\". "
        "Produced by:", width=100)
    return "\n".join([
        HEADING, "",
        f"<!-- generated by `delta-bt eval --report-only --out {shown} --readme README.md`; do not edit -->", "",
        intro, "",
        f"```sh\n{ran}\n```", "",
        markdown(rows).rstrip(), "",
        f"![success rates and failure breakdown]({shown}/results.png)", "",
        f"Per-trial results (seed, failure node and reason, stage times, planner iterations): `{shown}/{RESULTS}`.",
        ""])


def update_readme(readme: str | Path, section: str) -> Path:
    """Replace the README's "Results" section (up to the next ``## `` heading) with ``section``, or
    insert it before "## Commands" (else at the end)."""
    readme = Path(readme)
    try:
        text = readme.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read the README: {exc.strerror}", source=str(readme)) from None
    lines = text.splitlines(keepends=True)
    start = next((i for i, line in enumerate(lines) if line.rstrip() == HEADING), None)
    block = [section if section.endswith("\n") else section + "\n", "\n"]
    if start is None:
        start = end = next((i for i, line in enumerate(lines) if line.rstrip() == "## Commands"), len(lines))
    else:
        end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    return write_text_atomic(readme, "".join([*lines[:start], *block, *lines[end:]]))
