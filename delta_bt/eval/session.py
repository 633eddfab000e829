"""Opening a world for a run and keeping its truth for the task check (evaluation's side of the
truth firewall): :class:`OpenedWorld` is the ``world`` and ``oracles`` of
:func:`delta_bt.bt.executive.run_tree`; the executive gets the :class:`World`, evaluation keeps the
session's truth handle.
"""

from __future__ import annotations

from delta_bt.eval.oracle import oracles
from delta_bt.world.backends import DEFAULT_WORLD, WorldSession, open_world, world_names
from delta_bt.world.interfaces import World


class OpenedWorld:
    """Opens backend ``name`` when ``run_tree`` asks (``opened(scene, seed)``) and keeps the session."""

    def __init__(self, name: str = DEFAULT_WORLD, real_time: bool = False) -> None:
        if name not in world_names():
            from delta_bt.errors import UnknownNameError

            raise UnknownNameError("world", name, world_names())
        self.name = name
        self.real_time = real_time
        self.session: WorldSession | None = None

    def __call__(self, scene, seed: int | None) -> World:
        self.session = open_world(self.name, scene, seed)
        if self.real_time:  # SIMULATION: trajectories run at their own speed, not as fast as computed
            sim = getattr(self.session.truth, "sim", None)
            if sim is None or not hasattr(sim, "pace"):
                from delta_bt.errors import ConfigError

                raise ConfigError(f"world '{self.name}' is not a simulation with a pace to set (a real arm "
                                  "moves in real time anyway); leave --real-time out", key="--real-time")
            sim.pace = 1.0
        return self.session.world

    @property
    def truth(self):
        """SIMULATION ONLY: the opened world's truth handle (``None`` for a real robot or before opening)."""
        return None if self.session is None else self.session.truth

    def oracles(self) -> dict[str, object]:
        """The truth-reading perception stages of the opened world (``--segmenter oracle``)."""
        return oracles(self.truth)


def add_world_options(parser, stages: tuple[str, ...] = ("depth", "segmenter", "pose", "meshes")) -> None:
    """``--world`` and the perception stages ``stages`` as options (checked when used, so that a bad
    name is one line naming the valid ones)."""
    from delta_bt.bt.perception_stack import PerceptionSpec

    defaults = PerceptionSpec()
    parser.add_argument("--world", default=DEFAULT_WORLD,
                        help=f"world backend of config/worlds.yaml (default {DEFAULT_WORLD}: the kinematic simulator)")
    helps = {"depth": "depth estimator", "segmenter": "segmenter ('oracle': the simulator's masks, for debugging)",
             "pose": "pose estimator", "meshes": "mesh database source ('exact': the simulator's own meshes)"}
    for stage in stages:
        parser.add_argument(f"--{stage}", default=None,
                            help=f"{helps[stage]} (default: the tree file's, else {getattr(defaults, stage)})")
