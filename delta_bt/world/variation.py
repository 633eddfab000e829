"""One trial's variation of a scene file: which objects, where, and what the task asks.

A seed draws, in this order, so that a seed's earlier draws stay the same when a scene file adds
later ones:

1. per object entry, in file order: its type among ``choices``, its offsets within ``vary``, and
   whether an ``optional`` entry is present;
2. per ``swap`` group (in order of first appearance): a permutation of the group's places, so that
   its objects trade their locations and positions (the tight shelf's three compartments);
3. the task: which of the entries with ``role: target`` is the target (the nominal scene takes the
   first), then each of ``task.choices`` in key order. A ``color`` parameter is drawn only among
   the colours the scene's liquids can make in the drawn target (:func:`makeable_colors`).

Draws whose footprints overlap are redrawn by the caller (:func:`overlapping`).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.errors import SceneError
from delta_bt.world.liquids import ColorTable, Liquid
from delta_bt.world.objects import ObjectModel
from delta_bt.world.scene_spec import SceneSpec

#: Minimum gap (m) between the footprints of two objects drawn on one surface.
MIN_GAP = 0.01


def draw_objects(spec: SceneSpec, doc: config.YamlDoc, catalogue: dict[str, ObjectModel], locations: dict,
                 rng: np.random.Generator | None, bound: tuple[str, ...] | None) -> dict:
    """The objects of one draw (:class:`delta_bt.world.scene.PlacedObject` by name); ``rng`` None is
    the nominal scene."""
    from delta_bt.world.scene import PlacedObject  # the scene module draws through this one

    drawn = []
    for entry in spec.objects:
        kind, dx, dy, dyaw, absent = entry.type, 0.0, 0.0, 0.0, False
        if rng is not None:  # every draw is made, bound or not, so that a seed's poses stay the same
            if entry.choices:
                kind = entry.choices[int(rng.integers(len(entry.choices)))]
            dx, dy, dyaw = (float(rng.uniform(*r)) for r in (entry.vary.x, entry.vary.y, entry.vary.yaw))
            absent = entry.optional and rng.random() < 0.5
        if bound is not None:  # an unnamed entry's choice is named by its type; a named one's stays drawn
            kind = kind if entry.name else next((c for c in entry.choices if c in bound), kind)
            absent = entry.optional and (entry.name or kind) not in bound
        drawn.append((kind, dx, dy, dyaw, absent))
    places = [(entry.location, entry.position) for entry in spec.objects]
    if rng is not None:
        places = swapped(places, [entry.swap for entry in spec.objects], rng)
    objects: dict = {}
    for i, (entry, (kind, dx, dy, dyaw, absent), (where, position)) in enumerate(zip(spec.objects, drawn, places)):
        if absent:
            continue
        model = catalogue[kind]
        name = entry.name or kind
        if name in objects:
            if entry.name:
                raise doc.error(("objects", i, "name"), f"duplicate object name '{name}'", SceneError)
            name = next(f"{kind}_{k}" for k in range(2, 100) if f"{kind}_{k}" not in objects)
        loc = locations[where]
        c, s = np.cos(loc.yaw), np.sin(loc.yaw)
        ox, oy = position[0] + dx, position[1] + dy
        xy = (loc.center[0] + c * ox - s * oy, loc.center[1] + s * ox + c * oy)
        T = geo.transform(geo.rot_z(loc.yaw + entry.yaw + dyaw), (xy[0], xy[1], loc.surface_z))
        if not model.has_opening and entry.liquid:
            raise doc.error(("objects", i, "liquid"), f"'{kind}' has no opening to hold liquid", SceneError)
        liquid = Liquid(dict(entry.liquid))
        if liquid.volume_ml > model.capacity_ml:
            raise doc.error(("objects", i, "liquid"), f"{liquid.volume_ml:.0f} mL exceeds the capacity of '{kind}' "
                            f"({model.capacity_ml:.0f} mL)", SceneError)
        objects[name] = PlacedObject(name, kind, model, T, liquid, where, role=entry.role)
    return objects


def swapped(places: list, groups: list[str], rng: np.random.Generator) -> list:
    """``places`` (one per entry) with those of each non-empty ``groups`` label permuted among
    themselves, one ``rng.permutation`` per group in order of first appearance."""
    out = list(places)
    for label in dict.fromkeys(g for g in groups if g):
        members = [i for i, g in enumerate(groups) if g == label]
        for i, j in zip(members, rng.permutation(len(members))):
            out[i] = places[members[j]]
    return out


def overlapping(objects: dict) -> bool:
    """Whether two objects' footprints (with :data:`MIN_GAP`) overlap."""
    items = list(objects.values())
    for i, a in enumerate(items):
        for b in items[i + 1:]:
            if np.linalg.norm(a.T_world_object[:2, 3] - b.T_world_object[:2, 3]) < (
                    a.model.footprint_radius + b.model.footprint_radius + MIN_GAP):
                return True
    return False


def makeable_colors(target, others: list, colors: ColorTable) -> set[str]:
    """The colours that pouring all of one or more of ``others``' liquids into ``target`` can make
    (each a :class:`PlacedObject`), within the target's capacity; the target's own liquid stays."""
    sources = [o.liquid.volumes for o in others if o.liquid.volume_ml > 0.0]
    made = set()
    for k in range(1, len(sources) + 1):
        for chosen in combinations(sources, k):
            mixture = Liquid(dict(target.liquid.volumes))
            for volumes in chosen:
                mixture.add(volumes)
            if mixture.volume_ml <= target.model.capacity_ml:
                made.add(mixture.color(colors))
    return made


def draw_task(spec: SceneSpec, doc: config.YamlDoc, objects: dict, colors: ColorTable,
              rng: np.random.Generator | None) -> dict[str, str]:
    """Choose the target among the objects of ``role: target`` entries (the others' role is
    cleared in ``objects``) and return the task's parameters for this trial."""
    task = spec.task
    if task is None:
        return {}
    targets = [o for o in objects.values() if o.role == "target"]
    target = None
    if targets:
        target = targets[int(rng.integers(len(targets)))] if rng is not None and len(targets) > 1 else targets[0]
        for other in targets:
            if other is not target:
                other.role = ""
    parameters = dict(task.parameters)
    for key in sorted(task.choices):
        options = list(task.choices[key])
        if key == "color" and target is not None:
            made = makeable_colors(target, [o for o in objects.values() if o is not target], colors)
            options = [c for c in options if c in made]
            if not options:
                raise doc.error(("task", "choices", key), f"none of {', '.join(task.choices[key])} can be made in "
                                f"'{target.name}' from the scene's liquids; they make: "
                                f"{', '.join(sorted(made)) or 'nothing'}", SceneError)
        if rng is not None:
            parameters[key] = options[int(rng.integers(len(options)))]
        else:
            parameters.setdefault(key, options[0])
    return parameters
