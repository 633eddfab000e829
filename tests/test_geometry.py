import numpy as np
import pytest

from delta_bt import geometry as geo

RNG = np.random.default_rng(7)


def random_rotation() -> np.ndarray:
    return geo.rotvec_to_matrix(RNG.normal(size=3))


def random_transform() -> np.ndarray:
    return geo.transform(random_rotation(), RNG.normal(size=3))


def test_invert_and_compose_are_inverse():
    for _ in range(20):
        T = random_transform()
        np.testing.assert_allclose(geo.compose(T, geo.invert(T)), np.eye(4), atol=1e-12)
        np.testing.assert_allclose(geo.invert(T), np.linalg.inv(T), atol=1e-12)


def test_apply_matches_homogeneous_product():
    T = random_transform()
    p = RNG.normal(size=(5, 3))
    expected = (T @ np.column_stack([p, np.ones(5)]).T).T[:, :3]
    np.testing.assert_allclose(geo.apply(T, p), expected, atol=1e-12)


def test_rodrigues_matches_matrix_exponential_series():
    for _ in range(10):
        w = RNG.normal(size=3)
        K = geo.skew(w)
        series, term = np.eye(3), np.eye(3)
        for k in range(1, 30):
            term = term @ K / k
            series = series + term
        np.testing.assert_allclose(geo.rotvec_to_matrix(w), series, atol=1e-10)


def test_rotation_derivative_is_skew_by_finite_difference():
    R = random_rotation()
    w = np.array([0.3, -0.2, 0.5])
    h = 1e-6
    dR = (geo.rotvec_to_matrix(w * h) @ R - geo.rotvec_to_matrix(-w * h) @ R) / (2 * h)
    np.testing.assert_allclose(dR, geo.skew(w) @ R, atol=1e-6)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.3, 2.0, np.pi - 1e-6, np.pi])
def test_rotvec_round_trip_including_near_pi(angle):
    axis = np.array([0.2, -0.5, 0.8]) / np.linalg.norm([0.2, -0.5, 0.8])
    R = geo.axis_angle_to_matrix(axis, angle)
    np.testing.assert_allclose(geo.rotvec_to_matrix(geo.matrix_to_rotvec(R)), R, atol=1e-6)


def test_quaternion_round_trip_and_sign():
    for _ in range(50):
        R = random_rotation()
        q = geo.matrix_to_quat(R)
        assert q[0] >= 0.0 and abs(np.linalg.norm(q) - 1.0) < 1e-12
        np.testing.assert_allclose(geo.quat_to_matrix(q), R, atol=1e-10)
    # Half turn about x: w == 0 branch.
    np.testing.assert_allclose(geo.quat_to_matrix(geo.matrix_to_quat(geo.rot_x(np.pi))), geo.rot_x(np.pi), atol=1e-12)


def test_rpy_round_trip_and_urdf_convention():
    roll, pitch, yaw = 0.3, -0.4, 1.2
    R = geo.rpy_to_matrix(roll, pitch, yaw)
    np.testing.assert_allclose(R, geo.rot_z(yaw) @ geo.rot_y(pitch) @ geo.rot_x(roll), atol=1e-12)
    np.testing.assert_allclose(geo.matrix_to_rpy(R), [roll, pitch, yaw], atol=1e-12)


def test_rotation_between_parallel_antiparallel_and_general():
    a = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(geo.rotation_between(a, 2 * a), np.eye(3), atol=1e-12)
    R = geo.rotation_between(a, -a)
    np.testing.assert_allclose(R @ (a / np.linalg.norm(a)), -a / np.linalg.norm(a), atol=1e-12)
    assert abs(geo.rotation_angle(R, np.eye(3)) - np.pi) < 1e-9
    b = np.array([-0.3, 0.1, 0.9])
    R = geo.rotation_between(a, b)
    np.testing.assert_allclose(R @ a / np.linalg.norm(a), b / np.linalg.norm(b), atol=1e-12)
    angle = np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))
    assert abs(geo.rotation_angle(R, np.eye(3)) - angle) < 1e-9


def test_interpolation_endpoints_and_midpoint():
    T0, T1 = random_transform(), random_transform()
    np.testing.assert_allclose(geo.interpolate(T0, T1, 0.0), T0, atol=1e-9)
    np.testing.assert_allclose(geo.interpolate(T0, T1, 1.0), T1, atol=1e-9)
    mid = geo.interpolate(T0, T1, 0.5)
    total = geo.rotation_angle(T0[:3, :3], T1[:3, :3])
    assert abs(geo.rotation_angle(T0[:3, :3], mid[:3, :3]) - total / 2) < 1e-9
    np.testing.assert_allclose(mid[:3, 3], (T0[:3, 3] + T1[:3, 3]) / 2, atol=1e-12)


def test_pose_distance_units():
    T0 = np.eye(4)
    T1 = geo.transform(geo.rot_z(0.25), [0.3, 0.4, 0.0])
    dist, angle = geo.pose_distance(T0, T1)
    assert dist == pytest.approx(0.5) and angle == pytest.approx(0.25)


def test_tilt_and_yaw():
    R = geo.rot_z(0.7) @ geo.rot_x(0.2)
    assert geo.tilt_angle(R) == pytest.approx(0.2)
    assert geo.yaw_of(R) == pytest.approx(0.7)


def test_rotation_angle_is_exact_near_zero_and_for_rounded_rotations():
    R = geo.rot_z(0.3) @ geo.rot_x(1.1)
    assert geo.rotation_angle(R, R) == 0.0
    assert np.isclose(geo.rotation_angle(R, R @ geo.rot_y(1e-5)), 1e-5, rtol=1e-6)
    rounded = np.round(R, 6)  # as a trajectory database stores it
    assert geo.rotation_angle(R, rounded) < 1e-5  # arccos of the trace alone gave about 1e-3
    for angle in (0.5, 2.0, np.pi):
        assert np.isclose(geo.rotation_angle(np.eye(3), geo.axis_angle_to_matrix([1.0, 2.0, 0.5], angle)), angle)


def test_mean_pose_of_noisy_copies_is_near_the_pose():
    T = random_transform()
    noisy = [T @ geo.transform(geo.rotvec_to_matrix(RNG.normal(0.0, 0.02, 3)), RNG.normal(0.0, 0.002, 3))
             for _ in range(200)]
    M = geo.mean_pose(noisy)
    np.testing.assert_allclose(M[:3, :3].T @ M[:3, :3], np.eye(3), atol=1e-12)
    assert geo.rotation_angle(M[:3, :3], T[:3, :3]) < 0.005 and np.linalg.norm(M[:3, 3] - T[:3, 3]) < 0.0005
    np.testing.assert_allclose(geo.mean_pose([T, T]), T, atol=1e-12)


def test_fit_rigid_recovers_a_transform_and_never_reflects():
    rng = np.random.default_rng(5)
    points = rng.normal(0.0, 0.05, (21, 3))
    T = geo.transform(geo.rotvec_to_matrix([0.4, -1.1, 2.0]), (0.3, -0.2, 0.5))
    np.testing.assert_allclose(geo.fit_rigid(points, geo.apply(T, points)), T, atol=1e-12)
    mirrored = points * [1.0, 1.0, -1.0]  # the best rotation onto a mirror image is still a rotation
    assert np.linalg.det(geo.fit_rigid(points, mirrored)[:3, :3]) > 0.0
