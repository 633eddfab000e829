"""SE(3) and SO(3) maths on plain numpy arrays.

Conventions used throughout delta-bt:

* A rigid transform is a 4x4 homogeneous matrix named ``T_a_b``: it maps
  coordinates expressed in frame ``b`` into frame ``a`` (``p_a = T_a_b @ p_b``).
* Rotations are 3x3 matrices ``R_a_b`` with the same reading.
* Quaternions are ``(w, x, y, z)``, unit norm, ``w >= 0`` after normalisation.
* Lengths are metres, angles radians.
"""

from __future__ import annotations

import numpy as np

_EPS = 1e-12


def skew(v: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix ``[v]x`` such that ``[v]x @ u == cross(v, u)``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def transform(R: np.ndarray | None = None, t: np.ndarray | None = None) -> np.ndarray:
    """Build a 4x4 transform from a rotation matrix and a translation (m)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def compose(*transforms: np.ndarray) -> np.ndarray:
    """Product ``T_0 @ T_1 @ ...`` of 4x4 transforms, left to right."""
    out = np.eye(4)
    for T in transforms:
        out = out @ T
    return out


def invert(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform, using ``R^T`` instead of a general inverse."""
    R = T[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Transform an (N, 3) or (3,) array of points (m) by ``T``."""
    points = np.asarray(points, dtype=float)
    return points @ T[:3, :3].T + T[:3, 3]


def rot_x(angle: float) -> np.ndarray:
    """Rotation about x by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Rotation about y by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Rotation about z by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw (rad): ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix`; pitch in [-pi/2, pi/2]."""
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    if abs(np.cos(pitch)) < 1e-9:  # gimbal lock: put everything into yaw
        return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def axis_angle_to_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula: rotation of ``angle`` (rad) about ``axis`` (any length > 0)."""
    axis = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(axis)
    if norm < _EPS:
        return np.eye(3)
    K = skew(axis / norm)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def rotvec_to_matrix(rotvec: np.ndarray) -> np.ndarray:
    """Exponential map so(3) -> SO(3); ``rotvec = axis * angle`` (rad)."""
    rotvec = np.asarray(rotvec, dtype=float)
    return axis_angle_to_matrix(rotvec, float(np.linalg.norm(rotvec)))


def matrix_to_rotvec(R: np.ndarray) -> np.ndarray:
    """Logarithm map SO(3) -> so(3), robust near 0 and pi (rad)."""
    cos_angle = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    angle = float(np.arccos(cos_angle))
    if angle < 1e-7:
        return np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0
    if np.pi - angle < 1e-4:
        # Near pi the antisymmetric part vanishes; take the axis from R + I.
        M = (R + np.eye(3)) / 2.0
        axis = M[int(np.argmax(np.diag(M)))]
        axis = axis / np.linalg.norm(axis)
        sign = np.sign(axis @ np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
        return axis * angle * (sign if sign != 0 else 1.0)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * angle / (2.0 * np.sin(angle))


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation taking direction ``a`` onto direction ``b``.

    Parallel directions give the identity; antiparallel ones a half turn about an
    axis perpendicular to ``a`` (any such axis is a smallest rotation).
    """
    a = np.asarray(a, dtype=float) / np.linalg.norm(a)
    b = np.asarray(b, dtype=float) / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(a @ b)
    s2 = float(v @ v)
    if s2 < 1e-18:
        if c > 0.0:
            return np.eye(3)
        helper = np.eye(3)[int(np.argmin(np.abs(a)))]
        return axis_angle_to_matrix(np.cross(a, helper), np.pi)
    K = skew(v)
    return np.eye(3) + K + K @ K * ((1.0 - c) / s2)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Rotation matrix -> unit quaternion (w, x, y, z) with ``w >= 0``."""
    m = np.asarray(R, dtype=float)
    trace = np.trace(m)
    if trace > 0.0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = np.array([0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], _EPS))
        q = np.empty(4)
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q /= np.linalg.norm(q)
    return -q if q[0] < 0.0 else q


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z), any non-zero norm -> rotation matrix."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    """Spherical interpolation between quaternions (w, x, y, z), ``s`` in [0, 1]."""
    q0 = np.asarray(q0, dtype=float) / np.linalg.norm(q0)
    q1 = np.asarray(q1, dtype=float) / np.linalg.norm(q1)
    dot = float(q0 @ q1)
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = np.arccos(dot)
    return (np.sin((1.0 - s) * theta) * q0 + np.sin(s * theta) * q1) / np.sin(theta)


def interpolate(T0: np.ndarray, T1: np.ndarray, s: float) -> np.ndarray:
    """Pose between ``T0`` (s=0) and ``T1`` (s=1): linear in position, slerp in rotation."""
    R = quat_to_matrix(slerp(matrix_to_quat(T0[:3, :3]), matrix_to_quat(T1[:3, :3]), s))
    return transform(R, (1.0 - s) * T0[:3, 3] + s * T1[:3, 3])


def mean_pose(T: np.ndarray) -> np.ndarray:
    """The mean of poses ``T`` (N, 4, 4): the mean position and the chordal mean rotation (the
    rotation nearest the sum of the matrices)."""
    T = np.asarray(T, dtype=float)
    U, _, Vt = np.linalg.svd(T[:, :3, :3].sum(axis=0))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return transform(U @ D @ Vt, T[:, :3, 3].mean(axis=0))


def fit_rigid(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The rigid transform ``T`` (4x4) minimising ``sum |T source_i - target_i|^2`` over
    corresponding points (N, 3; N >= 3, not all on a line): the Kabsch solution, a proper rotation."""
    source, target = np.asarray(source, dtype=float), np.asarray(target, dtype=float)
    a, b = source.mean(axis=0), target.mean(axis=0)
    U, _, Vt = np.linalg.svd((source - a).T @ (target - b))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    return transform(R, b - R @ a)


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Geodesic angle (rad) between two rotations.

    From both the sine and the cosine of the angle: ``arccos`` of the trace alone turns a rounding
    error of 1e-6 in a stored rotation into an angle of a milliradian near zero."""
    M = R_a.T @ R_b
    sine = 0.5 * float(np.linalg.norm([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]]))
    cosine = 0.5 * (float(np.trace(M)) - 1.0)
    return float(np.arctan2(sine, cosine))


def pose_distance(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """Distance between two poses as (translation in m, rotation in rad)."""
    return float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3])), rotation_angle(T_a[:3, :3], T_b[:3, :3])


def tilt_angle(R_world_body: np.ndarray) -> float:
    """Angle (rad) between a body's z axis and the world's z axis."""
    return float(np.arccos(np.clip(R_world_body[2, 2], -1.0, 1.0)))


def yaw_of(R_world_body: np.ndarray) -> float:
    """Heading (rad) of a body's x axis projected on the world xy plane."""
    return float(np.arctan2(R_world_body[1, 0], R_world_body[0, 0]))


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``T_world_optical`` of a camera at ``eye`` looking at ``target`` (m), in the optical
    convention (z forward, x right, y down) with the image's x axis horizontal."""
    eye, target = np.asarray(eye, dtype=float), np.asarray(target, dtype=float)
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-9:  # looking straight up or down
        x = np.array([0.0, -1.0, 0.0])
    x /= np.linalg.norm(x)
    return transform(np.column_stack([x, np.cross(z, x), z]), eye)
