"""``delta-bt bench instructions``: the corpus's sample of instructions run on the simulated robot.

The entries of the instruction corpus (``tests/planning/instructions.yaml``) marked ``run: true``
are each planned by the rules backend, compiled and run in their scene (variation ``--seed``),
with the default perception stack, and judged by their own goal; one trial each, in fresh worker
processes, as ``delta-bt eval`` runs its trials. It measures how the skills carry over to
instructions other than the paper's three.
"""

from __future__ import annotations

from delta_bt.errors import ConfigError
from delta_bt.eval.bench_planning import read_corpus
from delta_bt.eval.campaign import run_local
from delta_bt.eval.methods import TASKS
from delta_bt.eval.trial import TrialSpec, planner_seed, run_trial


def sample(corpus: str | None = None) -> list[tuple[str, str]]:
    """The (scene, instruction) pairs the corpus marks ``run: true``, in its order."""
    pairs = [(scene, entry["say"]) for scene, entries in read_corpus(corpus).items() for entry in entries
             if entry.get("run")]
    for scene, say in pairs:
        if scene not in TASKS:
            raise ConfigError(f"'{say}' is marked run: true in scene '{scene}', which is not a task scene; "
                              f"known: {', '.join(TASKS)}")
    return pairs


def run(corpus: str | None = None, seed: int = 0, workers: int = 2, max_seconds: float = 600.0,
        trial_fn=run_trial) -> dict:
    """Run the sample (each with ``trial_fn``, a whole trial by default); returns the JSON-ready
    figures (one row per instruction)."""
    pairs = sample(corpus)
    specs = [TrialSpec(scene, "ours", "none", i, seed, planner="rules", planner_seed=planner_seed(scene, seed),
                       max_seconds=max_seconds, instruction=say) for i, (scene, say) in enumerate(pairs)]
    rows: list[dict] = [{} for _ in specs]

    def done(index: int, record) -> None:
        rows[index] = {"scene": record.task, "instruction": pairs[index][1], "success": record.success,
                       "category": record.failure_category, "node": record.failure_node,
                       "reason": record.failure_reason, "seconds": round(record.total_s, 1)}

    run_local(specs, workers, done, trial_fn)
    return {"seed": seed, "runs": rows, "succeeded": sum(r["success"] for r in rows), "total": len(rows)}


def report(result: dict) -> str:
    """One line per instruction, then the count."""
    lines = [f"instructions of the corpus's sample on the simulated robot, scene variation {result['seed']}:"]
    for row in result["runs"]:
        verdict = "ok" if row["success"] else f"FAILED ({row['category']}) at {row['node']}: {row['reason'][:160]}"
        lines.append(f"  [{row['scene']}] {row['instruction']} -> {verdict} ({row['seconds']:.0f} s)")
    lines.append(f"succeeded: {result['succeeded']} of {result['total']}")
    return "\n".join(lines) + "\n"
