"""Geometric state -> symbolic facts: which location each object stands at, and the PDDL atoms
of a scene and robot state.

An atom is a tuple ``(predicate, arg, ...)``, e.g. ``("at", "beaker", "shelf")``.
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.world.robot_state import HOME, RobotState
from delta_bt.world.scene import PlacedObject, Scene

Atom = tuple[str, ...]

#: An object stands at a location when its base is within this height (m) of the location's
#: surface and it is upright within UPRIGHT_TILT (rad).
SURFACE_TOLERANCE = 0.01
UPRIGHT_TILT = np.radians(10.0)


def locate(scene: Scene, obj: PlacedObject) -> str | None:
    """The location ``obj`` stands at, from its pose: the first of the scene's declared locations
    whose rectangle holds its base centre at the surface height. ``None`` when it stands nowhere
    named (held, fallen, between locations)."""
    T = obj.T_world_object
    if geo.tilt_angle(T[:3, :3]) > UPRIGHT_TILT:
        return None
    for spec in scene.spec.locations:
        loc = scene.locations[spec.name]
        if abs(T[2, 3] - loc.surface_z) <= SURFACE_TOLERANCE and loc.contains(T[:2, 3]):
            return spec.name
    return None


def planning_locations(scene: Scene) -> list[str]:
    """Locations the planner may name: the scene's declared ones and the home view."""
    return [HOME] + [loc.name for loc in scene.spec.locations]


def scene_facts(scene: Scene, objects: dict[str, PlacedObject], state: RobotState) -> frozenset[Atom]:
    """PDDL atoms of the objects' geometric state and the robot state."""
    atoms: set[Atom] = {("home-view", HOME), ("facing", state.facing)}
    atoms.add(("holding", state.held) if state.held else ("handempty",))
    if state.held and state.picked_from:
        atoms.add(("picked-from", state.held, state.picked_from))
    if state.arm_ready:
        atoms.add(("arm-ready",))
    for name, obj in objects.items():
        if obj.model.has_opening:
            atoms.add(("container", name))
        where = locate(scene, obj) if name != state.held else None
        if where is not None:
            atoms.add(("at", name, where))
    atoms.update(("saved", name) for name in state.saved)
    return frozenset(atoms)
