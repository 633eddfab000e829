"""A grasp's shaped motions: from the robot's side, entering straight, centred between obstacles.

Every catalogue body is a solid of revolution where the fingers close (a handle is checked as
part of the mesh by the planner), so a grasp's yaw about the object's axis is free whatever the
object: the demonstrated object's yaw says nothing about this one's. The policy, in order:

1. Face the base: turn the object frame so that the final tool axis points along the ray from the
   robot's base (:func:`delta_bt.skills.retarget.facing_base`), the way an arm reaches most easily.
2. Between walls (a compartment's dividers) turn the grasp about the vertical so that its straight
   entry runs along them (``corridor.entry_turn``); every perturbation is tried about that side,
   then the unturned grasp, unperturbed. Without walls, every perturbation about the first side.
3. Then the same grasp from each of ``turns`` about the object, unperturbed: a neighbour may stand
   in the way of the first side.
4. Each side is shifted along the closing axis so that the open fingers centre in their corridor
   (``corridor.centred``), then perturbed, retargeted (the paper's alignment towards the current
   end effector) and its last ``straight`` metres laid on the grasp axis after ``gap`` metres to
   turn onto it (:func:`delta_bt.skills.retarget.straighten`).
5. Last, the first side's grasp tilted down about its closing axis by each of ``pitches``
   (:func:`pitched`), unperturbed: a level hand cannot reach an object low and far from the base.

The corridor geometry (the map's walls and obstacles, the fingers' size) comes from the caller
through :class:`Corridor`, so the policy itself is pure.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Protocol

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skill_config import POLICIES
from delta_bt.skills.retarget import facing_base, retarget, straighten
from delta_bt.skills.shaping import TURNS, UNPERTURBED, Candidate, PerturbationSchedule, perturbed, turned

#: m, a grasp's straight last stretch and the room before it to turn onto it (``config/skills.yaml``:
#: grasp.straight, grasp.straight_gap).
STRAIGHT, STRAIGHT_GAP = POLICIES.grasp.straight, POLICIES.grasp.straight_gap
#: m, the opening beyond the object's diameter when approaching a grasp, and the one tried first on
#: a glass where the space allows (``config/skills.yaml``: grasp.clearance, grasp.wide_clearance).
CLEARANCE, WIDE_CLEARANCE = POLICIES.grasp.clearance, POLICIES.grasp.wide_clearance
#: rad, the downward tilts of a grasp tried after every level one (``config/skills.yaml``: grasp.pitches_deg).
PITCHES = tuple(np.radians(POLICIES.grasp.pitches_deg))


def openings(diameter: float, stroke: float, transparent: bool = True) -> tuple[float, ...]:
    """The finger openings (m) a grasp of an object ``diameter`` m wide tries, widest first: for a
    ``transparent`` one, whose outline-based pose may be a centimetre off, with
    :data:`WIDE_CLEARANCE`; then with :data:`CLEARANCE` (an opaque object's pose is within a
    millimetre or two, and wider fingers only sweep closer to its neighbours); each within the
    gripper's ``stroke`` (m; the wide one only when it is wider)."""
    least = min(stroke, diameter + CLEARANCE)
    wide = min(stroke, diameter + WIDE_CLEARANCE)
    return (wide, least) if transparent and wide > least + 1e-6 else (least,)


def at_grasp_band(T_obj_ee: np.ndarray, band: tuple[float, float], symmetric: bool) -> np.ndarray:
    """The pick demonstration ``T_obj_ee`` (N, 4, 4, the object frame) shifted along the object's
    axis so that its grasp lands in the middle of this object's grasp ``band`` (m above its base;
    the demonstrated object's grasp height does not transfer), and for a ``symmetric`` object
    sideways and in roll so that the fingers close level about the axis: the parsed grasp's
    sideways offset (a few mm) and roll (a degree or two) are demonstration error, and the fingers
    have only millimetres to spare in a tight shelf."""
    T = np.array(T_obj_ee, dtype=float)
    lo, hi = band
    T[:, 2, 3] += (lo + hi) / 2 - T[-1, 2, 3]
    if symmetric:
        approach = T[-1, :2, 2] / max(np.linalg.norm(T[-1, :2, 2]), 1e-9)
        offset = T[-1, :2, 3]
        T[:, :2, 3] -= offset - approach * float(offset @ approach)
        # Level the closing axis (the tool's y) too: a parsed roll of a degree or two tilts the
        # fingers across the whole height of a bottle.
        z = T[-1, :3, 2]
        y = np.cross([0.0, 0.0, 1.0], z)
        if np.linalg.norm(y) > 1e-6:
            y = y / np.linalg.norm(y) * np.sign(float(y @ T[-1, :3, 1]) or 1.0)
            R_level = np.column_stack([np.cross(y, z), y, z])
            T[:, :3, :3] = T[:, :3, :3] @ (T[-1, :3, :3].T @ R_level)
    return T


class Corridor(Protocol):
    """Where the open fingers fit around a grasp (:class:`delta_bt.motion.corridor.GraspCorridor`)."""

    def entry_turn(self, T_base_grasp: np.ndarray) -> float:
        """The turn (rad) about the vertical through the grasp that lays its straight entry along
        the walls beside it (0 without walls)."""

    def centred(self, T_base_obj: np.ndarray, T_obj_grasp: np.ndarray) -> np.ndarray:
        """``T_base_obj`` moved along the grasp's closing axis so that the fingers centre in their corridor."""


def grasp_sides(T_base_obj: np.ndarray, T_obj_grasp: np.ndarray, schedule: PerturbationSchedule, corridor: Corridor,
                turns=TURNS) -> Iterator[tuple[np.ndarray, tuple[float, float, float, float]]]:
    """The object poses (4, 4) a grasp ending in ``T_obj_grasp`` (the object frame) is shaped for,
    each centred and perturbed, with its offset (steps 1-4 of the module docstring)."""
    T_base = facing_base(T_base_obj, T_obj_grasp[None])
    turn = corridor.entry_turn(T_base @ T_obj_grasp)
    first = [(turned(T_base, turn), schedule.offsets())] if turn else []
    first.append((T_base, schedule.offsets() if not first else [UNPERTURBED]))
    for T_side, offsets in first:
        T_side = corridor.centred(T_side, T_obj_grasp)
        for offset in offsets:
            yield perturbed(T_side, offset), offset
    for t in turns:
        yield corridor.centred(turned(T_base, t), T_obj_grasp), (0.0, 0.0, 0.0, float(t))


def pitched(T_obj_ee: np.ndarray, angle: float) -> np.ndarray:
    """The demonstration ``T_obj_ee`` (N, 4, 4, the object frame, ending in the grasp) turned about
    its grasp's closing axis (the final tool y) through the grasp point, so that the final approach
    (tool z) descends by ``angle`` (rad) more: the fingers close at the same point, level, with the
    hand above the object instead of beside it."""
    grasp_pose = T_obj_ee[-1]
    point, approach = grasp_pose[:3, 3], grasp_pose[:3, 2]
    R = geo.axis_angle_to_matrix(grasp_pose[:3, 1], angle)
    if (R @ approach)[2] > approach[2]:
        R = geo.axis_angle_to_matrix(grasp_pose[:3, 1], -angle)
    return geo.transform(R, point - R @ point)[None] @ T_obj_ee


def grasp(T_base_obj: np.ndarray, T_obj_ee: np.ndarray, T_base_current: np.ndarray, schedule: PerturbationSchedule,
          corridor: Corridor, straight: float = STRAIGHT, gap: float = STRAIGHT_GAP,
          turns=TURNS, pitches=PITCHES) -> Iterator[Candidate]:
    """A grasp's candidate motions: the demonstration ``T_obj_ee`` (N, 4, 4, the object frame,
    ending in the grasp) for the object at ``T_base_obj``, with the end effector now at
    ``T_base_current`` (the module docstring)."""
    for T_obj, offset in grasp_sides(T_base_obj, T_obj_ee[-1], schedule, corridor, turns):
        yield Candidate(straighten(retarget(T_obj, T_obj_ee, T_base_current), straight, gap), offset)
    for angle in pitches:
        tilted = pitched(T_obj_ee, angle)
        T_obj = corridor.centred(facing_base(T_base_obj, tilted[-1][None]), tilted[-1])
        yield Candidate(straighten(retarget(T_obj, tilted, T_base_current), straight, gap), UNPERTURBED)
