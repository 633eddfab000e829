"""One trial of the study: a seeded variation of a task's scene, the paper's instruction for it,
and the whole pipeline (plan -> compile -> run -> task check) with one row's setup.

A trial depends only on its :class:`TrialSpec` (scene seed, planner seed), never on which worker
runs it or what ran before.
"""

from __future__ import annotations

import tempfile
import time
import zlib
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from delta_bt.errors import PlanningError
from delta_bt.eval.methods import setup_for, task_scene
from delta_bt.text import shorten

#: Actions whose skill time counts as perception; every other skill moves the arm.
PERCEPTION_ACTIONS = ("lookfor", "lookforat")
REASON_CHARS = 500


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial needs (picklable).

    Attributes:
        seed: the scene variation's seed (object instances and poses); also seeds the camera.
        planner_seed: the seed of a stochastic planner (the simulated VLM).
        max_seconds: the execution budget (s).
        variation: which scene files (:data:`delta_bt.eval.methods.VARIATIONS`).
        instruction: what to ask (default: the scene's task instruction, the paper's, for the
            objects variation ``seed`` draws); it names the objects of the scene as written, which
            variation ``seed`` keeps while it draws their poses.
    """

    task: str
    method: str
    ablation: str
    trial: int
    seed: int
    planner: str = "simulated_vlm"
    planner_seed: int = 0
    planner_config: str | None = None
    max_iterations: int = 10
    max_seconds: float = 600.0
    retries: int = 3
    world: str = "kinematic"
    segmenter: str | None = None
    depth_error_scale: float = 1.0
    instruction: str | None = None
    variation: str = "narrow"


@dataclass(frozen=True)
class TrialRecord:
    """One row of the results: outcome, failure category, stage times (s), planner iterations."""

    task: str
    method: str
    ablation: str
    trial: int
    seed: int
    success: bool
    failure_category: str
    failure_node: str
    failure_reason: str
    planner: str
    vlm_iterations: int
    replans: int
    plan_actions: int
    plan_s: float
    compile_s: float
    perception_s: float
    motion_s: float
    execute_s: float
    total_s: float
    instruction: str = ""

    def row(self) -> dict:
        """The CSV row (times rounded to ms)."""
        return {k: round(v, 3) if isinstance(v, float) else v for k, v in asdict(self).items()}


COLUMNS = tuple(f.name for f in fields(TrialRecord))
#: Columns that measure time, the only ones that may differ between two runs of one trial.
TIMING = ("plan_s", "compile_s", "perception_s", "motion_s", "execute_s", "total_s")


def planner_seed(task: str, seed: int) -> int:
    """The planner seed of a trial: fixed by the task and the scene seed, so every row of the study
    meets the same simulated VLM in the same trial."""
    return zlib.crc32(f"planner/{task}/{seed}".encode())


def specs(tasks: list[str], rows: list[tuple[str, str]], trials: int, seed: int, **options) -> list[TrialSpec]:
    """The trials of a campaign: trial ``i`` of every row uses scene seed ``seed + i``."""
    return [TrialSpec(task, method, ablation, i, seed + i, planner_seed=planner_seed(task, seed + i), **options)
            for task in tasks for method, ablation in rows for i in range(trials)]


def failed(spec: TrialSpec, category: str, node: str, reason: str, **values) -> TrialRecord:
    """The record of a trial that failed before or outside the run (planning, a crash)."""
    base = {"vlm_iterations": 0, "replans": 0, "plan_actions": 0, "plan_s": 0.0, "compile_s": 0.0,
            "perception_s": 0.0, "motion_s": 0.0, "execute_s": 0.0, "total_s": 0.0, **values}
    return TrialRecord(spec.task, spec.method, spec.ablation, spec.trial, spec.seed, False, category, node,
                       shorten(reason, REASON_CHARS), spec.planner, **base)


class StageTimer:
    """A run observer that adds up the wall time (s) spent in perception and in motion skills."""

    def __init__(self) -> None:
        self.seconds = {"perception": 0.0, "motion": 0.0}
        self._last: float | None = None
        self._kind: str | None = None

    def __call__(self, executive, skills, state, tick) -> None:
        now = time.perf_counter()
        if self._kind is not None and self._last is not None:
            self.seconds[self._kind] += now - self._last
        self._last, self._kind = now, None
        for node in executive.iterate():
            if node.status.name == "RUNNING" and not node.children and node.name.startswith("skill ("):
                action = node.name[len("skill ("):].split()[0].rstrip(")")
                self._kind = "perception" if action in PERCEPTION_ACTIONS else "motion"
                break


def write_tree(outcome, instruction: str, scene, scene_path: str | Path, path: Path, retries: int) -> Path:
    """Compile a plan outcome into a tree file for ``scene`` (as ``delta-bt compile`` does)."""
    from delta_bt.bt import yaml_io
    from delta_bt.bt.behaviours import STATE, Skill
    from delta_bt.bt.compiler import compile_plan
    from delta_bt.planning.domain import load_domain
    from delta_bt.planning.problem import problem_from_scene

    tree = compile_plan(outcome.plan, load_domain(), lambda a: Skill(f"skill {a}", lambda c, n: (False, "not bound")),
                        retries=retries)
    tree_file = yaml_io.TreeFile(tree, instruction, str(scene_path), scene.seed, {"trajectories": "default"},
                                 {STATE: problem_from_scene(scene).init}, goal=outcome.goal)
    return yaml_io.dump(tree_file, path)


def run_trial(spec: TrialSpec) -> TrialRecord:
    """Run one trial; a planning failure, a failed run or a failed task check is a failed record."""
    import py_trees

    from delta_bt.bt.executive import run_tree
    from delta_bt.eval.methods import perception_of
    from delta_bt.eval.outcome import run_failure
    from delta_bt.eval.session import OpenedWorld
    from delta_bt.planning.backends import make_backend
    from delta_bt.planning.refine import RefinementError, plan_instruction
    from delta_bt.world.scene import load_scene

    py_trees.blackboard.Blackboard.clear()
    setup = setup_for(spec.method, spec.ablation)
    started = time.perf_counter()
    scene_path = task_scene(spec.task, spec.variation)
    # an instruction of its own names the objects of the scene as written: it is planned there and
    # run in variation ``seed`` with those objects (their poses drawn; `run --seed`'s binding)
    scene = load_scene(scene_path, None if spec.instruction else spec.seed)
    instruction = spec.instruction or scene.instruction()
    backend = make_backend(spec.planner, seed=spec.planner_seed, config=spec.planner_config)
    loop = {"max_iterations": spec.max_iterations if setup.refinement else 1, "search": setup.search}
    try:
        outcome = plan_instruction(instruction, scene, backend, **loop)
    except RefinementError as exc:
        return failed(spec, "planning", "planner", str(exc), vlm_iterations=len(exc.iterations),
                      plan_s=time.perf_counter() - started, total_s=time.perf_counter() - started,
                      instruction=instruction)
    except PlanningError as exc:
        return failed(spec, "planning", "planner", str(exc), plan_s=time.perf_counter() - started,
                      total_s=time.perf_counter() - started, instruction=instruction)
    planned = time.perf_counter()
    timer = StageTimer()
    with tempfile.TemporaryDirectory(prefix="delta-bt-trial-") as folder:
        tree = write_tree(outcome, instruction, scene, scene_path, Path(folder) / "tree.yaml", spec.retries)
        compiled = time.perf_counter()
        world = OpenedWorld(spec.world)
        result = run_tree(tree, spec.seed, max_seconds=spec.max_seconds,
                          perception=perception_of(setup, spec.segmenter, spec.depth_error_scale),
                          collision_checking=setup.collision_checking, observer=timer,
                          replan_options={"planner": backend, **loop}, world=world, oracles=world.oracles)
    failure = run_failure(result, world.truth) or {"category": "", "node": "", "reason": ""}
    return TrialRecord(
        spec.task, spec.method, spec.ablation, spec.trial, spec.seed, not failure["category"], failure["category"],
        failure["node"], shorten(failure["reason"], REASON_CHARS), spec.planner, len(outcome.iterations),
        result.replans, len(outcome.plan), planned - started, compiled - planned, timer.seconds["perception"],
        timer.seconds["motion"], result.seconds, time.perf_counter() - started, instruction)

