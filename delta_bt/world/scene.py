"""Scene model: fixtures, named locations and objects, resolved from a scene file for one trial.

``load_scene(path, seed)`` reads ``config/scenes/<name>.yaml``, checks every reference (object
types, locations, fixtures, liquid colours) and draws the trial's variation from ``seed``
(``None`` gives the nominal scene). The world frame is the robot's base frame.
"""

from __future__ import annotations

import copy
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.errors import SceneError
from delta_bt.types import Pose
from delta_bt.world import variation
from delta_bt.world.liquids import ColorTable, Liquid, load_color_table
from delta_bt.world.objects import ObjectModel, load_catalogue
from delta_bt.world.scene_spec import BoxSpec, CylinderSpec, SceneSpec, ShelfSpec

#: Attempts at drawing non-overlapping object poses before a scene is declared infeasible.
_MAX_DRAWS = 200


@dataclass(frozen=True)
class Fixture:
    """A static primitive: kind "box" (dims = size xyz) or "cylinder" (dims = radius, height),
    centred at ``T_world_fixture``. Its top face is a support surface when ``support``."""

    name: str
    kind: str
    dims: tuple[float, ...]
    T_world_fixture: np.ndarray
    color: tuple[float, float, float, float]
    support: bool

    @property
    def top_z(self) -> float:
        """Height (m) of the top face."""
        half = self.dims[2] / 2.0 if self.kind == "box" else self.dims[1] / 2.0
        return float(self.T_world_fixture[2, 3] + half)

    @property
    def box_size(self) -> tuple[float, ...]:
        """Size (m, its own frame) of its bounding box: a cylinder's is 2r x 2r x height."""
        return tuple(self.dims) if self.kind == "box" else (2 * self.dims[0], 2 * self.dims[0], self.dims[1])

    def corners(self) -> np.ndarray:
        """The 8 corners (world, m) of its bounding box."""
        half = np.asarray(self.box_size) / 2
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return geo.apply(self.T_world_fixture, signs * half)

    def over_top(self, xy: np.ndarray, margin: float = 0.0) -> bool:
        """Whether the point ``xy`` (m) lies over the top face, at least ``margin`` (m) inside it."""
        local = geo.invert(self.T_world_fixture) @ np.array([xy[0], xy[1], self.T_world_fixture[2, 3], 1.0])
        if self.kind == "cylinder":
            return bool(np.hypot(local[0], local[1]) <= self.dims[0] - margin)
        return bool(abs(local[0]) <= self.dims[0] / 2 - margin and abs(local[1]) <= self.dims[1] / 2 - margin)


@dataclass(frozen=True)
class Location:
    """A named place: a rectangle (m) on the top of ``fixture``, centred at ``center``."""

    name: str
    fixture: str
    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float
    surface_z: float

    def contains(self, xy: np.ndarray, margin: float = 0.0) -> bool:
        """Whether the point ``xy`` (m) lies inside the rectangle, grown by ``margin`` (m) each side."""
        c, s = np.cos(-self.yaw), np.sin(-self.yaw)
        dx, dy = xy[0] - self.center[0], xy[1] - self.center[1]
        return bool(abs(c * dx - s * dy) <= self.size[0] / 2 + margin
                    and abs(s * dx + c * dy) <= self.size[1] / 2 + margin)


@dataclass
class PlacedObject:
    """An object's state in the world: pose of its canonical frame, liquid, where it stands."""

    name: str
    type: str
    model: ObjectModel
    T_world_object: np.ndarray
    liquid: Liquid = field(default_factory=Liquid)
    location: str | None = None
    upright: bool = True
    role: str = ""

    def to_dict(self, colors: ColorTable) -> dict:
        """JSON-friendly description."""
        return {
            "name": self.name,
            "type": self.type,
            "role": self.role,
            "category": self.model.spec.category,
            "material": self.model.spec.material,
            "location": self.location,
            "upright": self.upright,
            "pose": Pose.from_matrix(self.T_world_object).to_dict(),
            "liquid": {"volume_ml": round(self.liquid.volume_ml, 3), "color": self.liquid.color(colors),
                       "components_ml": {c: round(v, 3) for c, v in sorted(self.liquid.volumes.items())}},
            "capacity_ml": round(self.model.capacity_ml, 1),
            "opening_radius": self.model.rim_inner_radius if self.model.has_opening else None,
        }


@dataclass(frozen=True, eq=False)
class Environment:
    """What the robot knows of a scene without looking: the robot, the fixtures (its map of the
    workspace), the named locations, and each object's name with what the task calls it (its type,
    the word mesh selection starts from); never where an object is or its instance's shape."""

    name: str
    robot_dir: Path
    fixtures: dict[str, Fixture]
    locations: dict[str, Location]
    objects: dict[str, str]


@dataclass
class Scene:
    """One trial's scene: fixtures, locations and the objects' initial states."""

    name: str
    source: str
    seed: int | None
    spec: SceneSpec
    robot_dir: Path
    mount: str
    fixtures: dict[str, Fixture]
    locations: dict[str, Location]
    objects: dict[str, PlacedObject]
    colors: ColorTable
    bound: tuple[str, ...] | None = None  # the object names the variation was bound to (load_scene's objects)
    parameters: dict[str, str] = field(default_factory=dict)  # the task's parameters drawn for this trial

    def environment(self) -> Environment:
        """The robot side's view of the scene (:class:`Environment`)."""
        return Environment(self.name, self.robot_dir, dict(self.fixtures), dict(self.locations),
                           {name: o.type for name, o in self.objects.items()})

    def copy_objects(self) -> dict[str, PlacedObject]:
        """A deep copy of the objects' states (models shared), for a simulator to own."""
        return {name: PlacedObject(o.name, o.type, o.model, o.T_world_object.copy(), copy.deepcopy(o.liquid),
                                   o.location, o.upright, o.role) for name, o in self.objects.items()}

    def role(self, role: str) -> PlacedObject | None:
        """The object with ``role`` (e.g. ``target``), if any."""
        return next((o for o in self.objects.values() if o.role == role), None)

    def instruction(self, **overrides: str) -> str:
        """The task's instruction for this trial, e.g. 'Place the wine glass from the shelf onto the coaster.'"""
        if self.spec.task is None:
            return ""
        fields = dict(self.parameters)
        target = self.role("target")
        if target is not None:
            fields.setdefault("target", target.name.replace("_", " "))
        fields.update(overrides)
        return self.spec.task.instruction.format(**fields)

    def to_dict(self) -> dict:
        """JSON-friendly description (``delta-bt scene show --json``)."""
        return {
            "scene": self.name,
            "source": self.source,
            "seed": self.seed,
            "task": None if self.spec.task is None else {"family": self.spec.task.family,
                                                          "instruction": self.instruction()},
            "objects": [o.to_dict(self.colors) for o in self.objects.values()],
            "locations": list(self.locations),
            "location_details": {
                n: {"surface": loc.fixture, "center": list(loc.center), "size": list(loc.size),
                    "surface_z": round(loc.surface_z, 4)} for n, loc in self.locations.items()},
            "fixtures": [{"name": f.name, "kind": f.kind, "dims": [round(d, 4) for d in f.dims],
                          "pose": Pose.from_matrix(f.T_world_fixture).to_dict(), "support": f.support}
                         for f in self.fixtures.values()],
        }


def _box(spec: BoxSpec) -> Fixture:
    return Fixture(spec.name, "box", spec.size, geo.transform(geo.rot_z(spec.yaw), spec.position), spec.color,
                   spec.support)


def _cylinder(spec: CylinderSpec) -> Fixture:
    x, y, z = spec.position
    return Fixture(spec.name, "cylinder", (spec.radius, spec.height), geo.transform(t=(x, y, z + spec.height / 2)),
                   spec.color, spec.support)


def _shelf(spec: ShelfSpec) -> tuple[list[Fixture], list[Location]]:
    """Boards of a shelf and one location per compartment (``<name>_slot_<i>``, 1 from +y)."""
    b, d, h = spec.board, spec.depth, spec.height
    width = sum(spec.compartments) + b * (len(spec.compartments) + 1)
    T_world_shelf = geo.transform(geo.rot_z(spec.yaw), spec.position)

    def board(name: str, size: tuple, centre: tuple) -> Fixture:
        return Fixture(f"{spec.name}/{name}", "box", size, T_world_shelf @ geo.transform(t=centre), spec.color, True)

    parts = [board("bottom", (d, width, b), (d / 2, 0.0, -b / 2)),
             board("top", (d, width, b), (d / 2, 0.0, h + b / 2)),
             board("back", (b, width, h), (d + b / 2, 0.0, h / 2))]
    locations = []
    y = width / 2
    for i, inner in enumerate(spec.compartments):
        parts.append(board("side_left" if i == 0 else f"divider_{i}", (d, b, h), (d / 2, y - b / 2, h / 2)))
        y -= b
        centre = geo.apply(T_world_shelf, np.array([d / 2, y - inner / 2, 0.0]))
        locations.append(Location(f"{spec.name}_slot_{i + 1}", f"{spec.name}/bottom", (centre[0], centre[1]),
                                  (d, inner), spec.yaw, float(spec.position[2])))
        y -= inner
    parts.append(board("side_right", (d, b, h), (d / 2, y - b / 2, h / 2)))
    return parts, locations


def load_scene(path: str | Path, seed: int | None = None, catalogue: dict[str, ObjectModel] | None = None,
               objects: Collection[str] | None = None) -> Scene:
    """Load and resolve a scene file for one trial.

    Args:
        path: the scene YAML file.
        seed: trial seed for the declared variations; ``None`` gives the nominal scene.
        catalogue: object catalogue (default: the shipped one).
        objects: the object names a compiled tree refers to, or ``None``. Given, they bind the
            variation's choices: an unnamed entry with ``choices`` takes the choice so named (a named
            entry's object keeps its name whichever type is drawn), and an ``optional`` entry is
            present exactly when named; the seed still draws every pose.
            So one tree runs in every variation of its scene.
    """
    path = Path(path)
    doc = config.read_yaml(path)
    spec = config.build(SceneSpec, doc, error_cls=SceneError)
    catalogue = catalogue if catalogue is not None else load_catalogue()
    colors = load_color_table()
    fixtures: dict[str, Fixture] = {}
    locations: dict[str, Location] = {}

    def add_fixture(f: Fixture, key: tuple) -> None:
        if f.name in fixtures:
            raise doc.error(key, f"duplicate fixture name '{f.name}'", SceneError)
        fixtures[f.name] = f

    for i, b in enumerate(spec.boxes):
        add_fixture(_box(b), ("boxes", i, "name"))
    for i, c in enumerate(spec.cylinders):
        add_fixture(_cylinder(c), ("cylinders", i, "name"))
    for i, s in enumerate(spec.shelves):
        parts, slots = _shelf(s)
        for part in parts:
            add_fixture(part, ("shelves", i, "name"))
        locations.update({loc.name: loc for loc in slots})
    if spec.mount not in fixtures:
        raise doc.error(("mount",), f"unknown fixture '{spec.mount}'; fixtures: {', '.join(sorted(fixtures))}",
                        SceneError)
    for i, ls in enumerate(spec.locations):
        if ls.surface not in fixtures:
            raise doc.error(("locations", i, "surface"), f"unknown fixture '{ls.surface}'; fixtures: "
                            f"{', '.join(sorted(fixtures))}", SceneError)
        if ls.name in locations:
            raise doc.error(("locations", i, "name"), f"duplicate location name '{ls.name}'", SceneError)
        locations[ls.name] = Location(ls.name, ls.surface, ls.center, ls.size, ls.yaw, fixtures[ls.surface].top_z)
    robot_dir = config.CONFIG_ROOT / "robots" / spec.robot
    if not (robot_dir / "robot.yaml").is_file():
        known = sorted(p.name for p in (config.CONFIG_ROOT / "robots").iterdir() if (p / "robot.yaml").is_file())
        raise doc.error(("robot",), f"unknown robot '{spec.robot}'; known: {', '.join(known)}", SceneError)
    bound = None if objects is None else tuple(sorted(objects))
    placed, parameters = _place_objects(spec, doc, catalogue, colors, locations, seed, bound)
    return Scene(spec.name, str(path), seed, spec, robot_dir, spec.mount, fixtures, locations, placed, colors, bound,
                 parameters)


def _place_objects(spec: SceneSpec, doc: config.YamlDoc, catalogue: dict[str, ObjectModel], colors: ColorTable,
                   locations: dict[str, Location], seed: int | None,
                   bound: tuple[str, ...] | None) -> tuple[dict[str, PlacedObject], dict[str, str]]:
    for i, entry in enumerate(spec.objects):
        for key, name in [("type", entry.type)] + [(("choices", k), c) for k, c in enumerate(entry.choices)]:
            if name not in catalogue:
                raise doc.error(("objects", i) + (key if isinstance(key, tuple) else (key,)),
                                f"no mesh for object type '{name}' in the catalogue; known: "
                                f"{', '.join(sorted(catalogue))}", SceneError)
        if entry.location not in locations:
            raise doc.error(("objects", i, "location"), f"unknown location '{entry.location}'; known: "
                            f"{', '.join(sorted(locations))}", SceneError)
        for color in entry.liquid:
            if color not in colors.colors:
                raise doc.error(("objects", i, "liquid", color), f"unknown liquid colour '{color}'; known: "
                                f"{', '.join(sorted(colors.colors))}", SceneError)
    rng = np.random.default_rng(seed) if seed is not None else None
    for _ in range(_MAX_DRAWS):
        objects = variation.draw_objects(spec, doc, catalogue, locations, rng, bound)
        if not variation.overlapping(objects):
            return objects, variation.draw_task(spec, doc, objects, colors, rng)
        if rng is None:
            break
    raise SceneError(f"objects overlap on their surfaces{'' if seed is None else f' in every draw for seed {seed}'};"
                     " move them apart or narrow their 'vary' ranges", source=doc.source, key="objects")
