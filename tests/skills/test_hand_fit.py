import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.skills.hand_fit import cast, fit_hand, fit_recording, hand_rays, start
from delta_bt.world.demonstration import HandObservation
from delta_bt.world.hand import BONES, FINGER_RADIUS, INDEX_TIP, THUMB_TIP, skeleton

K = np.array([[300.0, 0.0, 160.0], [0.0, 300.0, 90.0], [0.0, 0.0, 1.0]])
W, H = 320, 180


def test_a_ray_meets_a_cylinder_on_its_side_and_on_its_end():
    down = np.array([[0.0, 0.0, 1.0]])
    across = cast(down, np.array([[-0.05, 0.0, 0.5]]), np.array([[0.05, 0.0, 0.5]]))  # axis along x at z 0.5
    assert across[0][0] == pytest.approx(0.5 - FINGER_RADIUS)
    np.testing.assert_allclose(across[1][0], [0.0, 0.0, -1.0], atol=1e-12)
    end_on = cast(down, np.array([[0.0, 0.0, 0.4]]), np.array([[0.0, 0.0, 0.5]]))  # axis along the ray
    assert end_on[0][0] == pytest.approx(0.4)
    np.testing.assert_allclose(end_on[1][0], [0.0, 0.0, -1.0], atol=1e-12)
    beside = cast(np.array([[0.15, 0.0, 1.0]]) / np.hypot(0.15, 1.0), np.array([[-0.05, 0.0, 0.5]]),
                  np.array([[0.05, 0.0, 0.5]]))  # passes beyond the cylinder's end
    assert np.isinf(beside[0][0])


def _frame(T_hand: np.ndarray, detector_scale: float, rng: np.random.Generator, depth_noise: float = 0.002):
    """A detected hand (exact pixels, relative keypoints at ``detector_scale``) and a depth image of
    the hand as cylinders in front of a wall 0.8 m away."""
    keypoints = skeleton(T_hand, 0.07)
    v, u = np.mgrid[0:H, 0:W]
    rays = np.column_stack([(u.ravel() - K[0, 2]) / K[0, 0], (v.ravel() - K[1, 2]) / K[1, 1], np.ones(u.size)])
    rays /= np.linalg.norm(rays, axis=1)[:, None]
    ranges, _ = cast(rays, keypoints[BONES[:, 0]], keypoints[BONES[:, 1]])
    ranges = np.where(np.isfinite(ranges), ranges, 0.8 / rays[:, 2])
    depth = (ranges * rays[:, 2] + rng.normal(0.0, depth_noise, len(rays))).reshape(H, W)
    uv = np.column_stack([K[0, 0] * keypoints[:, 0] / keypoints[:, 2] + K[0, 2],
                          K[1, 1] * keypoints[:, 1] / keypoints[:, 2] + K[1, 2]])
    return HandObservation(uv, (keypoints - keypoints[0]) * detector_scale, 0.95), depth, keypoints


def _hand_pose(rng: np.random.Generator) -> np.ndarray:
    return geo.transform(geo.rotvec_to_matrix(rng.normal(0.0, 0.5, 3)), (rng.uniform(-0.05, 0.05),
                                                                         rng.uniform(-0.03, 0.03), 0.55))


def test_one_frame_fit_recovers_the_scale_and_the_fingertips():
    rng = np.random.default_rng(1)
    hand, depth, truth = _frame(_hand_pose(rng), 1.12, rng)
    s, t = start(hand, depth, K)
    s, t = fit_hand(hand, hand_rays(hand, depth, K), K, s, t)
    assert s == pytest.approx(1 / 1.12, rel=0.01)
    fitted = s * hand.xyz + t
    mid = lambda k: (k[THUMB_TIP] + k[INDEX_TIP]) / 2  # noqa: E731  (the wrist frame's origin)
    assert np.linalg.norm(mid(fitted) - mid(truth)) < 0.0015
    # A start 3 cm off along the ray and 10 % off in scale converges to the same fit.
    s2, t2 = fit_hand(hand, hand_rays(hand, depth, K), K, s * 1.1, t * 1.05)
    assert s2 == pytest.approx(s, rel=0.005) and np.linalg.norm(t2 - t) < 0.002


def test_a_recording_shares_one_scale():
    rng = np.random.default_rng(2)
    frames = []
    for _ in range(4):
        hand, depth, _ = _frame(_hand_pose(rng), 0.9, rng, depth_noise=0.004)
        s, t = start(hand, depth, K)
        frames.append((hand, hand_rays(hand, depth, K), t))
    scale, translations = fit_recording(frames, K, s * 1.05)
    assert scale == pytest.approx(1 / 0.9, rel=0.01) and len(translations) == 4


def test_no_depth_at_the_keypoints_gives_no_start():
    rng = np.random.default_rng(3)
    hand, depth, _ = _frame(_hand_pose(rng), 1.0, rng)
    assert start(hand, np.full_like(depth, np.nan), K) is None
