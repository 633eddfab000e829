"""The ``delta-bt`` command line: a thin layer over the library.

Exit codes: 0 success, 1 a task or check that ran and failed, 2 bad input, 3 an internal error
(its traceback in a crash report file), 130 / 143 a run stopped by Ctrl-C / SIGTERM.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from delta_bt.arguments import OneLineParser, natural, output_file, positive, scale, seconds
from delta_bt.errors import ConfigError, DeltaBTError
from delta_bt.viz import options as viz_options


def _scene_show(args: argparse.Namespace) -> int:
    from delta_bt.world.scene import load_scene

    scene = load_scene(args.scene, args.seed)
    if args.json:
        print(json.dumps(scene.to_dict(), indent=2))
        return 0
    print(f"scene {scene.name} ({scene.source}, seed {scene.seed if scene.seed is not None else 'nominal'})")
    if scene.spec.task is not None:
        print(f"  task: {scene.spec.task.family}: {scene.instruction()}")
    print("  objects:")
    for obj in scene.objects.values():
        x, y, z = obj.T_world_object[:3, 3]
        liquid = obj.liquid.color(scene.colors)
        contents = f", {obj.liquid.volume_ml:.0f} mL {liquid}" if liquid else ""
        print(f"    {obj.name:<16} {obj.type:<20} {obj.model.spec.material:<11} at {obj.location:<13} "
              f"({x:.3f}, {y:.3f}, {z:.3f}){contents}")
    print("  locations: " + ", ".join(scene.locations))
    print("  fixtures:  " + ", ".join(scene.fixtures))
    return 0


def _plan(args: argparse.Namespace) -> int:
    from delta_bt.eval.plan_command import plan_command

    return plan_command(args)


def _compile(args: argparse.Namespace) -> int:
    from delta_bt.bt import yaml_io
    from delta_bt.bt.behaviours import STATE, Skill
    from delta_bt.bt.compiler import compile_plan
    from delta_bt.planning.domain import load_domain
    from delta_bt.planning.problem import problem_from_scene
    from delta_bt.planning.refine import RefinementError, plan_instruction
    from delta_bt.world.scene import load_scene

    scene = load_scene(args.scene, args.seed)
    domain = load_domain()
    try:
        outcome = plan_instruction(args.instruction, scene, args.planner, domain=domain,
                                   config=args.planner_config, replay=args.replay)
    except RefinementError as exc:
        print(f"delta-bt: planning failed: {exc}", file=sys.stderr)
        return 1
    # Skill leaves are bound to the robot's skills when the tree is run; compiling only names them.
    tree = compile_plan(outcome.plan, domain, lambda a: Skill(f"skill {a}", lambda c, n: (False, "not bound")),
                        retries=args.retries)
    tree_file = yaml_io.TreeFile(tree, args.instruction, str(args.scene), args.seed, {"trajectories": "default"},
                                 {STATE: problem_from_scene(scene).init}, goal=outcome.goal)
    if args.output:
        yaml_io.dump(tree_file, args.output)
        print(f"compiled {len(outcome.plan)} actions into {args.output}")
    else:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            print(yaml_io.dump(tree_file, Path(tmp) / "tree.yaml").read_text(), end="")
    return 0


def _run(args: argparse.Namespace) -> int:
    from delta_bt.eval.run_command import run_command

    return run_command(args)


def _export(args: argparse.Namespace) -> int:
    from delta_bt.bt.btcpp import export_tree
    from delta_bt.files import write_text_atomic
    from delta_bt.planning.domain import load_domain

    text = export_tree(args.tree, load_domain())
    if args.output:
        write_text_atomic(args.output, text)
        print(f"wrote {args.output} (BehaviorTree.CPP v4 XML)")
    else:
        print(text, end="")
    return 0


def _import(args: argparse.Namespace) -> int:
    from delta_bt.bt.btcpp import import_tree
    from delta_bt.planning.domain import load_domain

    print(f"wrote {import_tree(args.xml, args.output, load_domain())} (a delta-bt tree file)")
    return 0


def _view(args: argparse.Namespace) -> int:
    from delta_bt.viz.commands import view

    return view(args)


def _explain(args: argparse.Namespace) -> int:
    from delta_bt.planning.domain import load_domain
    from delta_bt.planning.explain import explain
    from delta_bt.planning.problem import problem_from_scene
    from delta_bt.planning.translator import parse_reply, translate
    from delta_bt.world.scene import load_scene

    scene = load_scene(args.scene, args.seed)
    domain = load_domain()
    problem = problem_from_scene(scene)
    try:
        text = Path(args.plan).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read the plan: {exc.strerror}", source=args.plan) from None
    steps, _ = translate(domain, problem, parse_reply(text))
    report = explain(domain, problem, steps)
    if args.json:
        print(json.dumps(report.to_dict(domain), indent=2))
    else:
        print("\n".join(report.lines(domain)))
    return 0 if report.failure is None else 1


def _progress(label: str):
    def show(done: int, total: int) -> None:
        print(f"\r{label}: frame {done}/{total}", end="" if done < total else "\n", file=sys.stderr, flush=True)

    return show


def _demo_record(args: argparse.Namespace) -> int:
    from delta_bt.sim.demo_recorder import record

    path = record(args.skill, args.object, args.out, seed=args.seed, progress=_progress(f"recording {args.skill}"))
    print(f"wrote a simulated {args.skill} demonstration with a {args.object} to {path}")
    return 0


def _demo_parse(args: argparse.Namespace) -> int:
    from delta_bt.skills.demo_parse import ParseConfig, parse_demonstration
    from delta_bt.skills.trajectory_db import DEFAULT_DB, TrajectoryDB, entry_from_parse
    from delta_bt.user_data import trajectory_db

    db_path = Path(args.db) if args.db else trajectory_db()
    if db_path.is_dir():
        raise ConfigError(f"{db_path} is a folder; give a database file, e.g. {db_path / 'trajectories.json'}",
                          key="--db")
    parsed = parse_demonstration(args.dir, ParseConfig(depth=args.depth), progress=_progress(f"parsing {args.dir}"))
    if parsed.skill != args.skill:
        raise ConfigError(f"the demonstration is of '{parsed.skill}', not '{args.skill}'", source=args.dir,
                          key="skill")
    # Without --db the user's own database (started from the shipped one): the installed package's
    # files are read-only defaults.
    if db_path.is_file():
        db = TrajectoryDB.load(db_path)
    else:  # a new --db starts empty; the user's own database starts as the shipped one
        db = TrajectoryDB() if args.db else TrajectoryDB.load(DEFAULT_DB)
    db.put(entry_from_parse(parsed, str(args.dir)))
    db.save(db_path)
    used = "" if args.db else (" (trees naming `trajectories: default` now use it; delete it to go back to the "
                               "shipped one)")
    print(f"{parsed.skill}: {len(parsed.object_poses)} frames, {len(parsed.times)} waypoints "
          f"(every 2 cm or 5 deg, smoothed) in the {parsed.reference} frame; saved to {db_path}{used}")
    return 0


def _mesh_add(args: argparse.Namespace) -> int:
    from delta_bt.skills.mesh_index import add_mesh

    path = add_mesh(args.file, args.name, args.category, args.material, args.scale, args.up)
    print(f"added '{args.name}' ({args.category}, {args.material}) as {path}")
    return 0


def _mesh_list(args: argparse.Namespace) -> int:
    from delta_bt.skills.mesh_index import list_meshes

    for entry in list_meshes():
        print(f"{entry.name:<20} {entry.category:<12} {entry.material:<12} {entry.source}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    import importlib

    from delta_bt.eval.benches import BENCHES

    module_name, _, options = BENCHES[args.bench]
    module = importlib.import_module(f"delta_bt.eval.{module_name}")
    kwargs = {flag[2:].replace("-", "_"): getattr(args, flag[2:].replace("-", "_")) for flag, *_ in options}
    if args.bench == "sim":
        scene = kwargs.pop("scene")
        if scene:
            kwargs["scene_path"] = scene
    result = module.run(**kwargs)
    print(json.dumps(result) if args.json else module.report(result), end="\n" if args.json else "")
    return 0


def _planner_names() -> list[str]:
    from delta_bt.planning.backends import BACKENDS

    return list(BACKENDS)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``delta-bt``."""
    parser = OneLineParser(prog="delta-bt", description="delta-bt: language-guided manipulation as behaviour trees "
                           "(DeLTa); exit 0 success, 1 a task that failed, 2 bad input, 3 an internal error")
    from delta_bt import __version__

    parser.add_argument("--version", action="version", version=f"delta-bt {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    scene = commands.add_parser("scene", help="inspect scene files").add_subparsers(dest="action", required=True)
    show = scene.add_parser("show", help="print a scene's objects, poses, materials, liquids and locations")
    show.add_argument("scene", help="scene YAML file, e.g. config/scenes/chemical_lab.yaml")
    show.add_argument("--seed", type=natural, default=None,
                      help="trial seed for the scene's variations (default: nominal)")
    show.add_argument("--json", action="store_true", help="print JSON")
    show.set_defaults(func=_scene_show)

    from delta_bt.eval.benches import BENCHES

    bench = commands.add_parser("bench", help="benchmarks that print measured figures")
    bench_kinds = bench.add_subparsers(dest="kind", required=True)
    for name, (_, text, options) in BENCHES.items():
        kind = bench_kinds.add_parser(name, help=text)
        for flag, kind_type, default, flag_help in options:
            checked = {int: natural, float: seconds}.get(kind_type, kind_type)  # no bench option is negative
            kind.add_argument(flag, type=checked, default=default, help=flag_help)
        kind.add_argument("--json", action="store_true", help="print one JSON object")
        kind.set_defaults(func=_bench, bench=name)

    plan = commands.add_parser("plan", help="turn an instruction into a grounded plan")
    plan.add_argument("instruction", help='e.g. "Can you make green liquid in the cylinder?"')
    plan.add_argument("--scene", required=True, help="scene YAML file")
    plan.add_argument("--seed", type=natural, default=None, help="trial seed of the scene (default: nominal)")
    plan.add_argument("--planner", default="rules", choices=sorted(_planner_names()), help="planner backend")
    plan.add_argument("--planner-config", default=None, help="planners YAML (default config/planners.yaml)")
    plan.add_argument("--replay", default=None, help="recorded replies (JSON Lines) for --planner replay")
    plan.add_argument("--max-iterations", type=positive, default=10, help="refinement iterations (default 10)")
    plan.add_argument("--domain", default=None, help="PDDL domain (default domains/delta.pddl)")
    plan.add_argument("--pddl-out", default=None, help="folder to write domain.pddl, problem.pddl, plan.pddl")
    plan.add_argument("--explain", action="store_true", help="on failure, show the failing action and state")
    plan.add_argument("--json", action="store_true", help="print JSON")
    plan.set_defaults(func=_plan)

    comp = commands.add_parser("compile", help="compile an instruction into a behaviour tree (YAML)")
    comp.add_argument("instruction", help='what to do, e.g. "Can you make green liquid in the cylinder?"')
    comp.add_argument("--scene", required=True, help="scene YAML file, e.g. config/scenes/chemical_lab.yaml")
    comp.add_argument("--seed", type=natural, default=None,
                      help="scene variation planned in and recorded in the tree (default: nominal)")
    comp.add_argument("--planner", default="rules", choices=sorted(_planner_names()),
                      help="planner backend (default rules: the offline parser)")
    comp.add_argument("--planner-config", default=None, help="planners YAML (default config/planners.yaml)")
    comp.add_argument("--replay", default=None, help="recorded replies (JSON Lines) for --planner replay")
    comp.add_argument("--retries", type=positive, default=3, help="attempts per action (with pose perturbations)")
    comp.add_argument("-o", "--output", default=None, help="tree file to write (default: print it)")
    comp.set_defaults(func=_compile)

    runp = commands.add_parser("run", help="run a tree file on a world's robot (default: the kinematic simulator)")
    runp.add_argument("tree", help="tree file (delta-bt compile -o writes one), e.g. trees/tight_shelf.yaml")
    runp.add_argument("--seed", type=natural, default=None, help="scene variation (default: the tree's)")
    runp.add_argument("--log", type=output_file, default=None, help="JSON Lines execution log to write")
    runp.add_argument("--json", action="store_true", help="print one JSON object")
    runp.add_argument("--real-time", action="store_true",
                      help="a simulated arm moves at its trajectories' own speed (default: as fast as computed)")
    from delta_bt.eval.session import add_world_options

    add_world_options(runp)
    viz_options.add_run_options(runp)
    runp.set_defaults(func=_run)

    export = commands.add_parser("export", help="write a tree file as BehaviorTree.CPP v4 XML")
    export.add_argument("tree", help="tree file, e.g. trees/chemical_lab.yaml")
    export.add_argument("--format", default="btcpp", choices=["btcpp"], help="btcpp: BehaviorTree.CPP v4 XML")
    export.add_argument("-o", "--output", type=output_file, default=None, help="XML file to write (default: print it)")
    export.set_defaults(func=_export)
    imp = commands.add_parser("import", help="read BehaviorTree.CPP v4 XML (as export writes it) into a tree file")
    imp.add_argument("xml", help="the XML file")
    imp.add_argument("-o", "--output", type=output_file, required=True, help="tree file (YAML) to write")
    imp.set_defaults(func=_import)

    view = commands.add_parser("view", help="replay an execution log (run --log) in the browser viewer")
    view.add_argument("log", help="a JSON Lines log written by delta-bt run --log")
    viz_options.add_serve_options(view)
    view.set_defaults(func=_view)

    why = commands.add_parser("explain", help="replay a written plan and show where it breaks")
    why.add_argument("plan", help="a text file with one action per line, e.g. 1. Pick(cola)")
    why.add_argument("--scene", required=True, help="scene YAML file")
    why.add_argument("--seed", type=natural, default=None, help="scene variation (default: nominal)")
    why.add_argument("--json", action="store_true", help="print JSON")
    why.set_defaults(func=_explain)

    demo = commands.add_parser("demo", help="record and parse skill demonstrations").add_subparsers(
        dest="action", required=True)
    rec = demo.add_parser("record", help="record a simulated human demonstration")
    rec.add_argument("--skill", required=True, choices=["pick", "place", "pour"], help="the skill demonstrated")
    rec.add_argument("--object", required=True, help="catalogue object, e.g. cola_bottle")
    rec.add_argument("--out", required=True, help="folder to write")
    rec.add_argument("--seed", type=natural, default=0, help="seed of the simulated hand's variation")
    rec.set_defaults(func=_demo_record)
    parse = demo.add_parser("parse", help="parse a demonstration folder into the trajectory database")
    parse.add_argument("dir", help="demonstration folder")
    parse.add_argument("--skill", required=True, choices=["pick", "place", "pour"],
                       help="the skill the demonstration shows (checked against the recording)")
    parse.add_argument("--db", default=None, help="trajectory database file to add to (default: the user data "
                       "folder's trajectories.json, $DELTA_BT_DATA or ~/.local/share/delta-bt; never the shipped one)")
    parse.add_argument("--depth", default="sim_learned_stereo", help="depth estimator (default: the "
                       "learned-stereo stand-in; auto: the recorded depth, else sgbm)")
    parse.set_defaults(func=_demo_parse)

    mesh = commands.add_parser("mesh", help="the mesh database").add_subparsers(dest="action", required=True)
    add = mesh.add_parser("add", help="canonicalise a mesh file (OBJ/STL/PLY/GLB) and add it")
    add.add_argument("file", help="mesh file: OBJ, STL, PLY or GLB")
    add.add_argument("--name", required=True, help="the mesh's name in the database")
    add.add_argument("--category", required=True, help="its category, e.g. bottle, beaker, cup")
    add.add_argument("--material", default="opaque", choices=["opaque", "transparent"], help="default opaque")
    add.add_argument("--scale", type=scale, default=1.0, help="metres per file unit (0.001 for millimetres)")
    add.add_argument("--up", default="z", choices=["x", "y", "z"], help="the file's up axis")
    add.set_defaults(func=_mesh_add)
    mesh.add_parser("list", help="list the meshes").set_defaults(func=_mesh_list)

    from delta_bt.eval.cli_eval import add_parser as add_eval  # the eval command lives with the evaluation
    from delta_bt.eval.train_stereo import add_parser as add_train_stereo

    add_eval(commands)
    add_train_stereo(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``delta-bt`` console script."""
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as exc:  # argparse's own exit (bad arguments: its one line; --help, --version)
            return exc.code if isinstance(exc.code, int) else 0
        return args.func(args)
    except DeltaBTError as exc:
        print(f"delta-bt: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("delta-bt: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: one line here, the traceback in a crash report
        from delta_bt.crash import report_crash

        print(report_crash(exc, sys.argv if argv is None else ["delta-bt", *argv]), file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
