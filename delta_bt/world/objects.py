"""Manipulable objects: catalogue entries (``config/objects/catalogue.yaml``) and their meshes.

Every object is a revolved profile in its canonical frame: origin at the centre of its base,
z up along the axis of revolution. The profile is a closed polyline in (r, z), from the axis at
the base, up the outside to the rim, down the inside to the cavity floor and back to the axis;
the cavity (if any) gives the opening and the liquid capacity.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Literal

import numpy as np
import trimesh

from delta_bt import config
from delta_bt.errors import ConfigError, UnknownNameError

_SECTIONS = 48  # facets around the axis: chord error 0.2 % of the radius
#: A located object stands in the collision map as cylinders stacked in bands this high (m),
#: neighbours whose radii differ by at most HULL_MERGE (m) joined: a 2 cm band keeps a bottle's
#: shoulder and a cylinder's foot apart from the parts above them.
HULL_STEP, HULL_MERGE = 0.02, 0.005


@dataclass(frozen=True)
class HandleSpec:
    """A mug-like handle: a tube of ``tube_radius`` bent over a half circle of ``radius`` (m) in
    the object's x-z plane, centred at height ``height`` (m) outside the wall at +x."""

    radius: float
    tube_radius: float
    height: float


@dataclass(frozen=True)
class ObjectSpec:
    """One catalogue entry. Lengths in metres; ``color`` is RGBA in [0, 1]."""

    category: str
    material: Literal["transparent", "opaque"]
    color: tuple[float, float, float, float]
    profile: tuple[tuple[float, float], ...]
    grasp_band: tuple[float, float]
    handle: HandleSpec | None = None
    description: str = ""

    def __post_init__(self) -> None:
        pts = np.array(self.profile, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 4 or pts.shape[1] != 2:
            raise ValueError("profile needs at least 4 [r, z] points")
        if pts[0, 0] != 0.0 or pts[-1, 0] != 0.0 or pts[0, 1] != 0.0:
            raise ValueError("profile must start at [0, 0] (base centre) and end on the axis (r = 0)")
        if np.any(pts[:, 0] < 0.0):
            raise ValueError("profile radii must be >= 0")
        lo, hi = self.grasp_band
        if not 0.0 <= lo < hi <= pts[:, 1].max():
            raise ValueError(f"grasp_band must satisfy 0 <= low < high <= object height {pts[:, 1].max():.3f} m")


class ObjectModel:
    """A catalogue object with its mesh and derived geometry (rim, cavity, capacity)."""

    def __init__(self, name: str, spec: ObjectSpec) -> None:
        self.name = name
        self.spec = spec
        pts = np.array(spec.profile, dtype=float)
        top = int(np.argmax(pts[:, 1]))
        # Rim: the top of the profile; a flat rim has two top points (outer then inner).
        last_top = top
        while last_top + 1 < len(pts) and pts[last_top + 1, 1] == pts[top, 1]:
            last_top += 1
        self._outer = pts[: top + 1]
        self._inner = pts[last_top:][::-1]  # from the cavity floor on the axis up to the rim
        self.height = float(pts[top, 1])
        self.rim_outer_radius = float(pts[top, 0])
        self.rim_inner_radius = float(pts[last_top, 0])
        # A cavity exists when the profile comes back down inside before closing on the axis.
        self.cavity_floor = float(self._inner[0, 1]) if len(self._inner) > 1 else self.height
        self.has_opening = self.rim_inner_radius > 0.0 and self.cavity_floor < self.height

    @cached_property
    def footprint_radius(self) -> float:
        """Largest horizontal distance (m) of the mesh from the object's axis."""
        return float(np.max(np.linalg.norm(self.mesh.vertices[:, :2], axis=1)))

    @cached_property
    def body_radius(self) -> float:
        """Largest radius (m) of the body's profile: its footprint without a handle."""
        return float(np.max(np.asarray(self.spec.profile, dtype=float)[:, 0]))

    def widths_seen(self) -> tuple[float, float]:
        """The least and the most (m) the object is wide across a view from the side: a handle
        adds to the body's diameter only where it points sideways (body radius + footprint radius);
        the same width from every side for a body of revolution."""
        return 2.0 * self.body_radius, self.body_radius + self.footprint_radius

    @property
    def transparent(self) -> bool:
        """Whether the object's material is transparent."""
        return self.spec.material == "transparent"

    @property
    def rotationally_symmetric(self) -> bool:
        """True when the shape is invariant to rotation about its z axis (no handle)."""
        return self.spec.handle is None

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """Watertight mesh in the canonical frame (m)."""
        body = trimesh.creation.revolve(np.array(self.spec.profile, dtype=float), sections=_SECTIONS)
        if body.volume < 0:
            body.invert()
        if self.spec.handle is not None:
            body = trimesh.util.concatenate([body, self._handle_mesh(self.spec.handle)])
        return body

    def _handle_mesh(self, h: HandleSpec) -> trimesh.Trimesh:
        # Closed bent tube whose ends sit inside the wall: two closed shells, watertight together.
        centre_x = self.outer_radius_at(h.height) - h.tube_radius
        arc = np.linspace(-np.pi / 2, np.pi / 2, 17)
        ring = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
        verts = []
        for a in arc:
            c = np.array([centre_x + h.radius * np.cos(a), 0.0, h.height + h.radius * np.sin(a)])
            radial = np.array([np.cos(a), 0.0, np.sin(a)])
            for b in ring:
                verts.append(c + h.tube_radius * (np.cos(b) * radial + np.sin(b) * np.array([0.0, 1.0, 0.0])))
        n_ring = len(ring)
        faces = []
        for i in range(len(arc) - 1):
            for j in range(n_ring):
                a0, a1 = i * n_ring + j, i * n_ring + (j + 1) % n_ring
                b0, b1 = a0 + n_ring, a1 + n_ring
                faces += [[a0, b0, a1], [a1, b0, b1]]
        start_c, end_c = len(verts), len(verts) + 1
        verts.append(np.mean(verts[:n_ring], axis=0))
        verts.append(np.mean(verts[-n_ring - 1:-1], axis=0))
        last = (len(arc) - 1) * n_ring
        for j in range(n_ring):
            faces.append([start_c, (j + 1) % n_ring, j])
            faces.append([end_c, last + j, last + (j + 1) % n_ring])
        tube = trimesh.Trimesh(np.array(verts), np.array(faces), process=True)
        if tube.volume < 0:
            tube.invert()
        return tube

    def outer_radius_at(self, z: float | np.ndarray) -> np.ndarray | float:
        """Outer radius (m) of the body at height ``z`` (m); 0 outside [0, height]."""
        r, zs = self._outer[:, 0], self._outer[:, 1]
        z_arr = np.atleast_1d(np.asarray(z, dtype=float))
        out = np.zeros_like(z_arr)
        for k in range(len(zs) - 1):  # the widest segment covering each height (profiles may overhang)
            z0, z1 = zs[k], zs[k + 1]
            if z1 == z0:
                inside = np.isclose(z_arr, z0)
                out[inside] = np.maximum(out[inside], max(r[k], r[k + 1]))
                continue
            lo, hi = min(z0, z1), max(z0, z1)
            inside = (z_arr >= lo) & (z_arr <= hi)
            out[inside] = np.maximum(out[inside], r[k] + (z_arr[inside] - z0) * (r[k + 1] - r[k]) / (z1 - z0))
        return float(out[0]) if np.ndim(z) == 0 else out

    def stacked_hull(self, step: float = HULL_STEP, merge: float = HULL_MERGE,
                     ) -> tuple[tuple[float, float, float], ...]:
        """The object as vertical cylinders stacked up its axis, ``(z_bottom, z_top, radius)`` in m:
        bands ``step`` high, each as wide as the mesh over that band (the body's outer radius at
        its ends and profile corners, a handle's vertices), neighbours within ``merge`` of each
        other's radius joined at the larger one. A graduated cylinder is its 80 mm foot and its
        40 mm tube, not one 80 mm column: a hand may pass its tube closely."""
        height = self.height
        edges = np.linspace(0.0, height, max(1, int(np.ceil(height / step))) + 1)
        corners = self._outer[:, 1]
        vertices = np.asarray(self.mesh.vertices)
        radial = np.hypot(vertices[:, 0], vertices[:, 1])
        bands = []
        for z0, z1 in itertools.pairwise(edges):
            samples = np.concatenate([[z0, z1], corners[(corners >= z0) & (corners <= z1)]])
            r = float(np.max(self.outer_radius_at(samples)))
            inside = (vertices[:, 2] >= z0 - 1e-9) & (vertices[:, 2] <= z1 + 1e-9)
            if inside.any():
                r = max(r, float(radial[inside].max()))
            if bands and abs(bands[-1][2] - r) <= merge:
                bands[-1] = (bands[-1][0], float(z1), max(bands[-1][2], r))
            else:
                bands.append((float(z0), float(z1), r))
        return tuple(bands)

    def inner_radius_at(self, z: float | np.ndarray) -> np.ndarray | float:
        """Radius (m) of the cavity at height ``z`` (m); 0 below the floor or without a cavity."""
        if not self.has_opening:
            return 0.0 if np.ndim(z) == 0 else np.zeros_like(np.asarray(z, dtype=float))
        zs, r = self._inner[:, 1], self._inner[:, 0]
        order = np.argsort(zs, kind="stable")
        values = np.interp(z, zs[order], r[order], left=0.0, right=0.0)
        return float(values) if np.ndim(z) == 0 else values

    @cached_property
    def _volume_table(self) -> tuple[np.ndarray, np.ndarray]:
        z = np.linspace(self.cavity_floor, self.height, 400)
        area = np.pi * np.asarray(self.inner_radius_at(z)) ** 2
        volume = np.concatenate([[0.0], np.cumsum((area[1:] + area[:-1]) / 2.0 * np.diff(z))])
        return z, volume * 1e6  # mL

    @property
    def capacity_ml(self) -> float:
        """Liquid capacity (mL): the cavity volume up to the rim."""
        return float(self._volume_table[1][-1])

    def liquid_height(self, volume_ml: float) -> float:
        """Height (m, object frame) of the liquid surface when upright holding ``volume_ml``."""
        z, volume = self._volume_table
        return float(np.interp(min(volume_ml, volume[-1]), volume, z))

    def pour_threshold(self, volume_ml: float) -> float:
        """Tilt (rad) at which liquid of ``volume_ml`` starts to leave over the rim.

        The cavity near the rim is approximated as a cylinder of the rim's inner radius: the
        tilted surface reaches the rim's low point when ``tan(tilt) = (h_rim - h_liquid) / r_rim``.
        """
        if not self.has_opening or volume_ml <= 0.0:
            return np.pi
        return float(np.arctan2(self.height - self.liquid_height(volume_ml), self.rim_inner_radius))


def load_catalogue(path: str | Path | None = None) -> dict[str, ObjectModel]:
    """Read the object catalogue (default: ``config/objects/catalogue.yaml``)."""
    path = Path(path) if path is not None else config.CONFIG_ROOT / "objects" / "catalogue.yaml"
    doc = config.read_yaml(path)
    if not isinstance(doc.data, dict) or not isinstance(doc.data.get("objects"), dict):
        raise ConfigError("expected a mapping 'objects: {name: entry}'", source=str(path), key="objects")
    specs = config.build(dict[str, ObjectSpec], doc, ("objects",))
    return {name: ObjectModel(name, spec) for name, spec in specs.items()}


def lookup(catalogue: dict[str, ObjectModel], name: str) -> ObjectModel:
    """The catalogue entry ``name``, or an error listing the known ones."""
    if name not in catalogue:
        raise UnknownNameError("object type", name, list(catalogue))
    return catalogue[name]
