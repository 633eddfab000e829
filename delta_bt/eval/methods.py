"""The rows of the paper's study: methods (ours and the two baselines), ablations, and tasks.

Each row is a :class:`Setup`: the perception stack, whether motion planning sees the perceived
point cloud, and the planning loop (refinement, grounded search). The simulator's tolerances are
the same for every row.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

from delta_bt import config
from delta_bt.bt.perception_stack import PerceptionSpec
from delta_bt.errors import ConfigError, UnknownNameError

#: task -> scene file; the paper's order (Task 1, 2, 3).
TASKS = {name: config.CONFIG_ROOT / "scenes" / f"{name}.yaml"
         for name in ("tight_shelf", "chemical_lab", "grocery_stocking")}
NO_ABLATION = "none"
#: The scene files' folder per variation: ``narrow``, the three paper runs as they were built (a
#: fixed target compartment, target and colour; offsets of 1-1.5 cm); ``wide``, what the paper
#: varied (the target's compartment, the lab's target among the empty containers and its colour
#: among those the liquids make, 3-4 grocery bottles of drawn types, 3 cm offsets, two containers
#: with handles).
VARIATIONS = {"narrow": config.CONFIG_ROOT / "scenes", "wide": config.CONFIG_ROOT / "scenes" / "wide"}


def task_scene(task: str, variation: str = "narrow") -> Path:
    """The scene file of ``task`` in ``variation`` (a :data:`VARIATIONS` key)."""
    if variation not in VARIATIONS:
        raise UnknownNameError("variation", variation, list(VARIATIONS))
    return VARIATIONS[variation] / TASKS[task].name


@dataclass(frozen=True)
class Setup:
    """How one row runs.

    Attributes:
        depth: the depth estimator (``delta_bt.perception.depth``).
        segmenter: the segmenter (``delta_bt.perception.segmentation``).
        pose: the pose estimator (``default`` 6D, ``category``, ``position``).
        collision_checking: whether motion planning avoids the perceived point cloud.
        refinement: whether planning errors are fed back to the planner (up to the budget).
        search: whether the grounded plan search fills in missing steps.
    """

    depth: str = "sim_learned_stereo"
    segmenter: str = "sim_open_vocab"
    pose: str = "default"
    collision_checking: bool = True
    refinement: bool = True
    search: bool = True


#: The paper's methods: ClearGrasp with our pose, planner and motion; YODO with category-level
#: pose and, as in the paper's adaptation, no collision checking.
METHODS = {
    "ours": Setup(),
    "cleargrasp": Setup(depth="completion"),
    "yodo": Setup(pose="category", collision_checking=False),
}
#: The ablations of Table I, each of ``ours``.
ABLATIONS = {
    "raw_depth": {"depth": "raw"},
    "position_only": {"pose": "position"},
    "no_refine_no_search": {"refinement": False, "search": False},
    "refine_only": {"search": False},
}
#: Ablations of the planner: a deterministic parser makes no planning errors to ablate.
PLANNING_ABLATIONS = ("no_refine_no_search", "refine_only")
#: Rows in the order of Table I (ablations (1)-(4), ours), then the baselines.
STUDY = (("ours", "raw_depth"), ("ours", "position_only"), ("ours", "no_refine_no_search"), ("ours", "refine_only"),
         ("ours", NO_ABLATION), ("cleargrasp", NO_ABLATION), ("yodo", NO_ABLATION))
LABELS = {("ours", "raw_depth"): "(1) raw depth", ("ours", "position_only"): "(2) no 6D pose (position)",
          ("ours", "no_refine_no_search"): "(3) no refinement, no search", ("ours", "refine_only"):
          "(4) refinement, no search", ("ours", NO_ABLATION): "Ours", ("cleargrasp", NO_ABLATION): "ClearGrasp",
          ("yodo", NO_ABLATION): "YODO"}
#: The paper's real-world success rates (%) of Table I, Task 1/2/3 (the baselines are only in a figure).
PAPER = {("ours", "raw_depth"): (60, 30, 20), ("ours", "position_only"): (70, 60, 0),
         ("ours", "no_refine_no_search"): (0, 10, 0), ("ours", "refine_only"): (100, 10, 10),
         ("ours", NO_ABLATION): (100, 80, 70)}


def perception_of(setup: Setup, segmenter: str | None = None, depth_error_scale: float = 1.0) -> dict:
    """The perception stack of a row, as ``run_tree``'s ``perception`` (``segmenter`` overrides the
    row's, e.g. ``oracle`` for a study of what segmentation costs; ``depth_error_scale`` scales the
    learned-stereo stand-in's errors)."""
    return asdict(PerceptionSpec(depth=setup.depth, segmenter=segmenter or setup.segmenter, pose=setup.pose,
                                 depth_error_scale=depth_error_scale))


def setup_for(method: str, ablation: str = NO_ABLATION) -> Setup:
    """The setup of ``method`` with ``ablation``.

    Raises:
        UnknownNameError: for an unknown method or ablation.
        ConfigError: for an ablation of a method other than ``ours``.
    """
    if method not in METHODS:
        raise UnknownNameError("method", method, list(METHODS))
    if ablation == NO_ABLATION:
        return METHODS[method]
    if ablation not in ABLATIONS:
        raise UnknownNameError("ablation", ablation, list(ABLATIONS))
    if method != "ours":
        raise ConfigError(f"the ablation '{ablation}' is an ablation of ours, not of '{method}'; use --method ours",
                          key="--ablation")
    return replace(METHODS[method], **ABLATIONS[ablation])


def rows(method: str, ablation: str = NO_ABLATION) -> list[tuple[str, str]]:
    """The (method, ablation) rows a command line asks for; ``method='all'`` is the whole study."""
    if method == "all":
        if ablation != NO_ABLATION:
            raise ConfigError("--method all already runs every ablation; leave out --ablation", key="--ablation")
        return list(STUDY)
    setup_for(method, ablation)
    return [(method, ablation)]


def tasks(task: str) -> list[str]:
    """The tasks a command line asks for (``all``: the three, in the paper's order)."""
    if task == "all":
        return list(TASKS)
    if task not in TASKS:
        raise UnknownNameError("task", task, [*TASKS, "all"])
    return [task]


def label(method: str, ablation: str, planner: str | None = None, default_planner: str | None = None) -> str:
    """The row's name in tables and charts (with the planner when it is not the campaign's usual one)."""
    name = LABELS.get((method, ablation), f"{method} ({ablation})" if ablation != NO_ABLATION else method)
    return name if planner is None or planner == default_planner else f"{name} [{planner}]"
