"""The scene file format (``config/scenes/*.yaml``) as typed dataclasses.

See ``config/README.md`` for the format with an example. All positions are in the world frame,
which is the robot's base frame: x forward, y left, z up, the robot's mounting surface at z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal


@dataclass(frozen=True)
class BoxSpec:
    """An axis-aligned (after ``yaw``) box fixture: ``size`` (m) and centre ``position`` (m)."""

    name: str
    size: tuple[float, float, float]
    position: tuple[float, float, float]
    yaw: float = 0.0
    color: tuple[float, float, float, float] = (0.6, 0.5, 0.4, 1.0)
    support: bool = True

    def __post_init__(self) -> None:
        if min(self.size) <= 0.0:
            raise ValueError("box size must be positive")


@dataclass(frozen=True)
class CylinderSpec:
    """An upright cylinder fixture (e.g. a coaster): ``radius``, ``height`` (m), base centre ``position``."""

    name: str
    radius: float
    height: float
    position: tuple[float, float, float]
    color: tuple[float, float, float, float] = (0.3, 0.3, 0.3, 1.0)
    support: bool = True

    def __post_init__(self) -> None:
        if self.radius <= 0.0 or self.height <= 0.0:
            raise ValueError("cylinder radius and height must be positive")


@dataclass(frozen=True)
class ShelfSpec:
    """A shelf unit made of boards: a bottom board, side panels, a back panel and dividers.

    ``position`` is the centre of the bottom board's top face's front edge (m); the shelf's depth
    runs along +x after ``yaw``. ``compartments`` lists the inner widths (m) left to right as seen
    from the robot (from +y to -y); dividers and side panels are ``board`` thick.
    """

    name: str
    position: tuple[float, float, float]
    depth: float
    height: float
    compartments: tuple[float, ...]
    board: float = 0.015
    yaw: float = 0.0
    color: tuple[float, float, float, float] = (0.75, 0.6, 0.45, 1.0)

    def __post_init__(self) -> None:
        if not self.compartments or min(self.compartments) <= 0.0:
            raise ValueError("a shelf needs at least one compartment of positive width")
        if self.depth <= 0.0 or self.height <= 0.0 or self.board <= 0.0:
            raise ValueError("shelf depth, height and board thickness must be positive")


@dataclass(frozen=True)
class LocationSpec:
    """A named place on the top of fixture ``surface``: rectangle ``size`` (m) centred at ``center`` (x, y)."""

    name: str
    surface: str
    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0


@dataclass(frozen=True)
class VariationSpec:
    """Per-trial variation of one object: offsets (m, rad) added to the nominal pose."""

    x: tuple[float, float] = (0.0, 0.0)
    y: tuple[float, float] = (0.0, 0.0)
    yaw: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for label, (low, high) in (("x", self.x), ("y", self.y), ("yaw", self.yaw)):
            if low > high:
                raise ValueError(f"variation {label}: low {low} is above high {high}")


@dataclass(frozen=True)
class ObjectEntry:
    """An object placed in the scene.

    ``type`` is a catalogue name; ``choices`` (optional) the catalogue names a trial draws from
    instead. ``name`` defaults to the drawn type. ``position`` is (x, y) on the ``location``'s
    surface. ``liquid`` gives mL per colour. ``optional`` objects are left out of half the trials.
    ``role`` marks the object a task instruction is about (``target``); when several entries have
    it, a trial draws which one. Entries with the same ``swap`` label trade their locations and
    positions per trial (:mod:`delta_bt.world.variation`).
    """

    type: str
    location: str
    position: tuple[float, float]
    name: str | None = None
    choices: tuple[str, ...] = ()
    yaw: float = 0.0
    liquid: dict[str, float] = field(default_factory=dict)
    vary: VariationSpec = field(default_factory=VariationSpec)
    optional: bool = False
    role: str = ""
    swap: str = ""


@dataclass(frozen=True)
class TaskSpec:
    """The paper task a scene is built for, with its instruction template: ``{target}`` stands for
    the object with role ``target``; other ``{fields}`` come from ``parameters``, the nominal
    scene's values. A trial draws each field of ``choices`` among its values (a ``color`` only
    among those the scene's liquids can make in the target); the nominal scene takes
    ``parameters``' value, else the first choice."""

    family: Literal["tight_shelf", "chemical_lab", "grocery_stocking"]
    instruction: str
    parameters: dict[str, str] = field(default_factory=dict)
    choices: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key, options in self.choices.items():
            if not options:
                raise ValueError(f"choices.{key} lists no value")


@dataclass(frozen=True)
class SceneSpec:
    """A whole scene file."""

    name: str
    robot: str
    mount: str
    objects: tuple[ObjectEntry, ...]
    locations: tuple[LocationSpec, ...]
    boxes: tuple[BoxSpec, ...] = ()
    cylinders: tuple[CylinderSpec, ...] = ()
    shelves: tuple[ShelfSpec, ...] = ()
    task: TaskSpec | None = None
    description: str = ""
