"""The ``delta-bt`` command line: a thin layer over the library.

Exit codes: 0 success, 1 a task or check that ran and failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

from delta_bt.errors import DeltaBTError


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


def _bench_sim(args: argparse.Namespace) -> int:
    from delta_bt.eval import bench_sim

    result = bench_sim.run(args.scene or bench_sim.DEFAULT_SCENE, checks=args.checks, executions=args.executions)
    if args.json:
        print(json.dumps(result))
    else:
        print(f"collision check (robot vs {result['scene']} world + self), median: "
              f"{result['collision_check_us_median']:.1f} us over {result['checks']} checks")
        print(f"execute a 2 s trajectory ({result['checked_states_per_2s_trajectory']} checked states), median: "
              f"{result['execute_2s_ms_median']:.2f} ms over {result['executions']} runs")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from delta_bt.eval import demo

    return demo.main(args.seed)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``delta-bt``."""
    parser = argparse.ArgumentParser(prog="delta-bt", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)

    scene = commands.add_parser("scene", help="inspect scene files").add_subparsers(dest="action", required=True)
    show = scene.add_parser("show", help="print a scene's objects, poses, materials, liquids and locations")
    show.add_argument("scene", help="scene YAML file, e.g. config/scenes/chemical_lab.yaml")
    show.add_argument("--seed", type=int, default=None, help="trial seed for the scene's variations (default: nominal)")
    show.add_argument("--json", action="store_true", help="print JSON")
    show.set_defaults(func=_scene_show)

    bench = commands.add_parser("bench", help="benchmarks that print measured figures")
    bench_kinds = bench.add_subparsers(dest="kind", required=True)
    sim = bench_kinds.add_parser("sim", help="simulator: collision check and 2 s trajectory execution")
    sim.add_argument("--scene", default=None, help="scene YAML (default: chemical_lab)")
    sim.add_argument("--checks", type=int, default=2000)
    sim.add_argument("--executions", type=int, default=15)
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.set_defaults(func=_bench_sim)

    demo = commands.add_parser("demo", help="run a hand-scripted chemical-lab task in the simulator")
    demo.add_argument("--seed", type=int, default=None, help="trial seed of the scene (default: nominal)")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``delta-bt`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except DeltaBTError as exc:
        print(f"delta-bt: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("delta-bt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
