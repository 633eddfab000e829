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


def align(T_base_ee: np.ndarray, T_base_current: np.ndarray, about_vertical: bool = False) -> np.ndarray:
    """Rotate the waypoints (N, 4, 4) about the final one so the start aligns with ``T_base_current``.

    With ``about_vertical`` only the horizontal directions are aligned (R turns about the world z):
    what the gripper holds stays as upright as demonstrated, liquid included."""
    T = np.asarray(T_base_ee, dtype=float)
    x_target = T[-1, :3, 3]
    x_start, x_current = T[0, :3, 3].copy(), np.asarray(T_base_current[:3, 3], dtype=float).copy()
    if about_vertical:
        x_start[2] = x_current[2] = x_target[2]
    R = alignment_rotation(x_start, x_target, x_current)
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


def facing_base(T_base_obj: np.ndarray, T_obj_ee: np.ndarray) -> np.ndarray:
    """``T_base_obj`` turned about its own z axis so that the demonstration's final tool z axis
    points, horizontally, along the ray from the robot's base through the object.

    For a grasp of a rotationally symmetric object in a shelf or a row, the fingers then enter
    straight from the robot's side, the way an arm reaches most easily."""
    z = (T_base_obj @ T_obj_ee[-1])[:3, 2]
    ray = T_base_obj[:2, 3]
    if np.hypot(*z[:2]) < MIN_DISTANCE or np.hypot(*ray) < MIN_DISTANCE:
        return T_base_obj
    turn = np.arctan2(ray[1], ray[0]) - np.arctan2(z[1], z[0])
    return T_base_obj @ geo.transform(geo.rot_z(turn))


def straighten(T_base_ee: np.ndarray, straight: float, gap: float, step: float = 0.01) -> np.ndarray:
    """The waypoints (N, 4, 4) ending in a straight entry along the final pose's approach axis.

    A human's approach curves; between the dividers of a tight shelf the fingers must enter along
    the grasp's own axis. The demonstrated waypoints farther than ``straight + gap`` from the
    target are kept; the rest are replaced by poses every ``step`` metres on the line through the
    target along its tool z axis, from ``straight`` metres back (the pre-grasp) to the target,
    all with the final orientation. The ``gap`` leaves the tracker room to turn onto the line,
    with poses interpolated every ``step`` metres or 3 degrees from the last kept waypoint.
    """
    T = np.asarray(T_base_ee, dtype=float)
    final = T[-1]
    distance = np.linalg.norm(T[:, :3, 3] - final[:3, 3], axis=1)
    kept = T[distance > straight + gap]
    line = np.repeat(final[None], int(np.ceil(straight / step)) + 1, axis=0)
    line[:, :3, 3] = final[:3, 3] - np.outer(np.linspace(straight, 0.0, len(line)), final[:3, 2])
    if not len(kept):
        return line
    d, angle = geo.pose_distance(kept[-1], line[0])
    n = int(np.ceil(max(d / step, angle / np.radians(3.0))))
    turn = [geo.interpolate(kept[-1], line[0], k / n) for k in range(1, n)]
    return np.concatenate([kept, np.reshape(turn, (-1, 4, 4)), line])


def hand_yaw(T_ref_obj: np.ndarray, T_ref_ee: np.ndarray) -> np.ndarray:
    """A symmetric object's demonstrated poses (N, 4, 4) with their yaw about the object's own axis
    taken from the hand: each frame's x axis is the hand's approach axis (its z) projected
    perpendicular to the object's axis.

    Pose estimation cannot observe that yaw (the object looks the same at every one), so the
    parsed frames spin about the axis at random; the hand holding the object does not."""
    T = np.asarray(T_ref_obj, dtype=float).copy()
    for M, E in zip(T, np.asarray(T_ref_ee, dtype=float)):
        axis = M[:3, 2]
        x = E[:3, 2] - axis * float(E[:3, 2] @ axis)
        if np.linalg.norm(x) < 1e-6:
            continue
        x /= np.linalg.norm(x)
        M[:3, :3] = np.column_stack([x, np.cross(axis, x), axis])
    return T


def transfer_pour(T_ref_obj: np.ndarray, demo_height: float, demo_rim: float, demo_ref_height: float,
                  height: float, rim: float, ref_height: float) -> np.ndarray:
    """A pour demonstration's object poses (N, 4, 4, in the container's frame) for another pair.

    Heights do not transfer: what must is where the liquid leaves, the spout (the held object's
    lowest rim point when tilted), relative to the container's opening. Each pose keeps its
    orientation and moves so that the new object's spout follows the demonstrated spout's path,
    raised or lowered with the container's rim (``demo_rim``/``rim``: inner rim radii, m).

    The spout's side is read off each pose (a symmetric object's parsed yaw about its own axis is
    arbitrary, frame to frame); below 10 degrees of tilt, where nothing flows, that of the nearest
    pose tilted more is used. While liquid may flow, the spout is kept over the opening's middle.
    """
    T = np.asarray(T_ref_obj, dtype=float).copy()
    down = np.einsum("nji,j->ni", T[:, :3, :3], [0.0, 0.0, -1.0])  # world down in each object frame
    side = down.copy()
    side[:, 2] = 0.0
    norm = np.linalg.norm(side, axis=1)
    tilted = np.nonzero(norm > np.sin(np.radians(10.0)))[0]
    if not len(tilted):
        T[:, 2, 3] += ref_height - demo_ref_height + demo_height - height
        return T
    nearest = tilted[np.abs(np.arange(len(T))[:, None] - tilted[None, :]).argmin(axis=1)]
    side = side[nearest] / norm[nearest, None]
    offset = side * (demo_rim - rim)
    offset[:, 2] = demo_height - height
    T[:, :3, 3] += np.einsum("nij,nj->ni", T[:, :3, :3], offset)
    T[:, 2, 3] += ref_height - demo_ref_height
    # While it may flow (tilted past 10 degrees, fully from 30), the spout stays over the middle of
    # the opening: the parsed path wanders by a centimetre or two, a narrow cylinder's opening
    # leaves about as much.
    spout = np.einsum("nij,nj->ni", T[:, :3, :3], side * rim + [0.0, 0.0, height]) + T[:, :3, 3]
    tilt = np.arccos(np.clip(T[:, 2, 2], -1.0, 1.0))
    weight = np.clip((tilt - np.radians(10.0)) / np.radians(20.0), 0.0, 1.0)
    T[:, :2, 3] -= weight[:, None] * spout[:, :2]
    return T


def upright_over_spout(T_ref_obj: np.ndarray, rim: float, height: float, steps: int = 8) -> np.ndarray:
    """A pour's object poses (N, 4, 4) followed by ``steps`` more that turn the object from its last
    pose back upright about its spout (its lowest rim point, ``rim`` m from its axis at ``height``),
    which stays where it was, over the opening: a demonstration that ends tilted would otherwise
    leave the rest of the liquid to run out wherever the next motion carries the object."""
    T = np.asarray(T_ref_obj, dtype=float)
    last = T[-1]
    R = last[:3, :3]
    axis = np.cross(R[:, 2], [0.0, 0.0, 1.0])
    if np.linalg.norm(axis) < 1e-9:  # already upright
        return T.copy()
    angle = float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))
    axis /= np.linalg.norm(axis)
    down = R.T @ np.array([0.0, 0.0, -1.0])
    side = np.array([down[0], down[1], 0.0]) / max(float(np.hypot(down[0], down[1])), 1e-9)
    spout_local = side * rim + np.array([0.0, 0.0, height])
    spout = R @ spout_local + last[:3, 3]
    frames = []
    for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
        Rs = geo.rotvec_to_matrix(axis * angle * s) @ R
        frames.append(geo.transform(Rs, spout - Rs @ spout_local))
    return np.concatenate([T, np.asarray(frames)])


def retarget(T_base_obj: np.ndarray, T_obj_ee: np.ndarray, T_base_current: np.ndarray,
             symmetric: bool = False, about_vertical: bool = False) -> np.ndarray:
    """The aligned base-frame trajectory ``B tau_al`` for an object at ``T_base_obj``; for a
    rotationally ``symmetric`` object the yaw is chosen by :func:`facing_yaw` first."""
    if symmetric:
        T_base_obj = facing_yaw(T_base_obj, T_obj_ee, T_base_current)
    return align(to_base(T_base_obj, T_obj_ee), T_base_current, about_vertical)
