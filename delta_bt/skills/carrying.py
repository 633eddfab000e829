"""Carrying what the hand holds: how far a held container may tilt on the way, the tool pose that
holds it upright, and a demonstration's object poses carried over to the object as held.

A container the robot holds may hold liquid that it cannot see (the glass and the liquid are
both transparent to its depth, and a pour leaves an unknown rest). Liquid leaves over the rim
once the tilt passes the container's pour threshold (``ObjectModel.pour_threshold``), so every
motion between two skills keeps a held container's axis within :data:`CARRY_TILT` of the
vertical; only a pour's own last inch tilts it further, as demonstrated.
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skills.retarget import hand_yaw
from delta_bt.world.objects import ObjectModel

#: The most (rad) a carried container tilts from the vertical between skills. The eye-in-hand
#: camera looks down at a location from 0.30 m back and 0.38 m up (``bt/views.py``: VIEW_BACK,
#: VIEW_UP plus VIEW_AIM, aimed at the surface while holding), which tilts what the gripper holds
#: by atan(0.38 / 0.30) = 52 degrees; 3 degrees more leave room for the path between two such
#: views. A catalogue container holding 80 mL spills from 60 degrees (the measuring cup), a
#: fuller one earlier: the robot cannot know how full, so no transit tilts it more than a view does.
CARRY_TILT = np.radians(55.0)


def carry_tilt(model: ObjectModel | None, current: float = 0.0) -> float | None:
    """The tilt limit (rad) for moving with ``model`` in the gripper, now tilted ``current`` (rad):
    :data:`CARRY_TILT` for a container, or the tilt it has already where that is more (the motion
    must not tilt it further); None for an object without an opening, or nothing held."""
    if model is None or not model.has_opening:
        return None
    return max(CARRY_TILT, float(current))


def upright_tool(T_base_tool: np.ndarray, T_tool_obj: np.ndarray) -> np.ndarray:
    """``T_base_tool`` turned about the tool's origin by the smallest rotation that brings the held
    object's axis (``T_tool_obj``'s z) to the vertical: where the tool would hold the object
    upright at the same place (e.g. the home pose, whose tool points down, holds a side grasp
    horizontal)."""
    T_base_tool = np.asarray(T_base_tool, dtype=float)
    axis = T_base_tool[:3, :3] @ np.asarray(T_tool_obj, dtype=float)[:3, 2]
    turn = np.cross(axis, [0.0, 0.0, 1.0])
    s, c = float(np.linalg.norm(turn)), float(axis[2])
    if s < 1e-9:
        if c > 0:
            return T_base_tool.copy()
        R = geo.rotvec_to_matrix(np.array([np.pi, 0.0, 0.0]))  # upside down: half a turn about a level axis
    else:
        R = geo.rotvec_to_matrix(turn / s * np.arctan2(s, c))
    out = T_base_tool.copy()
    out[:3, :3] = R @ T_base_tool[:3, :3]
    return out


def held_demonstration(T_ref_obj: np.ndarray, T_ref_ee: np.ndarray, T_obj_tool: np.ndarray,
                       symmetric: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """A demonstration's object poses ``T_ref_obj`` (N, 4, 4, the reference frame) for the object the
    robot holds at ``T_obj_tool`` (the tool in the object frame): ``(T_ref_obj, T_obj_tool, turn)``.

    A ``symmetric`` object's yaw about its own axis is free, and the parsed one arbitrary: in the
    demonstration and in the robot's grasp alike, the object frame's x axis becomes the gripper's
    approach axis (:func:`delta_bt.skills.retarget.hand_yaw` with the demonstrated hand poses
    ``T_ref_ee``; the grasp turned by ``-turn`` rad about the object's axis), so that the object turns
    with the wrist as it turned with the hand. Otherwise all are returned as they are, ``turn`` 0."""
    if not symmetric:
        return np.array(T_ref_obj, dtype=float), np.array(T_obj_tool, dtype=float), 0.0
    z = T_obj_tool[:3, 2]
    turn = float(np.arctan2(z[1], z[0]))
    return hand_yaw(T_ref_obj, T_ref_ee), geo.transform(geo.rot_z(-turn)) @ T_obj_tool, turn


def tool_poses(T_ref_obj: np.ndarray, T_obj_tool: np.ndarray) -> np.ndarray:
    """The tool poses (N, 4, 4, the reference frame) that move the held object along ``T_ref_obj``."""
    return np.einsum("nij,jk->nik", T_ref_obj, T_obj_tool)
