"""Liquids held by containers and the colour-mixing table (``config/liquids.yaml``).

A liquid is tracked as volumes (mL) of base colours, so mixing is exact bookkeeping and the
colour shown is looked up from the set of colours present, never blended numerically.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt.errors import ConfigError


@dataclass(frozen=True)
class MixRule:
    """A mixture of the base colours ``of`` shows colour ``gives``."""

    of: tuple[str, ...]
    gives: str


@dataclass(frozen=True)
class ColorTable:
    """Known colours (RGB in [0, 1]) and the mixing rules."""

    colors: dict[str, tuple[float, float, float]]
    mixes: tuple[MixRule, ...]
    unlisted_mix: str
    min_fraction: float = 0.15

    def __post_init__(self) -> None:
        for name in [c for rule in self.mixes for c in (*rule.of, rule.gives)] + [self.unlisted_mix]:
            if name not in self.colors:
                raise ValueError(f"colour '{name}' is used in mixes but not defined; defined: "
                                 f"{', '.join(sorted(self.colors))}")

    def mix(self, components: frozenset[str]) -> str:
        """The colour shown by a mixture of the base colours ``components``."""
        if not components:
            return ""
        if len(components) == 1:
            return next(iter(components))
        for rule in self.mixes:
            if frozenset(rule.of) == components:
                return rule.gives
        return self.unlisted_mix


def load_color_table(path: str | Path | None = None) -> ColorTable:
    """Read the colour table (default ``config/liquids.yaml``)."""
    path = Path(path) if path is not None else config.CONFIG_ROOT / "liquids.yaml"
    return config.load(ColorTable, path)


@dataclass
class Liquid:
    """The liquid in one container: volume (mL) per base colour."""

    volumes: dict[str, float] = field(default_factory=dict)

    @property
    def volume_ml(self) -> float:
        """Total volume (mL)."""
        return float(sum(self.volumes.values()))

    def add(self, other: dict[str, float]) -> None:
        """Pour the component volumes ``other`` (mL) into this liquid."""
        for color, ml in other.items():
            if ml > 0.0:
                self.volumes[color] = self.volumes.get(color, 0.0) + ml

    def take(self, ml: float) -> dict[str, float]:
        """Remove ``ml`` (mL, capped at what is there), in proportion; returns what was removed."""
        total = self.volume_ml
        if total <= 0.0 or ml <= 0.0:
            return {}
        share = min(ml, total) / total
        taken = {c: float(v * share) for c, v in self.volumes.items()}
        self.volumes = {c: v - taken[c] for c, v in self.volumes.items() if v - taken[c] > 1e-9}
        return taken

    def color(self, table: ColorTable) -> str:
        """The colour this liquid shows ('' when empty)."""
        total = self.volume_ml
        if total <= 0.0:
            return ""
        present = frozenset(c for c, v in self.volumes.items() if v / total >= table.min_fraction)
        return table.mix(present)

    def check_colors(self, table: ColorTable, where: str) -> None:
        """Raise a ConfigError when a colour is not in ``table``."""
        for c in self.volumes:
            if c not in table.colors:
                raise ConfigError(f"unknown liquid colour '{c}'; known: {', '.join(sorted(table.colors))}",
                                  source=where)


#: Rings and sides of a liquid body's mesh (:func:`liquid_mesh`).
LIQUID_RINGS, LIQUID_SIDES = 12, 24


def liquid_mesh(model, volume_ml: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices (N, 3), faces (M, 3)) of the liquid ``model`` holds upright with ``volume_ml``: the
    cavity's inner profile from its floor to the level (object frame, m), closed top and bottom;
    None when there is none to draw."""
    if volume_ml <= 0.0 or not model.has_opening:
        return None
    level = model.liquid_height(volume_ml)
    if level <= model.cavity_floor:
        return None
    z = np.linspace(model.cavity_floor, level, LIQUID_RINGS)
    r = 0.97 * np.asarray(model.inner_radius_at(z))  # just inside the wall, so that it shows through glass
    a = np.linspace(0.0, 2 * np.pi, LIQUID_SIDES, endpoint=False)
    ring = np.stack([np.cos(a), np.sin(a)], axis=1)
    sides = np.concatenate([np.column_stack([ri * ring, np.full(LIQUID_SIDES, zi)]) for ri, zi in zip(r, z)])
    vertices = np.vstack([sides, [[0.0, 0.0, z[0]], [0.0, 0.0, z[-1]]]])
    bottom, top = len(sides), len(sides) + 1
    faces = []
    for i in range(LIQUID_RINGS - 1):
        for j in range(LIQUID_SIDES):
            a0, a1 = i * LIQUID_SIDES + j, i * LIQUID_SIDES + (j + 1) % LIQUID_SIDES
            faces += [[a0, a1, a1 + LIQUID_SIDES], [a0, a1 + LIQUID_SIDES, a0 + LIQUID_SIDES]]
    last = (LIQUID_RINGS - 1) * LIQUID_SIDES
    for j in range(LIQUID_SIDES):
        k = (j + 1) % LIQUID_SIDES
        faces += [[bottom, k, j], [top, last + j, last + k]]
    return vertices, np.asarray(faces)
