"""Certified straight joint-space motions: conservative advancement along a segment.

A discrete check at a resolution can miss a collision between its checked states. Instead, at
each checked state the distances of the moving bodies to the world and to each other bound how
far the arm may move before anything can touch (Schwarzer, Saha and Latombe, "Exact collision
checking of robot paths", WAFR 2002): a point of a body beyond revolute joint ``j`` moves at most
``reach[b, j] * |dq_j|`` when that joint turns by ``dq_j``, where ``reach[b, j]`` bounds the point's
distance from the joint's axis. Along the segment ``a + s (b - a)`` body ``b`` then moves at most
``rate[b] * ds`` with ``rate = reach @ |b - a|``, so the next state to check is ``d / rate`` further
on. Every state between is certified collision-free, so a segment passed here passes any discrete
check on it (:func:`delta_bt.motion.validate.validate`'s 5 mm, OMPL's edge checks): planning and
validation agree by construction.

Near contact (a clearance below ``floor``) the step falls to the validation's resolution and
states are checked as validation checks them.
"""

from __future__ import annotations

import numpy as np

from delta_bt.world.robot_model import RobotModel


def reach_bounds(model: RobotModel, arm_joints: list[str], bodies: list[tuple[str, np.ndarray, float]]) -> np.ndarray:
    """(bodies, joints) bound (m) of the distance from each arm joint's axis to any point of each
    body, whatever the configuration; 0 where the body does not move with the joint.

    Args:
        model: the robot's kinematic tree.
        arm_joints: the joints of the configuration vector, in order.
        bodies: (link, ``T_link_shape``, bounding radius in m) of each body.

    The bound is the chain of fixed offsets from the joint's origin to the body (triangle
    inequality): each joint origin's offset in its parent link, a prismatic joint's offset
    at its farthest travel, then the shape's offset and its radius.
    """
    parent_joint = {j.child: j for j in model.joints.values()}
    reach = np.zeros((len(bodies), len(arm_joints)))
    column = {name: i for i, name in enumerate(arm_joints)}
    for k, (link, T_link_shape, radius) in enumerate(bodies):
        length = float(np.linalg.norm(T_link_shape[:3, 3])) + radius
        while link in parent_joint:  # walk up to the root
            joint = parent_joint[link]
            if joint.name in column:
                reach[k, column[joint.name]] = length
            offset = np.linalg.norm(joint.T_parent_joint[:3, 3])
            if joint.kind == "prismatic":
                offset += max(abs(joint.lower), abs(joint.upper)) * np.linalg.norm(joint.axis)
            length += float(offset)
            link = joint.parent
    return reach


def pair_masks(reach: np.ndarray, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each self pair (P, 2 body indices; -1 a body that never moves), the joints (P, joints)
    that move its first body and not its second, and the other way: a joint that carries both
    moves neither relative to the other (their distance is seen from their common link)."""
    moves = np.vstack([reach > 0, np.zeros((1, reach.shape[1]), dtype=bool)])  # -1: the static base
    a, b = moves[pairs[:, 0]], moves[pairs[:, 1]]
    return a & ~b, b & ~a


def motion_bounds(centres: np.ndarray, radii: np.ndarray, origins: np.ndarray, axes: np.ndarray,
                  reach: np.ndarray, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per body and joint, the terms of how far the body can move along ``delta`` (rad, per unit of the
    segment's parameter) from the state where its centre is at ``centres`` and the joints' axes
    pass through ``origins`` along unit ``axes``: (``W``, ``V``), each (bodies, joints), such that
    the body's points move at most ``W.sum() * t + V.sum() * t**2 / 2`` over a parameter step ``t``.

    ``W[b, j] = |delta_j| * rho[b, j]``, with ``rho`` the largest distance of the body's points from
    joint ``j``'s axis now (centre's distance plus radius); as the joints beyond ``j`` turn, that
    distance grows at most at ``V[b, j] = |delta_j| * sum_{k > j} reach[b, k] |delta_k|``.
    """
    speed = np.abs(delta)
    arm = centres[:, None] - origins[None]  # (bodies, joints, 3)
    along = (arm * axes[None]).sum(axis=2)
    lever = np.sqrt(np.maximum((arm * arm).sum(axis=2) - along * along, 0.0)) + radii[:, None]
    moved = reach > 0
    W = np.where(moved, lever, 0.0) * speed
    beyond = np.cumsum((reach * speed)[:, ::-1], axis=1)[:, ::-1] - reach * speed
    V = np.where(moved, beyond, 0.0) * speed
    return W, V


def travel_step(clearance: np.ndarray, linear: np.ndarray, quadratic: np.ndarray) -> np.ndarray:
    """The largest parameter steps ``t`` with ``linear * t + quadratic * t**2 / 2 <= clearance``
    (each m; inf where nothing moves)."""
    root = linear + np.sqrt(linear**2 + 2.0 * quadratic * clearance)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(root > 0, 2.0 * clearance / np.where(root > 0, root, 1.0), np.inf)


def pair_steps(own: np.ndarray, W: np.ndarray, V: np.ndarray, pairs: np.ndarray,
               masks: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """For each self pair, how far (in the segment's parameter) the arm may move before its two
    bodies can touch.

    Args:
        own: each pair's clearance (m).
        W, V: :func:`motion_bounds` at the state.
        pairs: (P, 2) body indices (-1: a body that never moves); ``masks``: their :func:`pair_masks`.
    """
    W0, V0 = (np.vstack([M, np.zeros((1, M.shape[1]))]) for M in (W, V))  # -1: the static base
    first, second = masks
    linear = (W0[pairs[:, 0]] * first).sum(axis=1) + (W0[pairs[:, 1]] * second).sum(axis=1)
    quadratic = (V0[pairs[:, 0]] * first).sum(axis=1) + (V0[pairs[:, 1]] * second).sum(axis=1)
    return travel_step(own, linear, quadratic)


def probes(span: float, spacing: float) -> list[float]:
    """Fractions of a segment spanning ``span`` (rad, the largest joint's travel) at which single
    states are checked before the segment is certified, ``spacing`` (rad) apart at most, middle first
    then the halves' middles (a blocked segment is usually found at one of them, cheaply)."""
    count = int(span // spacing)
    order, halves = [], [(1, count)]
    while halves:
        low, high = halves.pop(0)
        if low <= high:
            middle = (low + high) // 2
            order.append(middle / (count + 1))
            halves += [(low, middle - 1), (middle + 1, high)]
    return order
