"""Human hand keypoints (the 21 of MANO/WiLoR) and the wrist frame the paper builds from them.

Order: 0 wrist; 1-4 thumb (CMC, MCP, IP, tip); 5-8 index (MCP, PIP, DIP, tip); 9-12 middle;
13-16 ring; 17-20 little finger.

The hand frame (the paper's "wrist coordinate system"): with ``d_t`` and ``d_i`` the unit
directions from the wrist to the thumb and index fingertips, ``z = d_t x d_i``, ``y`` the mean of
the two directions, ``x = y x z``, all normalised; the origin is the midpoint of the two tips.
It maps to the robot's tool frame (z along the approach, y the closing axis) by ``R_HAND_TOOL``:
tool z = hand y (towards the fingertips), tool y = hand x (thumb to index), tool x = hand z.
"""

from __future__ import annotations

import itertools

import numpy as np

from delta_bt import geometry as geo

WRIST, THUMB_TIP, INDEX_TIP = 0, 4, 8
FINGERS = {"thumb": (1, 2, 3, 4), "index": (5, 6, 7, 8), "middle": (9, 10, 11, 12), "ring": (13, 14, 15, 16),
           "little": (17, 18, 19, 20)}
#: The hand's bones: (joint, joint) index pairs from the wrist along each finger.
BONES = np.array([pair for joints in FINGERS.values() for pair in itertools.pairwise((WRIST, *joints))])
#: Radius (m) of a finger in the hand model (the bones are cylinders of this radius): an adult's.
FINGER_RADIUS = 0.008
#: Rotation taking tool-frame coordinates to hand-frame coordinates (columns: tool x, y, z in the hand frame).
R_HAND_TOOL = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
T_HAND_TOOL = geo.transform(R_HAND_TOOL)


def wrist_frame(keypoints: np.ndarray) -> np.ndarray:
    """The hand frame ``T_cam_hand`` (4x4) of 21 keypoints (21, 3; m) as the paper constructs it."""
    k = np.asarray(keypoints, dtype=float)
    d_t = k[THUMB_TIP] - k[WRIST]
    d_i = k[INDEX_TIP] - k[WRIST]
    d_t, d_i = d_t / np.linalg.norm(d_t), d_i / np.linalg.norm(d_i)
    z = np.cross(d_t, d_i)
    z /= np.linalg.norm(z)
    y = (d_t + d_i) / 2
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    x /= np.linalg.norm(x)
    return geo.transform(np.column_stack([x, y, z]), (k[THUMB_TIP] + k[INDEX_TIP]) / 2)


def skeleton(T_hand: np.ndarray, opening: float, palm: float = 0.09) -> np.ndarray:
    """21 keypoints (m) of a pinching hand whose wrist frame is ``T_hand``, thumb and index tips
    ``opening`` (m) apart around the frame's origin, the wrist ``palm`` (m) behind it."""
    a = opening / 2
    local = np.zeros((21, 3))
    local[WRIST] = (0.0, -palm, 0.0)
    local[THUMB_TIP], local[INDEX_TIP] = (a, 0.0, 0.0), (-a, 0.0, 0.0)
    # thumb and index joints on the way from the wrist to their tips, bowed outwards
    for finger, tip, bow in (("thumb", (a, 0.0, 0.0), 0.02), ("index", (-a, 0.0, 0.0), -0.015)):
        for j, index in enumerate(FINGERS[finger][:3]):
            s = (j + 1) / 4
            local[index] = (1 - s) * local[WRIST] + s * np.array(tip) + (0.0, 0.0, bow * np.sin(np.pi * s))
    # the other three fingers curled beside the index, behind the object
    for f, finger in enumerate(("middle", "ring", "little")):
        base = np.array([-a * 0.6 - 0.01 * f, -palm * 0.45, -0.02 - 0.018 * f])
        for j, index in enumerate(FINGERS[finger]):
            local[index] = base + (0.012 * j, 0.018 * j - 0.004 * j * j, -0.006 * j)
    return geo.apply(T_hand, local)
