import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.skills.retarget import align, alignment_rotation, retarget, to_base, upright_over_spout

RNG = np.random.default_rng(11)


def random_pose(scale=0.3):
    return geo.transform(geo.rotvec_to_matrix(RNG.normal(size=3)), RNG.normal(size=3) * scale)


def demo_trajectory(n=12):
    """An approach in the object frame: from 15 cm away towards a grasp at the object's side."""
    s = np.linspace(0.0, 1.0, n)
    T = np.repeat(np.eye(4)[None], n, axis=0)
    T[:, :3, 3] = np.column_stack([-0.15 * (1 - s), 0.02 * np.sin(np.pi * s), 0.05 + 0.03 * (1 - s)])
    for i, si in enumerate(s):
        T[i, :3, :3] = geo.rot_z(0.3 * si) @ geo.rot_y(np.pi / 2)
    return T


def test_identity_object_pose_leaves_waypoints_unchanged():
    demo = demo_trajectory()
    np.testing.assert_allclose(to_base(np.eye(4), demo), demo, atol=1e-12)
    # Current pose on the start direction: nothing to rotate.
    current = geo.transform(t=demo[-1, :3, 3] + 2.0 * (demo[0, :3, 3] - demo[-1, :3, 3]))
    np.testing.assert_allclose(retarget(np.eye(4), demo, current), demo, atol=1e-12)


def test_retargeting_commutes_with_a_rigid_motion_of_object_and_robot():
    demo, T_obj, current = demo_trajectory(), random_pose(), random_pose()
    M = random_pose()
    moved = retarget(M @ T_obj, demo, M @ current)
    np.testing.assert_allclose(moved, np.einsum("ij,njk->nik", M, retarget(T_obj, demo, current)), atol=1e-9)


def test_alignment_keeps_the_target_aligns_the_start_and_preserves_distances():
    for _ in range(20):
        traj = to_base(random_pose(), demo_trajectory())
        current = random_pose(0.5)
        out = align(traj, current)
        target = traj[-1, :3, 3]
        np.testing.assert_allclose(out[-1, :3, 3], target, atol=1e-12)
        d_new = (target - out[0, :3, 3]) / np.linalg.norm(target - out[0, :3, 3])
        d_cur = (target - current[:3, 3]) / np.linalg.norm(target - current[:3, 3])
        np.testing.assert_allclose(d_new, d_cur, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(out[:, :3, 3] - target, axis=1),
                                   np.linalg.norm(traj[:, :3, 3] - target, axis=1), atol=1e-12)
        # Orientations turn with the start and fade to the demonstrated one at the target.
        R = alignment_rotation(traj[0, :3, 3], target, current[:3, 3])
        np.testing.assert_allclose(out[0, :3, :3], R @ traj[0, :3, :3], atol=1e-9)
        np.testing.assert_allclose(out[-1], traj[-1], atol=1e-12)


def test_rodrigues_form_matches_the_axis_angle_rotation():
    a, b, c = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.0, -1.0, 0])
    R = alignment_rotation(a, b, c)  # v_orig = +x, v_cur = (1, 1, 0)/sqrt(2)
    np.testing.assert_allclose(R, geo.rot_z(np.pi / 4), atol=1e-12)


@pytest.mark.parametrize("case", ["parallel", "antiparallel", "coincident_start", "at_target"])
def test_degenerate_cases(case):
    traj = demo_trajectory()
    target, start = traj[-1, :3, 3], traj[0, :3, 3]
    current = {
        "parallel": geo.transform(t=target + 3.0 * (start - target)),
        "antiparallel": geo.transform(t=target - 0.5 * (start - target)),
        "coincident_start": geo.transform(t=[0.4, 0.4, 0.4]),
        "at_target": geo.transform(t=target),
    }[case]
    if case == "coincident_start":
        traj = traj.copy()
        traj[0, :3, 3] = target
    out = align(traj, current)
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(out[-1], traj[-1], atol=1e-12)
    if case in ("parallel", "coincident_start", "at_target"):
        np.testing.assert_allclose(out, traj, atol=1e-12)
    else:
        d_new = target - out[0, :3, 3]
        d_cur = target - current[:3, 3]
        assert np.dot(d_new, d_cur) / np.linalg.norm(d_new) / np.linalg.norm(d_cur) == pytest.approx(1.0)
        for R in out[:, :3, :3]:
            np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)


def test_a_pour_that_ends_tilted_is_turned_upright_about_its_fixed_spout():
    rim, height = 0.03, 0.12
    # tilted 80 degrees about the frame's y axis (its rim's lowest point towards +x), somewhere above
    R = geo.rotvec_to_matrix(np.array([0.0, 1.0, 0.0]) * np.radians(80.0))
    last = geo.transform(R, (0.1, -0.05, 0.3))
    out = upright_over_spout(np.stack([np.eye(4), last]), rim, height, steps=8)
    assert out.shape == (10, 4, 4) and np.allclose(out[:2], [np.eye(4), last])
    # the lowest rim point of the tilted object: 3 cm from the axis towards the tilt, at the top
    spout_local = np.array([rim, 0.0, height])
    spout = geo.apply(last, spout_local[None])[0]
    for T in out[2:]:
        assert np.allclose(geo.apply(T, spout_local[None])[0], spout, atol=1e-9)
    tilts = [np.degrees(geo.tilt_angle(T[:3, :3])) for T in out[1:]]
    assert np.all(np.diff(tilts) < 0) and tilts[-1] == pytest.approx(0.0, abs=1e-6)
    assert upright_over_spout(np.stack([np.eye(4)]), rim, height).shape == (1, 4, 4)  # upright already
