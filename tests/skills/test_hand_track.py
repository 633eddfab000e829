"""The demonstrating hand's trajectory: cross-validated smoothing, two estimates of a held hand."""

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skills.hand_track import (
    arbitrate,
    combine,
    free_hand,
    grasp_composed,
    held_hand,
    rigid_grip,
    segments,
    smooth_ranges,
)
from delta_bt.skills.smoothing import reml_whittaker
from delta_bt.world.hand import skeleton, wrist_frame

EYE = np.array([0.0, -0.45, 0.30])  # the camera, 0.45 m in front of and above the objects


def _angles(A, B):
    return np.degrees([geo.rotation_angle(a[:3, :3], b[:3, :3]) for a, b in zip(A, B)])


def _noisy(T, rng, position=0.0, angle=0.0, along=0.0):
    """``T`` with noise: ``position`` (m) in every direction, ``along`` (m) along the ray from EYE."""
    out = np.array(T, dtype=float)
    for i in range(len(out)):
        out[i, :3, :3] = out[i, :3, :3] @ geo.rotvec_to_matrix(rng.normal(0.0, np.radians(angle), 3))
        ray = (out[i, :3, 3] - EYE) / np.linalg.norm(out[i, :3, 3] - EYE)
        out[i, :3, 3] += rng.normal(0.0, position, 3) + ray * rng.normal(0.0, along)
    return out


def test_segments_are_the_runs_of_a_mask():
    runs = segments(np.array([True, True, False, True, False, False, True, True, True]))
    assert [run.tolist() for run in runs] == [[0, 1], [3], [6, 7, 8]]
    assert segments(np.zeros(4, bool)) == []


def test_cross_validated_smoothing_keeps_what_its_penalty_allows_and_removes_noise():
    t = np.arange(30, dtype=float)
    line, constant = 0.002 * t + 0.1, np.full(30, 0.3)
    np.testing.assert_allclose(reml_whittaker(line[:, None], 2)[:, 0], line, atol=1e-9)  # no rate change
    np.testing.assert_allclose(reml_whittaker(constant[:, None], 1)[:, 0], constant, atol=1e-9)  # no change
    noise = np.random.default_rng(0).normal(0.0, 0.004, 30)
    fit = reml_whittaker((constant + noise)[:, None], 1)[:, 0]
    assert np.abs(fit - constant).std() < 0.3 * noise.std()  # noise about a still series: smoothed hard
    wave = 0.05 * np.sin(t / 2)  # a motion far above the noise: kept
    fit = reml_whittaker((wave + noise)[:, None], 2)[:, 0]
    assert np.abs(fit - wave).max() < 0.008
    assert np.allclose(reml_whittaker(line[:4, None], 2), line[:4, None])  # too few frames: as given


def test_ranges_are_smoothed_along_the_rays_and_the_directions_kept():
    direction = np.array([0.2, 0.9, -0.3]) / np.linalg.norm([0.2, 0.9, -0.3])
    ranges = 0.45 + np.random.default_rng(1).normal(0.0, 0.005, 20)
    T = np.array([geo.transform(t=EYE + r * direction) for r in ranges])
    out = smooth_ranges(T, EYE)
    rays = out[:, :3, 3] - EYE
    np.testing.assert_allclose(rays / np.linalg.norm(rays, axis=1)[:, None], np.tile(direction, (20, 1)), atol=1e-12)
    assert np.abs(np.linalg.norm(rays, axis=1) - 0.45).max() < 0.3 * np.abs(ranges - 0.45).max()


def test_where_two_estimates_disagree_both_take_the_one_their_neighbours_agree_with():
    T = np.array([geo.transform(t=(0.01 * i, 0.0, 0.2)) for i in range(6)])
    A, B = T.copy(), T.copy()
    B[2, 0, 3] += 0.04  # the hand's fit slid 40 mm at frame 2
    A[4, 1, 3] -= 0.03  # the object's track slipped 30 mm at frame 4
    A2, B2 = arbitrate(A, B, agree=0.01)
    # frame 2: its neighbours (frames 1 and 3) expect x = 0.02, which A gives; frame 4: B gives y = 0
    np.testing.assert_allclose(A2[:, :3, 3], T[:, :3, 3], atol=1e-12)
    np.testing.assert_allclose(B2[:, :3, 3], T[:, :3, 3], atol=1e-12)
    lone = arbitrate(A[:1], B[:1] + 0.05, agree=0.01)  # no agreeing neighbour: left as they were
    np.testing.assert_allclose(lone[1], B[:1] + 0.05)


def test_combining_weighs_each_estimate_by_its_own_scatter():
    rng = np.random.default_rng(2)
    T = np.array([geo.transform(geo.rot_x(0.05 * i), (0.005 * i, 0.0, 0.2)) for i in range(24)])
    precise, coarse = _noisy(T, rng, 0.001, 0.5), _noisy(T, rng, 0.006, 4.0)
    out = combine(precise, coarse)
    error = np.linalg.norm(out[:, :3, 3] - T[:, :3, 3], axis=1)
    assert np.median(error) < 1.2 * np.median(np.linalg.norm(precise[:, :3, 3] - T[:, :3, 3], axis=1))
    assert np.median(_angles(out, T)) < 1.2 * np.median(_angles(precise, T))
    np.testing.assert_allclose(combine(T, T), T, atol=1e-12)  # one estimate twice is itself


def test_a_held_hand_combines_its_fits_with_the_tracked_object_and_the_grasp():
    rng = np.random.default_rng(3)
    # a pour: the object turns 100 degrees about its rim and back; the hand holds it by a fixed grasp
    tilt = np.radians(100.0) * np.sin(np.linspace(0.0, np.pi, 30))
    rim = np.array([0.0, 0.0, 0.25])
    objects = np.array([geo.transform(geo.rot_x(a), rim - geo.rot_x(a) @ [0.0, -0.03, 0.12]) for a in tilt])
    grasp = geo.transform(geo.rot_y(-np.pi / 2), (-0.035, 0.0, 0.06))
    hands = objects @ grasp
    fits = _noisy(hands, rng, 0.0015, 3.0, along=0.005)  # a hand's fit errs along the ray (the depth's error)
    tracked_objects = _noisy(objects, rng, 0.006, 1.5)  # a track: steadier in rotation, not in position
    out = held_hand(tracked_objects, fits, np.ones(30, bool), EYE)
    raw_angle = np.median(_angles(fits, hands))
    raw_position = np.median(np.linalg.norm(fits[:, :3, 3] - hands[:, :3, 3], axis=1))
    # measured: 4.8 -> 1.7 deg; 4.0 -> 3.7 mm (the track alone: 3.3 deg, 7.5 mm)
    assert np.median(_angles(out, hands)) < 0.6 * raw_angle
    assert np.median(np.linalg.norm(out[:, :3, 3] - hands[:, :3, 3], axis=1)) < 1.1 * raw_position
    # where the object was not tracked, its held pose says nothing: the hand's own fit is taken
    composed = grasp_composed(tracked_objects, fits, np.arange(30) % 2 == 0)
    np.testing.assert_allclose(composed[1::2], fits[1::2])


def test_a_free_hand_reaching_at_a_steady_orientation_is_smoothed_to_it():
    rng = np.random.default_rng(4)
    R = geo.rot_z(0.4) @ geo.rot_y(-np.pi / 2)
    reach = np.array([geo.transform(R, (0.1 - 0.15 * s, 0.0, 0.1)) for s in np.linspace(0.0, 1.0, 16)])
    fits = _noisy(reach, rng, 0.0, 3.0)
    free = np.ones(16, bool)
    out = free_hand(fits, free, EYE)
    assert np.median(_angles(out, reach)) < 0.4 * np.median(_angles(fits, reach))
    np.testing.assert_allclose(free_hand(fits, np.zeros(16, bool), EYE), fits)  # held frames: untouched


def test_a_rigid_grip_is_the_mean_hand_shape_fitted_to_all_its_keypoints():
    rng = np.random.default_rng(5)
    poses = np.array([geo.transform(geo.rot_x(a) @ geo.rot_y(-np.pi / 2), (0.1, 0.02 * a, 0.2))
                      for a in np.linspace(0.0, 1.5, 20)])
    hands = np.array([skeleton(T, 0.07) for T in poses])  # one grip, carried through a turn
    np.testing.assert_allclose(rigid_grip(hands), poses, atol=1e-9)  # exact keypoints: exact frames
    noisy = hands + rng.normal(0.0, 0.003, hands.shape)  # a WiLoR-class detector's 3 mm
    three = np.array([wrist_frame(k) for k in noisy])  # the paper's frame from wrist, thumb and index tips
    # measured: 4.0 -> 2.1 deg, 1.7 of it one bias: the mean shape's own wrist frame still rests on
    # three keypoints, averaged over 20 frames
    assert np.median(_angles(rigid_grip(noisy), poses)) < 0.6 * np.median(_angles(three, poses))
