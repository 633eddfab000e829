"""Task success checks of the paper's three tasks, from the simulator's state.

* tight shelf: the target stands upright on the coaster;
* chemical lab: the target container holds liquid of the requested colour, with at most
  ``MAX_SPILL_ML`` spilled;
* grocery stocking: every bottle stands upright on the shelf, in one straight front-to-back row
  (lateral deviation from the row's line at most ``ROW_LATERAL`` m), each directly in front of the
  previous one (centre spacing between ``SPACING_MIN`` and ``SPACING_MAX`` m).
"""

from __future__ import annotations

import numpy as np

MAX_SPILL_ML = 10.0
ROW_LATERAL = 0.02
SPACING_MIN, SPACING_MAX = 0.06, 0.15


def check(sim, parameters: dict | None = None) -> tuple[bool, str]:
    """(success, reason) for the scene's task family."""
    scene = sim.scene
    if scene.spec.task is None:
        return False, "the scene declares no task"
    family = scene.spec.task.family
    parameters = {**scene.parameters, **(parameters or {})}
    if family == "tight_shelf":
        target = scene.role("target")
        obj = sim.object(target.name)
        if stands_on(sim, target.name, "coaster"):
            return True, ""
        stance = "upright" if obj.upright else "not upright"
        return False, f"'{target.name}' is {stance} at {obj.location or 'no location'}"
    if family == "chemical_lab":
        target = scene.role("target")
        color, wanted = sim.liquid_color(target.name), parameters.get("color", "green")
        if color == wanted and sim.state.spilled_ml <= MAX_SPILL_ML:
            return True, ""
        return False, (f"'{target.name}' holds {color or 'nothing'} (wanted {wanted}), "
                       f"{sim.state.spilled_ml:.1f} mL spilled (at most {MAX_SPILL_ML:g})")
    bottles = list(scene.objects)
    off = [n for n in bottles if not stands_on(sim, n, "shelf")]
    if off:
        return False, f"not standing on the shelf: {', '.join(off)}"
    xy = np.array([sim.object(n).T_world_object[:2, 3] for n in bottles])
    lateral = np.abs(xy[:, 1] - xy[:, 1].mean()).max()
    gaps = -np.diff(xy[:, 0])  # each one in front of (nearer the robot than) the previous
    if lateral > ROW_LATERAL:
        return False, f"the row bends {lateral * 1000:.0f} mm sideways (at most {ROW_LATERAL * 1000:.0f} mm)"
    if np.any(gaps < SPACING_MIN) or np.any(gaps > SPACING_MAX):
        spacing = np.round(gaps * 1000).astype(int).tolist()
        return False, (f"spacing {spacing} mm outside {SPACING_MIN * 1000:.0f}-{SPACING_MAX * 1000:.0f} mm, "
                       "or not each in front of the previous")
    return True, ""


def stands_on(sim, name: str, location: str) -> bool:
    """Whether object ``name`` stands upright on ``location``'s surface, inside its rectangle (a
    shelf's compartment is a location of its own, on the same surface)."""
    obj, loc = sim.object(name), sim.scene.locations[location]
    T = obj.T_world_object
    return bool(obj.upright and loc.contains(T[:2, 3]) and abs(T[2, 3] - loc.surface_z) < 0.005)
