"""Running a tree file on a world's robot: bind the skills, tick, replan on failure.

The world comes from a backend (:mod:`delta_bt.world.backends`; ``--world``): the executive and
its skills get the arm, gripper and camera of :mod:`delta_bt.world.interfaces` and nothing of a
simulator's truth. Whoever opens a simulated world (``delta-bt run``, evaluation) keeps its truth
handle for the task check.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import py_trees
from py_trees.common import Access, Status

from delta_bt import config
from delta_bt.bt import yaml_io
from delta_bt.bt.behaviours import STATE, Skill, check_keys
from delta_bt.bt.belief import observed_state
from delta_bt.bt.compiler import compile_plan
from delta_bt.bt.log_codec import SnapshotWriter
from delta_bt.bt.perception_stack import PerceptionSpec, build_stack
from delta_bt.bt.replan import ReplanningExecutive
from delta_bt.bt.robot_skills import RobotSkills
from delta_bt.bt.run_end import Halt, end_record, halt
from delta_bt.bt.snapshot import Snapshotter, log_header
from delta_bt.cancel import StopRequest
from delta_bt.errors import ConfigError, PlanningError
from delta_bt.planning.domain import load_domain
from delta_bt.planning.problem import problem_from_scene
from delta_bt.planning.refine import plan_instruction
from delta_bt.skills.trajectory_db import TrajectoryDB, run_default
from delta_bt.user_data import resolve
from delta_bt.world.backends import DEFAULT_WORLD, open_world
from delta_bt.world.interfaces import World
from delta_bt.world.robot_state import RobotState
from delta_bt.world.scene import Scene, load_scene

TICK_PERIOD = 0.01  # s


@dataclass
class RunResult:
    """What a run did: the final tree status, the failing node and reason, the scene (the task's
    description) and the robot's skills."""

    status: Status
    failure: str
    seconds: float
    scene: Scene
    skills: RobotSkills
    ticks: int = 0
    replans: int = 0
    failed_leaf: str = ""  # "path / to / leaf: feedback" of the last failure
    goal: frozenset = frozenset()  # the instruction's goal atoms, as the tree file records them
    halted: Halt | None = None  # how the run was halted (a stop request, Ctrl-C), if it was


def _robot_state(atoms: frozenset) -> RobotState:
    facing = next((a[1] for a in atoms if a[0] == "facing"), "home")
    held = next((a[1] for a in atoms if a[0] == "holding"), None)
    picked = next((a[2] for a in atoms if a[0] == "picked-from" and a[1] == held), None)
    return RobotState(facing=facing, held=held, picked_from=picked, arm_ready=("arm-ready",) in atoms)


def _named(header: dict) -> set[str] | None:
    """The objects a tree file's initial state places (``at`` atoms), read before the file is
    validated (a malformed state is reported by the loader); None when it names none."""
    blackboard = header.get("blackboard")
    state = blackboard.get(STATE) if isinstance(blackboard, dict) else None
    if not isinstance(state, list):
        return None
    return {atom[1] for atom in state if isinstance(atom, list) and len(atom) == 3 and atom[0] == "at"} or None


def _check_objects(scene, path: str | Path) -> None:
    """A tree naming objects its scene could not place (the names its variation was bound to, from
    :func:`_named`) cannot run: say so before the first tick, rather than let a guard fail on them."""
    missing = sorted(set(scene.bound or ()) - set(scene.objects))
    if missing:
        instruction = scene.instruction() if scene.spec.task is not None else "INSTRUCTION"
        variation = "nominal variation" if scene.seed is None else f"variation of seed {scene.seed}"
        raise ConfigError(
            f"the tree was compiled for {', '.join(missing)}, which the {variation} of scene {scene.name} "
            f"does not hold (it holds {', '.join(sorted(scene.objects))}); compile a tree for it: "
            f"delta-bt compile \"{instruction}\" --scene {scene.source}"
            + (f" --seed {scene.seed}" if scene.seed is not None else ""),
            source=str(path), key=f"blackboard.{STATE}")


def _trajectories(header: dict, path: str | Path) -> Path:
    """The trajectory database a tree file names (``databases: {trajectories: default | PATH}``):
    ``default`` (or none named) is :func:`delta_bt.skills.trajectory_db.run_default`; a path is
    resolved against the tree file's folder, then the project's root."""
    databases = header.get("databases") or {}
    named = databases.get("trajectories", "default") if isinstance(databases, dict) else "default"
    if named in (None, "default"):
        return run_default()
    return resolve(str(named), path, "databases.trajectories")


def _default_world(scene: Scene, seed: int | None) -> World:
    return open_world(DEFAULT_WORLD, scene, seed).world  # the truth handle is not kept


def run_tree(path: str | Path, seed: int | None = None, max_seconds: float = 600.0, progress=None,
             log_path: str | Path | None = None, perception: dict | None = None,
             collision_checking: bool = True, observer=None, replan_options: dict | None = None,
             world=None, oracles=None, stop: StopRequest | None = None,
             judge: Callable[[RunResult], dict | None] | None = None) -> RunResult:
    """Run the tree file at ``path`` in a world of its scene (variation ``seed``).

    ``world(scene, seed) -> World`` opens the world (default: the default backend of
    ``config/worlds.yaml``, its truth dropped); ``oracles() -> {stage: built stage}``, called once
    the world is open, supplies the simulation-only perception stages ``perception`` may name.
    With ``log_path``, the log starts with a header line and every tick appends a snapshot line
    (:mod:`delta_bt.bt.snapshot`; the schema is in the README, "Watching a run"), as a keyframe or a
    patch of the previous one (:mod:`delta_bt.bt.log_codec`), flushed as it goes so an interrupted
    run leaves a valid log. ``perception`` (stage -> name, ``None`` values ignored)
    overrides the tree file's ``perception`` block, whose stages left out take
    :class:`PerceptionSpec`'s defaults (the stand-ins); ``collision_checking=False`` plans without the
    perceived point cloud (baselines and ablations). ``observer(executive, skills, state, tick)``
    is called after every tick (a viewer); it must return quickly. ``replan_options`` are the
    keyword arguments of :func:`plan_instruction` for replanning (``planner``, ``max_iterations``,
    ``search``; default: the rules planner with the grounded search).

    ``stop`` (a :class:`delta_bt.cancel.StopRequest`, set by a signal handler or another thread)
    halts the run: the arm is frozen at once (a running motion ends at its next state), the tree is
    stopped at the next tick, and the result's ``halted`` says where the arm stopped and how long
    it took. Every log ends with an ``end`` record (:mod:`delta_bt.bt.run_end`); ``judge(result)``
    (a finished, not halted, run) gives the task check it carries.
    """
    doc = config.read_yaml(path)
    header = doc.data
    written = "a tree file is what `delta-bt compile INSTRUCTION --scene SCENE -o TREE.yaml` writes"
    if header is None:
        raise ConfigError(f"the file is empty; {written}", source=str(path))
    if not isinstance(header, dict):
        raise ConfigError(f"expected a mapping (format, instruction, scene, tree, ...); {written}", source=str(path))
    if "scene" not in header:
        raise ConfigError(f"missing: a tree file names its scene file, e.g. scene: config/scenes/tight_shelf.yaml; "
                          f"{written}", source=str(path), key="scene")
    chosen = {**yaml_io.perception_block(doc), **{k: v for k, v in (perception or {}).items() if v is not None}}
    spec = PerceptionSpec(**chosen)
    seed = seed if seed is not None else header.get("seed")
    scene = load_scene(resolve(str(header["scene"]), path, "scene"), seed, objects=_named(header))
    trajectories = _trajectories(header, path)
    domain = load_domain()
    opened = (world or _default_world)(scene, seed)
    stack = build_stack(spec, scene.environment(), oracles() if oracles is not None else None, seed=seed or 0)
    skills = RobotSkills(opened, scene.environment(), stack, db=TrajectoryDB.load(trajectories),
                         collision_checking=collision_checking)

    def factory(action):
        return Skill(f"skill {action}", skills.work(action))

    tree_file = yaml_io.load(path, domain, factory)
    _check_objects(scene, path)
    init = problem_from_scene(scene).init  # the state of this variation of the scene
    instruction = tree_file.instruction

    def replan(state):
        try:
            outcome = plan_instruction(instruction, scene, state=_robot_state(state), domain=domain, init=state,
                                       **(replan_options or {}))
        except PlanningError as exc:
            return None, str(exc)
        return outcome.plan, ""

    def build(plan):
        return compile_plan(plan, domain, factory)

    def observe(state):
        memory = skills.memory
        return observed_state(state, memory.held, memory.picked_at, memory.released_at)

    executive = ReplanningExecutive(tree_file.tree, build, replan, observe=observe)
    board = py_trees.blackboard.Client(name="executive-init")
    board.register_key(STATE, access=Access.WRITE)
    board.set(STATE, init)
    problems = check_keys(executive, {STATE})
    if problems:
        raise ConfigError("; ".join(problems), source=str(path), key="tree")
    executive.setup_with_descendants()
    started, ticks = time.perf_counter(), 0
    log = open(log_path, "w", encoding="utf-8") if log_path else None  # noqa: SIM115 (closed below)
    snapshots = Snapshotter(skills)
    writer = SnapshotWriter(log) if log is not None else None
    if log is not None:
        log.write(json.dumps(log_header(path, instruction, scene, skills.robot, opened.backend, stack)
                             | {"trajectories": str(trajectories)}) + "\n")
    halted, timed_out = None, ""
    stop = stop if stop is not None else StopRequest()  # a caller's, or one nobody sets
    stop.on_cancel(skills.arm.freeze)  # the arm stops at once, wherever the tick loop is
    try:
        while time.perf_counter() - started < max_seconds and not stop.is_set():
            executive.tick_once()
            ticks += 1
            if log is not None:
                writer.write(snapshots.take(executive, ticks, time.perf_counter() - started))
                log.flush()
            if progress is not None:
                progress(executive)
            if observer is not None:
                observer(executive, skills, board.get(STATE), ticks)
            if executive.status != Status.RUNNING:
                break
            stop.wait(TICK_PERIOD)
        if stop.is_set() and executive.status in (Status.RUNNING, Status.INVALID):
            halted = halt(executive, skills.arm, stop.signal, stop.at)
        elif executive.status == Status.RUNNING:  # out of time: the running skill is stopped, not left moving
            skills.arm.freeze()
            executive.stop(Status.INVALID)
            timed_out = f"timed out after {max_seconds:g} s"
    except KeyboardInterrupt:  # without a stop request (a library caller): halt, then let it through
        halted = halt(executive, skills.arm, "SIGINT", None)
        _close(log, end_record(executive.status, "interrupted", ticks, time.perf_counter() - started, halted))
        log = None
        raise
    except BaseException:
        _close(log, end_record(executive.status, "the executive raised an error", ticks,
                               time.perf_counter() - started))
        log = None
        raise
    failure = "" if executive.status == Status.SUCCESS else (timed_out or executive.feedback_message or "timed out")
    if halted is not None:
        failure = f"interrupted by {halted.signal}"
    result = RunResult(executive.status, failure, time.perf_counter() - started, scene, skills, ticks,
                       executive.replans, executive.failures[-1] if executive.failures else "", tree_file.goal,
                       halted)
    if log is not None:
        verdict = judge(result) if judge is not None and halted is None else None
        _close(log, end_record(executive.status, failure, ticks, result.seconds, halted, verdict))
    return result


def _close(log, record: dict) -> None:
    """End the log ``log`` (an open file, or None) with ``record``."""
    if log is None:
        return
    try:
        log.write(json.dumps(record) + "\n")
    finally:
        log.close()
