"""Shaped motions: the candidates a skill's last inch is tried with, in order.

A skill's policy (grasp, place, pour, or the paper's plain alignment) turns a demonstration into
tool waypoints in the robot's base frame for the object at its estimated pose. When the first
fails to plan, the next candidate is tried: the object's pose perturbed by the
:class:`PerturbationSchedule` (a pose estimate a few millimetres or degrees off), then, for an
object whose yaw is free, the motion from other sides of it. Each candidate keeps the offset
``(dx, dy, dz, dyaw)`` (m, m, m, rad, in the object frame) that produced it, for the planner's
failure reasons. The last-inch planner (:mod:`delta_bt.motion.last_inch`) plans candidates
as they come and knows nothing of which policy shaped them.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skill_config import POLICIES
from delta_bt.skills.retarget import facing_base, facing_yaw, retarget, to_base

#: Other sides (rad, about the object's axis from the first) a motion of an object whose yaw is
#: free is tried from when every perturbation of the first fails (``config/skills.yaml``:
#: grasp.turns_deg): a neighbour, a handle or the arm's reach may stand in the way of the first.
TURNS = tuple(float(t) for t in np.radians(POLICIES.grasp.turns_deg))

Offset = tuple[float, float, float, float]
UNPERTURBED: Offset = (0.0, 0.0, 0.0, 0.0)


_PERTURB = POLICIES.perturb


@dataclass(frozen=True)
class PerturbationSchedule:
    """Object-pose perturbations tried in order after the unperturbed pose: each translation
    magnitude (m) along ±x, ±y, ±z, then each yaw (rad) both ways, all within the bounds; the
    defaults are ``config/skills.yaml``'s perturb."""

    translations: tuple[float, ...] = tuple(_PERTURB.translations)
    rotations: tuple[float, ...] = tuple(float(np.radians(r)) for r in _PERTURB.rotations_deg)
    max_translation: float = _PERTURB.max_translation
    max_rotation: float = float(np.radians(_PERTURB.max_rotation_deg))

    @classmethod
    def for_attempt(cls, attempt: int) -> PerturbationSchedule:
        """The schedule of a skill's ``attempt`` (0 the first): the default, then on a retry k one
        perturbation of k + 1 times ``config/skills.yaml``'s retry steps each way."""
        if attempt == 0:
            return cls()
        return cls(translations=(_PERTURB.retry_translation * (attempt + 1),),
                   rotations=(float(np.radians(_PERTURB.retry_rotation_deg * (attempt + 1))),))

    def offsets(self) -> list[Offset]:
        """(dx, dy, dz, dyaw) in the object frame, the unperturbed pose first."""
        out = [UNPERTURBED]
        for d in self.translations:
            if d <= self.max_translation:
                for axis in range(3):
                    for sign in (1.0, -1.0):
                        offset = [0.0, 0.0, 0.0, 0.0]
                        offset[axis] = sign * d
                        out.append(tuple(offset))
        for r in self.rotations:
            if r <= self.max_rotation:
                out += [(0.0, 0.0, 0.0, r), (0.0, 0.0, 0.0, -r)]
        return out


@dataclass(frozen=True)
class Candidate:
    """One shaped motion: tool waypoints (N, 4, 4) in the base frame, and the object-pose offset
    (m, m, m, rad; the object frame) it was shaped for."""

    waypoints: np.ndarray
    offset: Offset


def perturbed(T_base_obj: np.ndarray, offset: Offset) -> np.ndarray:
    """``T_base_obj`` moved by ``offset`` in its own frame: the translation, then the yaw."""
    return T_base_obj @ geo.transform(geo.rot_z(offset[3]), offset[:3])


def turned(T_base_obj: np.ndarray, turn: float) -> np.ndarray:
    """``T_base_obj`` turned by ``turn`` (rad) about its own z axis."""
    return T_base_obj @ geo.transform(geo.rot_z(turn))


def sides(T_base_obj: np.ndarray, schedule: PerturbationSchedule, turns=()) -> Iterator[tuple[np.ndarray, Offset]]:
    """Object poses to shape a motion for, with their offsets: ``T_base_obj`` perturbed by each
    of the ``schedule``'s offsets, then turned by each of ``turns`` (rad), unperturbed."""
    for offset in schedule.offsets():
        yield perturbed(T_base_obj, offset), offset
    for turn in turns:
        yield turned(T_base_obj, turn), (0.0, 0.0, 0.0, float(turn))


def aligned(T_base_obj: np.ndarray, T_obj_ee: np.ndarray, T_base_current: np.ndarray, schedule: PerturbationSchedule,
            symmetric: bool = False, about_vertical: bool = False) -> Iterator[Candidate]:
    """The paper's retargeting (:func:`delta_bt.skills.retarget.retarget`) at each perturbation:
    the demonstration ``T_obj_ee`` (N, 4, 4, the object frame) rotated about its target to start
    from the current end effector ``T_base_current``. A rotationally ``symmetric`` object is
    turned first so that the demonstration already approaches from that side
    (:func:`delta_bt.skills.retarget.facing_yaw`); ``about_vertical`` keeps a held object upright."""
    T_base = facing_yaw(T_base_obj, T_obj_ee, T_base_current) if symmetric else T_base_obj
    for T_obj, offset in sides(T_base, schedule):
        yield Candidate(retarget(T_obj, T_obj_ee, T_base_current, about_vertical=about_vertical), offset)


def as_demonstrated(T_base_ref: np.ndarray, T_ref_tool: np.ndarray, schedule: PerturbationSchedule,
                    turns=()) -> Iterator[Candidate]:
    """The demonstration ``T_ref_tool`` (N, 4, 4, in the reference frame) used as it is about the
    reference at each perturbation, then from each of ``turns`` (rad) about it: a place, whose
    frame's yaw was chosen for the arm (a symmetric object's turns, where its yaw is free)."""
    for T_ref, offset in sides(T_base_ref, schedule, turns):
        yield Candidate(to_base(T_ref, T_ref_tool), offset)


def pour(T_base_container: np.ndarray, T_ref_tool: np.ndarray, schedule: PerturbationSchedule,
         turns=TURNS) -> Iterator[Candidate]:
    """A pour's tool waypoints (N, 4, 4, in the container's frame) about a round container: turned
    so that the final tool axis points along the ray from the base
    (:func:`delta_bt.skills.retarget.facing_base`; the wrist then rolls beside the container),
    used as demonstrated about it at each perturbation, then from each of ``turns`` (rad)."""
    return as_demonstrated(facing_base(T_base_container, T_ref_tool), T_ref_tool, schedule, turns)
