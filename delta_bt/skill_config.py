"""The numbers of the robot's skill policies, from ``config/skills.yaml`` (each with its unit and
reason there), as typed, frozen values. Read once; the skill and motion modules take their
constants from :data:`POLICIES`."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from delta_bt import config


@dataclass(frozen=True)
class GraspPolicy:
    """See ``config/skills.yaml``: grasp (m, deg)."""

    clearance: float
    wide_clearance: float
    width_tolerance: float
    turns_deg: tuple[float, ...]
    entry_max_turn_deg: float
    corridor_keep: float
    straight: float
    straight_gap: float
    pitches_deg: tuple[float, ...]


@dataclass(frozen=True)
class PerturbPolicy:
    """See ``config/skills.yaml``: perturb (m, deg)."""

    translations: tuple[float, ...]
    rotations_deg: tuple[float, ...]
    max_translation: float
    max_rotation_deg: float
    retry_translation: float
    retry_rotation_deg: float


@dataclass(frozen=True)
class CorridorPolicy:
    """See ``config/skills.yaml``: corridor (m; the aspect is a ratio)."""

    reach: float
    one_sided_clearance: float
    wall_aspect: float


@dataclass(frozen=True)
class PlacePolicy:
    """See ``config/skills.yaml``: place (m, deg)."""

    release_height: float
    min_room: float
    board_keep: float
    board_reach: float
    entry: float
    entry_step: float
    between_keep: float
    front_keep: float
    tolerance: float
    tolerance_deg: float


@dataclass(frozen=True)
class CarryPolicy:
    """See ``config/skills.yaml``: carry (m, s)."""

    transit_margin: float
    planning_s: float


@dataclass(frozen=True)
class RetreatPolicy:
    """See ``config/skills.yaml``: retreat, each move (back along the tool axis, up) in m; the
    release's openings (m wider than the grasp)."""

    lifts: tuple[tuple[float, float], ...]
    pick: tuple[tuple[float, float], ...]
    release: tuple[tuple[float, float], ...]
    release_openings: tuple[float, ...]


@dataclass(frozen=True)
class ClearPolicy:
    """See ``config/skills.yaml``: clear (m)."""

    corridor_length: float
    hand_half_width: float
    keep: float
    edge_margin: float
    grid_step: float
    park_reach: tuple[float, float]


@dataclass(frozen=True)
class SkillConfig:
    """All the skill policies' numbers (``config/skills.yaml``)."""

    grasp: GraspPolicy
    perturb: PerturbPolicy
    corridor: CorridorPolicy
    place: PlacePolicy
    carry: CarryPolicy
    retreat: RetreatPolicy
    clear: ClearPolicy


@lru_cache(maxsize=4)
def load_skill_config(path: str | Path | None = None) -> SkillConfig:
    """Read the skill policies' numbers (default ``config/skills.yaml``); errors name the file,
    line and key."""
    return config.load(SkillConfig, Path(path) if path is not None else config.CONFIG_ROOT / "skills.yaml")


#: The shipped configuration.
POLICIES = load_skill_config()
