"""An instruction's goal judged against the world's state (SIMULATION ONLY: it reads the truth).

A goal is a conjunction of the domain's atoms (what the planner backend gave with its skeleton,
recorded in the tree file). Each atom that names the world is judged geometrically:

* ``(at o l)``: ``o`` stands upright on ``l``'s surface, inside its rectangle;
* ``(holding o)`` / ``(handempty)``: what the gripper holds;
* ``(poured s d)``: ``d`` holds liquid of every colour ``s`` held at the start (the colour that
  makes then follows from the mixing rules), and at most :data:`~delta_bt.eval.tasks.MAX_SPILL_ML`
  was spilled in all;
* ``(liquid-color c k)``: the liquid in ``c`` shows colour ``k`` by the mixing rules (a result
  condition: the plan is checked against the pours that make it);
* ``(in-front-of o r)``: both stand upright on one location and ``o`` is displaced from ``r``
  towards the location's front (against its depth axis, the location's own x) by
  :data:`~delta_bt.eval.tasks.SPACING_MIN` to ``SPACING_MAX`` m, at most ``ROW_LATERAL`` m aside;
* ``(between o a b)``: ``o`` stands upright on a location, on the segment from ``a`` to ``b``
  (strictly between their centres, at most ``ROW_LATERAL`` m aside).

Atoms about the robot's own bookkeeping (``facing``, ``saved``, ``mapped`` ...) are not
conditions on the world and are not judged.
"""

from __future__ import annotations

import itertools

import numpy as np

from delta_bt.eval.tasks import MAX_SPILL_ML, ROW_LATERAL, SPACING_MAX, SPACING_MIN, stands_on

#: The predicates that state something about the world (the others are the robot's bookkeeping).
WORLD_PREDICATES = ("at", "holding", "handempty", "poured", "in-front-of", "between", "liquid-color")


#: Most renamings of indistinguishable objects tried (4 identical objects: 24).
MAX_RENAMINGS = 24


def unmet(goal, sim, initial) -> list[tuple[tuple, str]]:
    """The goal atoms (sorted) that the world ``sim`` (SIMULATION ONLY) does not satisfy, each with
    why; ``initial`` is the scene as the run started (the liquids the sources held).

    Objects nothing tells apart (the same type, the same liquid, at the same location when the run
    started: two cola bottles side by side) are interchangeable: "the second cola bottle" is a
    name for one of them, not something the robot can see, so the goal is met when it holds for
    the objects renamed among themselves."""
    missed = _unmet_as_named(goal, sim, initial)
    if missed and initial is not None:
        for renaming in _renamings(goal, initial):
            if not _unmet_as_named({tuple(renaming.get(w, w) for w in atom) for atom in goal}, sim, initial):
                return []
    return missed


def _renamings(goal, initial):
    """Each renaming (name -> name) that permutes the goal's objects among those indistinguishable
    from them, the identity left out; at most :data:`MAX_RENAMINGS`."""
    named = {w for atom in goal for w in atom[1:] if w in initial.objects}

    def looks(name):
        obj = initial.objects[name]
        return obj.type, obj.location, tuple(sorted((c, round(v, 3)) for c, v in obj.liquid.volumes.items()))

    classes: dict = {}
    for name in sorted(initial.objects):
        classes.setdefault(looks(name), []).append(name)
    groups = [g for g in classes.values() if len(g) > 1 and named & set(g)]
    count = 0
    for orders in itertools.product(*(itertools.permutations(g) for g in groups)):
        renaming = {a: b for g, order in zip(groups, orders) for a, b in zip(g, order) if a != b}
        if not renaming:
            continue
        count += 1
        if count > MAX_RENAMINGS:
            return
        yield renaming


def _unmet_as_named(goal, sim, initial) -> list[tuple[tuple, str]]:
    missed = []
    for atom in sorted(goal):
        if atom[0] not in WORLD_PREDICATES:
            continue
        why = _why_not(atom, sim, initial)
        if why:
            missed.append((atom, why))
    pours = [a for a in goal if a[0] == "poured"]
    if pours and sim.state.spilled_ml > MAX_SPILL_ML:
        missed.append((pours[0], f"{sim.state.spilled_ml:.1f} mL spilled (at most {MAX_SPILL_ML:g})"))
    return missed


def _why_not(atom: tuple, sim, initial) -> str:
    kind, args = atom[0], atom[1:]
    held = sim.held_object
    if kind == "handempty":
        return f"the gripper holds '{held}'" if held else ""
    if kind == "holding":
        return "" if held == args[0] else f"the gripper holds {repr(held) if held else 'nothing'}"
    if kind == "at":
        return "" if stands_on(sim, *args) else _where(sim, args[0])
    if kind == "poured":
        source, target = args
        wanted = {c for c, ml in initial.objects[source].liquid.volumes.items() if ml > 0}
        has = {c for c, ml in sim.object(target).liquid.volumes.items() if ml > 0}
        missing = sorted(wanted - has)
        color = sim.liquid_color(target) or "nothing"
        return f"'{target}' holds {color}, without {source}'s {' and '.join(missing)}" if missing else ""
    if kind == "liquid-color":
        shows = sim.liquid_color(args[0])
        return "" if shows == args[1] else f"'{args[0]}' holds {shows or 'nothing'} (wanted {args[1]})"
    if kind == "in-front-of":
        return _in_front(sim, *args)
    return _between(sim, *args)


def _where(sim, name: str) -> str:
    obj = sim.object(name)
    return f"'{name}' is {'upright' if obj.upright else 'not upright'} at {obj.location or 'no location'}"


def _standing(sim, name: str) -> str | None:
    """The location ``name`` stands upright on, or None."""
    obj = sim.object(name)
    return obj.location if obj.location and stands_on(sim, name, obj.location) else None


def _in_front(sim, name: str, ref: str) -> str:
    here, there = _standing(sim, name), _standing(sim, ref)
    if here is None or here != there:
        return f"{_where(sim, name)}, '{ref}' at {there or 'no location'}: not on one location"
    location = sim.scene.locations[here]
    front = -np.array([np.cos(location.yaw), np.sin(location.yaw)])  # against the depth axis
    offset = sim.object(name).T_world_object[:2, 3] - sim.object(ref).T_world_object[:2, 3]
    along, aside = float(offset @ front), float(abs(offset @ np.array([-front[1], front[0]])))
    if SPACING_MIN <= along <= SPACING_MAX and aside <= ROW_LATERAL:
        return ""
    return (f"'{name}' is {along * 1000:.0f} mm in front of '{ref}' and {aside * 1000:.0f} mm aside "
            f"(wanted {SPACING_MIN * 1000:.0f}-{SPACING_MAX * 1000:.0f} mm in front, at most "
            f"{ROW_LATERAL * 1000:.0f} mm aside)")


def _between(sim, name: str, a: str, b: str) -> str:
    if _standing(sim, name) is None:
        return _where(sim, name)
    p, pa, pb = (sim.object(n).T_world_object[:2, 3] for n in (name, a, b))
    segment = pb - pa
    s = float((p - pa) @ segment / max(float(segment @ segment), 1e-12))
    aside = float(np.linalg.norm(p - (pa + s * segment)))
    if 0.0 < s < 1.0 and aside <= ROW_LATERAL:
        return ""
    return f"'{name}' is not between '{a}' and '{b}' ({aside * 1000:.0f} mm off their line)"
