"""``delta-bt eval``: the paper's study in the simulator (tasks x methods and ablations x trials),
with the results CSV, the Markdown table, the chart and, on request, the README's "Results"."""

from __future__ import annotations

import argparse
import os
import re
import tempfile
from pathlib import Path

from delta_bt.arguments import natural, positive, seconds
from delta_bt.errors import ConfigError
from delta_bt.eval.methods import ABLATIONS, METHODS, NO_ABLATION, PLANNING_ABLATIONS, TASKS, VARIATIONS, rows, tasks
from delta_bt.files import write_text_atomic

DEFAULT_PLANNER = "simulated_vlm"
#: The campaigns' command lines, one per line, kept in the results folder for the README.
COMMANDS = "commands.txt"


def _planners() -> list[str]:
    """Planners a campaign can use (replay replays one recorded conversation, not one per trial)."""
    from delta_bt.planning.backends import BACKENDS

    return [name for name in BACKENDS if name != "replay"]


def add_parser(commands) -> None:
    """Add the ``eval`` command to ``delta-bt``'s subcommands."""
    p = commands.add_parser("eval", help="the paper's study in simulation: tasks, baselines, ablations, reports",
                            description="Run the paper's study in the simulator: every trial a seeded scene "
                                        "variation through plan, compile, run and the task check.")
    p.add_argument("--task", default="all", choices=[*TASKS, "all"], help="task (default: all three)")
    p.add_argument("--variation", default="narrow", choices=list(VARIATIONS),
                   help="scene files: narrow (default: the paper's three runs as built) or wide (what the paper "
                        "varied: config/scenes/wide); give each its own --out")
    p.add_argument("--trials", type=positive, default=10, help="trials per task and row (default 10)")
    p.add_argument("--seed", type=natural, default=0, help="trial i uses scene variation SEED + i (default 0)")
    p.add_argument("--method", default="ours", choices=[*METHODS, "all"],
                   help="method; 'all' runs every row of the study (ours, its four ablations, the baselines)")
    p.add_argument("--ablation", default=NO_ABLATION, choices=[NO_ABLATION, *ABLATIONS], help="an ablation of ours")
    p.add_argument("--planner", default=DEFAULT_PLANNER, choices=_planners(),
                   help=f"planner backend of every row (default {DEFAULT_PLANNER}; openai: a real VLM)")
    p.add_argument("--planner-config", default=None, help="planners YAML for --planner openai")
    p.add_argument("--max-iterations", type=positive, default=10, help="refinement iterations (default 10)")
    p.add_argument("--max-seconds", type=seconds, default=600.0, help="execution budget per trial (s)")
    p.add_argument("--workers", type=positive, default=1, help="trials run in parallel (worker processes)")
    p.add_argument("--ray", default=None, metavar="ADDRESS",
                   help="run the trials on the Ray cluster at ADDRESS ('local': a local instance with --workers CPUs)")
    from delta_bt.eval.session import add_world_options

    add_world_options(p, stages=("segmenter",))
    p.add_argument("--out", required=True, help="results folder: results.csv (merged), results.md, results.png")
    p.add_argument("--report-only", action="store_true", help="only rewrite the reports from OUT/results.csv")
    p.add_argument("--readme", default=None, help="also rewrite the 'Results' section of this README")
    p.set_defaults(func=run)


def _writable(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe.", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ConfigError(f"cannot write results there: {exc.strerror or exc}", source=str(out), key="--out") from None


def held_variation(out: Path) -> str | None:
    """The ``--variation`` of the campaigns whose results ``out`` holds (its commands file), or None
    when it holds none: ``results.csv`` does not record it."""
    commands = out / COMMANDS
    if not commands.is_file():
        return None
    lines = [line for line in commands.read_text(encoding="utf-8").splitlines() if line.strip()]
    if not lines:
        return None
    found = re.search(r"--variation (\S+)", lines[-1])
    return found.group(1) if found else "narrow"


def _check(args: argparse.Namespace) -> list[tuple[str, str]]:
    held = held_variation(Path(args.out))
    if held is not None and held != args.variation:
        raise ConfigError(f"holds the results of --variation {held}; give --variation {args.variation} its own --out",
                          source=args.out, key="--out")
    if args.max_seconds <= 0:
        raise ConfigError(f"must be positive, got {args.max_seconds}", key="--max-seconds")
    from delta_bt.bt.perception_stack import PerceptionSpec
    from delta_bt.eval.session import OpenedWorld

    OpenedWorld(args.world)  # an unknown world or segmenter is bad input before any trial runs
    if args.segmenter is not None:
        PerceptionSpec(segmenter=args.segmenter)
    wanted = rows(args.method, args.ablation)
    planning = [a for _, a in wanted if a in PLANNING_ABLATIONS]
    if planning and args.planner == "rules":
        raise ConfigError(f"the ablation(s) {', '.join(planning)} take away the planner's refinement or search; "
                          "the rules parser makes no planning errors to recover from: use --planner simulated_vlm "
                          "or openai", key="--planner")
    return wanted


def _command(args: argparse.Namespace) -> str:
    parts = ["delta-bt eval", f"--task {args.task}", f"--method {args.method}"]
    if args.ray:
        parts.append(f"--ray {args.ray}")
    if args.ablation != NO_ABLATION:
        parts.append(f"--ablation {args.ablation}")
    if args.world != "kinematic":
        parts.append(f"--world {args.world}")
    if args.segmenter:
        parts.append(f"--segmenter {args.segmenter}")
    if args.variation != "narrow":
        parts.append(f"--variation {args.variation}")
    parts += [f"--trials {args.trials}", f"--seed {args.seed}", f"--planner {args.planner}",
              f"--workers {args.workers}", f"--out {args.out}"]
    return " ".join(parts)


def run(args: argparse.Namespace) -> int:
    """The ``eval`` command: exit 0 when the campaign ran (failed trials are results), 2 on bad input."""
    from delta_bt.eval import report

    out = Path(args.out)
    wanted = None if args.report_only else _check(args)
    readme = Path(args.readme) if args.readme else None
    if readme is not None and not readme.is_file():
        raise ConfigError("no such README to update", source=str(readme), key="--readme")
    _writable(out)
    if wanted is not None:
        from delta_bt.eval.campaign import run_campaign
        from delta_bt.eval.trial import specs

        trials = specs(tasks(args.task), wanted, args.trials, args.seed, planner=args.planner,
                       planner_config=args.planner_config, max_iterations=args.max_iterations,
                       max_seconds=args.max_seconds, world=args.world, segmenter=args.segmenter,
                       variation=args.variation)
        run_campaign(trials, out, workers=args.workers, ray_address=args.ray)
        commands = out / COMMANDS
        earlier = commands.read_text(encoding="utf-8") if commands.is_file() else ""
        write_text_atomic(commands, earlier + _command(args) + "\n")
    table, png, text = report.write_reports(out)
    print(text, end="")
    print(f"wrote {out / 'results.csv'}, {table}, {png}")
    if readme is not None:
        shown = Path(os.path.relpath(out.resolve(), readme.resolve().parent)).as_posix()
        commands = out / COMMANDS
        ran = commands.read_text(encoding="utf-8").splitlines() if commands.is_file() else []
        report.update_readme(readme, report.readme_section(out, ran, shown))
        print(f"updated the Results section of {readme}")
    return 0
