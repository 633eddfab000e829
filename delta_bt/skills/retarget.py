"""Demonstration-guided trajectory generation (the paper's retargeting).

A demonstrated end-effector trajectory stored in the object's frame, ``T_obj_ee[t]``, becomes a
base-frame trajectory for a novel object at the estimated pose ``T_base_obj``:
``T_base_ee[t] = T_base_obj @ T_obj_ee[t]``. A rotation-based alignment then keeps the final
target fixed and rotates the whole waypoint set about it so that the trajectory starts from the
direction of the current end effector:

    v_orig = (x_target - x_start) / |x_target - x_start|
    v_cur  = (x_target - x_cur)   / |x_target - x_cur|
    R = I + [v]x + [v]x^2 (1 - c) / |v|^2,  v = v_orig x v_cur,  c = v_orig . v_cur
    x_i' = R (x_i - x_target) + x_target

Orientations turn with the waypoints, fading out towards the target so that the final pose
(the manipulation pose on the object) stays exactly as demonstrated: ``R_i' = exp(w_i log R) R_i``
with ``w_i = |x_i - x_target| / |x_start - x_target|`` clipped to [0, 1].

Degenerate cases: parallel directions (R = I); antiparallel directions (a half turn about the
axis perpendicular to v_orig closest to the world vertical's normal plane, so the trajectory is
swung around horizontally when it can be); a trajectory whose start coincides with its target,
or a current pose already at the target, leaves nothing to align (R = I).
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo

#: Below this distance (m) a direction is undefined and no alignment is applied.
MIN_DISTANCE = 1e-6


def to_base(T_base_obj: np.ndarray, T_obj_ee: np.ndarray) -> np.ndarray:
    """Map waypoints ``T_obj_ee`` (N, 4, 4) from the object frame to the base frame."""
    return np.einsum("ij,njk->nik", T_base_obj, np.asarray(T_obj_ee, dtype=float))


def alignment_rotation(x_start: np.ndarray, x_target: np.ndarray, x_current: np.ndarray) -> np.ndarray:
    """The rotation R of the paper taking the start direction onto the current one (3x3)."""
    d_orig, d_cur = x_target - x_start, x_target - x_current
    if np.linalg.norm(d_orig) < MIN_DISTANCE or np.linalg.norm(d_cur) < MIN_DISTANCE:
        return np.eye(3)
    v_orig, v_cur = d_orig / np.linalg.norm(d_orig), d_cur / np.linalg.norm(d_cur)
    v = np.cross(v_orig, v_cur)
    c = float(v_orig @ v_cur)
    if float(v @ v) > 1e-18:
        K = geo.skew(v)
        return np.eye(3) + K + K @ K * ((1.0 - c) / float(v @ v))
    if c > 0.0:
        return np.eye(3)
    # Antiparallel: half turn about an axis perpendicular to v_orig, vertical when possible.
    axis = np.array([0.0, 0.0, 1.0]) - v_orig * v_orig[2]
    if np.linalg.norm(axis) < 1e-9:
        axis = np.cross(v_orig, [1.0, 0.0, 0.0])
    return geo.axis_angle_to_matrix(axis, np.pi)


def align(T_base_ee: np.ndarray, T_base_current: np.ndarray) -> np.ndarray:
    """Rotate the waypoints (N, 4, 4) about the final one so the start aligns with ``T_base_current``."""
    T = np.asarray(T_base_ee, dtype=float)
    x_target = T[-1, :3, 3]
    R = alignment_rotation(T[0, :3, 3], x_target, T_base_current[:3, 3])
    out = T.copy()
    out[:, :3, 3] = (T[:, :3, 3] - x_target) @ R.T + x_target
    reach = np.linalg.norm(T[0, :3, 3] - x_target)
    if reach < MIN_DISTANCE:
        return out
    rotvec = geo.matrix_to_rotvec(R)
    weights = np.clip(np.linalg.norm(T[:, :3, 3] - x_target, axis=1) / reach, 0.0, 1.0)
    for i, w in enumerate(weights):
        out[i, :3, :3] = geo.rotvec_to_matrix(w * rotvec) @ T[i, :3, :3]
    return out


def facing_yaw(T_base_obj: np.ndarray, T_obj_ee: np.ndarray, T_base_current: np.ndarray) -> np.ndarray:
    """``T_base_obj`` turned about its own z axis so that the demonstration approaches from the
    side of the current end effector.

    For a rotationally symmetric object every yaw is the same object, and the estimated yaw is
    arbitrary: choosing the one whose demonstrated approach (start -> target, horizontally)
    points the way from the end effector to the target keeps the alignment rotation small.
    """
    demo = to_base(T_base_obj, T_obj_ee)
    approach = demo[-1, :3, 3] - demo[0, :3, 3]
    wanted = demo[-1, :3, 3] - T_base_current[:3, 3]
    if np.hypot(*approach[:2]) < MIN_DISTANCE or np.hypot(*wanted[:2]) < MIN_DISTANCE:
        return T_base_obj
    turn = np.arctan2(wanted[1], wanted[0]) - np.arctan2(approach[1], approach[0])
    return T_base_obj @ geo.transform(geo.rot_z(turn))  # about the object's own axis


def retarget(T_base_obj: np.ndarray, T_obj_ee: np.ndarray, T_base_current: np.ndarray,
             symmetric: bool = False) -> np.ndarray:
    """The aligned base-frame trajectory ``B tau_al`` for an object at ``T_base_obj``; for a
    rotationally ``symmetric`` object the yaw is chosen by :func:`facing_yaw` first."""
    if symmetric:
        T_base_obj = facing_yaw(T_base_obj, T_obj_ee, T_base_current)
    return align(to_base(T_base_obj, T_obj_ee), T_base_current)
