"""The robot's perception stack: a depth estimator, a segmenter, a pose estimator and the object
models that mesh selection picks from the mesh database, chosen by name.

:class:`PerceptionSpec` names the stages (``run --depth/--segmenter/--pose/--meshes``, a tree
file's ``perception`` block, an evaluation row); :func:`build_stack` builds them for an
environment. Every stage sees only what a real robot has: the stereo frames, the known
environment and the database. Stages that read a simulator's truth (the ``oracle`` segmenter, for
debugging and benchmarks) are not built here: a simulated world offers them to the caller
(``delta-bt run``, evaluation), which passes them in as ``oracles``, and the run log says so.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from delta_bt.errors import UnknownNameError
from delta_bt.perception.depth import ESTIMATORS, DepthEstimator, make_depth_estimator
from delta_bt.perception.pose import POSE_ESTIMATORS, make_pose_estimator
from delta_bt.perception.segmentation import SEGMENTERS, Segmenter, make_segmenter
from delta_bt.planning.mesh_select import select_mesh
from delta_bt.skills.mesh_db import MESH_SOURCES, describe, load_mesh_database
from delta_bt.world.objects import ObjectModel
from delta_bt.world.scene import Environment

#: Stage names a simulated world may supply (they read its truth): stage -> names.
ORACLE_STAGES = {"segmenter": ("oracle",)}


@dataclass(frozen=True)
class PerceptionSpec:
    """The perception stack by name; the defaults are the embedded stand-ins (none reads truth)."""

    depth: str = "sim_learned_stereo"
    segmenter: str = "sim_open_vocab"
    pose: str = "default"
    meshes: str = "reconstructed"
    #: The network file of ``depth: learned_stereo`` (TorchScript, torch.export or ONNX).
    depth_model: str | None = None
    #: ``depth: sim_learned_stereo``: its calibrated error model's magnitudes times this (``bench sensitivity``).
    depth_error_scale: float = 1.0

    def __post_init__(self) -> None:
        if not self.depth_error_scale >= 0:
            raise ValueError(f"depth_error_scale must be at least 0, got {self.depth_error_scale}")
        for stage, known in (("depth", ESTIMATORS), ("segmenter", (*SEGMENTERS, *ORACLE_STAGES["segmenter"])),
                             ("pose", POSE_ESTIMATORS), ("meshes", MESH_SOURCES)):
            value = getattr(self, stage)
            if value not in known:
                raise UnknownNameError({"depth": "depth estimator", "meshes": "mesh source"}.get(stage, stage),
                                       value, list(known))

    def to_dict(self) -> dict:
        """What a run log's header records."""
        return asdict(self)

    @property
    def truth_stages(self) -> list[str]:
        """The stages that read a simulator's truth (empty for the defaults)."""
        return [stage for stage, names in ORACLE_STAGES.items() if getattr(self, stage) in names]


@dataclass(frozen=True, eq=False)
class PerceptionStack:
    """The built stages, and object name -> the mesh-database model mesh selection chose for it."""

    spec: PerceptionSpec
    depth: DepthEstimator
    segmenter: Segmenter
    pose: object
    models: dict[str, ObjectModel]
    mesh_names: dict[str, str] = field(default_factory=dict)


def select_models(environment: Environment, source: str) -> tuple[dict[str, ObjectModel], dict[str, str]]:
    """Mesh selection: each object's model from the database ``source``, by what the task calls it
    (its type); returns (object -> model, object -> mesh name)."""
    database = load_mesh_database(source)
    words = describe(database)
    names = {obj: select_mesh(kind, words) for obj, kind in environment.objects.items()}
    return {obj: database[mesh] for obj, mesh in names.items()}, names


def build_stack(spec: PerceptionSpec, environment: Environment, oracles: dict[str, object] | None = None,
                seed: int = 0) -> PerceptionStack:
    """The stages of ``spec`` for ``environment``; ``oracles`` (stage -> built stage) supplies the
    simulation-only stages a simulated world offers; ``seed`` seeds the stand-ins' error models."""
    oracles = oracles or {}
    models, mesh_names = select_models(environment, spec.meshes)
    if spec.segmenter in ORACLE_STAGES["segmenter"]:
        if "segmenter" not in oracles:
            raise UnknownNameError("segmenter for this world", spec.segmenter, list(SEGMENTERS))
        segmenter = oracles["segmenter"]
    else:
        segmenter = make_segmenter(spec.segmenter, seed=seed, fixtures=tuple(environment.fixtures.values()))
    options = {"learned_stereo": {"model": spec.depth_model},
               "sim_learned_stereo": {"scale": spec.depth_error_scale}}.get(spec.depth, {})
    return PerceptionStack(spec, make_depth_estimator(spec.depth, seed=seed, **options), segmenter,
                           make_pose_estimator(spec.pose, fixtures=tuple(environment.fixtures.values())),
                           models, mesh_names)
