"""The demonstration object follower (delta_bt.skills.demo_track) on synthetic recordings."""

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.skills.demo_track import (
    hand_pixels,
    held_glass,
    held_throughout,
    refine_by_outline,
    rest_and_held,
    tracked_score,
    upright_in_hand,
)
from delta_bt.skills.hand_fit import onto_rays
from delta_bt.world.hand import FINGER_RADIUS, WRIST

K = np.array([[320.0, 0.0, 320.0], [0.0, 320.0, 180.0], [0.0, 0.0, 1.0]])


def _lift(n: int = 12, grasp: int = 5, lift: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """A pick: the hand approaches along x until frame ``grasp``, then lifts ``lift`` (m) per frame;
    (true object poses, hand poses)."""
    T_rest = geo.transform(geo.rot_z(0.3), (0.5, 0.1, 0.0))
    hands, objects = [], []
    for t in range(n):
        if t <= grasp:
            hands.append(geo.transform(t=(0.4 + 0.02 * t, 0.1, 0.06)))
            objects.append(T_rest)
        else:
            up = geo.transform(t=(0.0, 0.0, lift * (t - grasp)))
            hands.append(up @ hands[grasp])
            objects.append(up @ T_rest)
    return np.array(objects), np.array(hands)


def test_hand_pixels_cover_a_bone_with_the_finger_radius():
    keypoints = np.zeros((21, 3))
    keypoints[:] = (0.0, 0.0, 0.5)  # every joint at the wrist: one disc
    keypoints[WRIST] = (0.0, 0.0, 0.5)
    mask = hand_pixels(keypoints, K, (360, 640), grow_px=0)
    radius = int(np.ceil(320.0 * FINGER_RADIUS / 0.5))  # 6 px at 0.5 m
    rows, cols = np.nonzero(mask)
    assert cols.max() - cols.min() == 2 * radius and rows.max() - rows.min() == 2 * radius
    assert mask[180, 320] and not mask[180, 320 + radius + 1]
    assert hand_pixels(keypoints, K, (360, 640), grow_px=2).sum() > mask.sum()


def test_the_grasp_frame_is_where_the_object_leaves_its_rest_pose_with_the_hand():
    objects, hands = _lift()
    rng = np.random.default_rng(0)
    tracked = [geo.transform(T[:3, :3], T[:3, 3] + rng.normal(0.0, 0.002, 3)) for T in objects]  # 2 mm noise
    k, poses = rest_and_held("pick", objects[0], hands, [tracked_score(T) for T in tracked])
    assert k == 5
    np.testing.assert_allclose(poses[:, :3, 3], objects[:, :3, 3], atol=1e-9)  # the model's poses are exact
    # a place is the same recording backwards: its first frame at rest
    k, poses = rest_and_held("place", objects[0], hands[::-1],
                             [tracked_score(T) for T in tracked[::-1]])
    assert k == len(hands) - 1 - 5
    np.testing.assert_allclose(poses[:, :3, 3], objects[::-1, :3, 3], atol=1e-9)


def test_a_lost_frame_scores_nothing_and_one_bad_frame_cannot_move_the_grasp():
    objects, hands = _lift()
    tracked = list(objects)
    tracked[8] = None  # lost
    tracked[3] = geo.transform(t=objects[3][:3, 3] + (0.0, 0.0, 0.5))  # one wild estimate
    k, _ = rest_and_held("pick", objects[0], hands, [tracked_score(T) for T in tracked])
    assert k == 5
    assert tracked_score(None)(objects[0]) == 0.0
    assert tracked_score(objects[0])(geo.transform(t=objects[0][:3, 3] + (0.01, 0.0, 0.0))) == pytest.approx(0.5)


def test_a_held_objects_grasp_is_found_from_all_frames():
    # A pour: the hand turns the object about x; the frames score the distance to the true poses.
    G = geo.transform(t=(0.0, -0.03, -0.08))  # the object in the hand
    hands = np.array([geo.transform(geo.rot_x(a), (0.5, 0.1, 0.25)) for a in np.linspace(0.0, 1.8, 10)])
    truth = hands @ G
    guess = hands[0] @ geo.transform(t=(0.0, -0.03 + 0.012, -0.08 - 0.007))  # 12 and 7 mm off
    poses = held_throughout(guess, hands, [tracked_score(T) for T in truth])
    assert np.abs(poses[:, :3, 3] - truth[:, :3, 3]).max() < 0.0011  # the last pass's 1 mm step


def test_the_held_glass_is_the_transparent_region_touching_the_hand():
    glass = np.zeros((100, 100), bool)
    glass[10:40, 10:40] = True  # 900 px, beside the hand
    glass[60:95, 60:95] = True  # 1225 px, far from it
    hand = np.zeros((100, 100), bool)
    hand[20:30, 42:50] = True  # 2 px to the right of the first region
    mask = held_glass(glass, hand)
    assert mask is not None and mask.sum() == 900 and mask[20, 20]
    assert held_glass(glass, hand, reach_px=1) is None
    assert held_glass(glass, hand, min_pixels=1000) is None


def test_an_upright_object_in_the_hand_is_placed_at_the_hands_range():
    T_table_cam = geo.transform(geo.rot_x(-np.pi / 2), (0.0, -0.5, 0.2))  # looking along +y, level
    mask = np.zeros((360, 640), bool)
    mask[170:191, 310:331] = True  # centred on the principal point
    hand = np.array([0.05, 0.0, 0.2])  # 0.5 m from the camera, off the optical axis
    T = upright_in_hand(mask, hand, K, T_table_cam, height=0.1)
    np.testing.assert_allclose(T[:3, :3], np.eye(3))
    centre = T[:3, 3] + (0.0, 0.0, 0.05)
    assert np.linalg.norm(centre - T_table_cam[:3, 3]) == pytest.approx(np.linalg.norm(hand - T_table_cam[:3, 3]))
    np.testing.assert_allclose(centre[[0, 2]], (0.0, 0.2), atol=1e-3)  # on the optical axis


def test_one_frames_pose_is_refined_to_its_outline_across_the_view_not_along_it():
    T_table_cam = geo.transform(geo.rot_x(-np.pi / 2), (0.0, -0.5, 0.2))  # camera x = table x, y = table -z
    T0 = geo.transform(t=(0.0, 0.0, 0.1))
    pivot = np.array([0.0, 0.0, 0.15])  # 5 cm up its axis
    turn = geo.transform(t=pivot) @ geo.transform(geo.rot_x(np.radians(3.0))) @ geo.transform(t=-pivot)
    target = geo.transform(t=(0.002, 0.0, 0.0)) @ turn @ T0

    def score(T):  # highest at the target pose
        return -(geo.rotation_angle(T[:3, :3], target[:3, :3]) + 10.0 * np.linalg.norm(T[:3, 3] - target[:3, 3]))

    T = refine_by_outline(T0, score, T_table_cam, centre_height=0.05)
    assert np.degrees(geo.rotation_angle(T[:3, :3], target[:3, :3])) < 0.26  # half the last 0.5 deg step
    np.testing.assert_allclose(T[:3, 3], target[:3, 3], atol=0.00026)
    # along the view (table y here) nothing moves: a target there is not reached
    far = geo.transform(t=(0.0, 0.004, 0.0)) @ T0
    moved = refine_by_outline(T0, lambda T: -(np.linalg.norm(T[:3, 3] - far[:3, 3])
                                              + geo.rotation_angle(T[:3, :3], np.eye(3))), T_table_cam, 0.05)
    np.testing.assert_allclose(moved, T0, atol=1e-12)


def test_fitted_keypoints_move_across_their_rays_towards_the_detected_pixels():
    point = np.array([[0.1, 0.0, 0.5]])
    on = np.array([[320.0 + 320.0 * 0.1 / 0.5, 180.0]])
    np.testing.assert_allclose(onto_rays(point, on, K), point)  # the pixel agrees: unchanged
    moved = onto_rays(point, on + (10.0, 0.0), K, point_sigma=0.003, pixel_sigma=2.0)
    across = (2.0 * 0.5 / 320.0) ** 2  # the pixel's error across the ray at 0.5 m, squared
    weight = 0.003**2 / (0.003**2 + across)  # 0.4795
    np.testing.assert_allclose(moved[0], point[0] + (weight * 10.0 * 0.5 / 320.0, 0.0, 0.0), atol=1e-12)
