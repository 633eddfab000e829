"""A held object's safety margin in transit, relaxed only where a motion's ends need it.

The robot knows a held object's pose in the hand to a few millimetres (its estimate at the
grasp), so the way between two skills keeps the object a margin clear of everything. The ends of
such a way often lie closer than that to something: a place starts under the shelf's top board, a
lift ends just above the table. Planning exactly in that case (no margin anywhere) lets the path
graze any obstacle on the way. Instead the margin is dropped only for the obstacles an end lies
within it of (checked exactly), and kept for all the others.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from delta_bt.motion.checker import HELD, TARGET, MotionChecker, StateChecks
from delta_bt.types import Contact
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot

#: The most obstacles the margin is dropped for: an end within the margin of more is planned exactly.
MOST_RELAXED = 4


class CheckerPair(StateChecks):
    """Valid where both checkers are: one keeps the held object's margin from most obstacles, the
    other checks the rest exactly (the same arm and opening, two disjoint sets of obstacles; each
    state's link poses computed once for both)."""

    def __init__(self, margin: MotionChecker, exact: MotionChecker, relaxed: tuple[str, ...]) -> None:
        self.margin, self.exact, self.relaxed = margin, exact, relaxed
        self.robot, self.width, self.kinematics = margin.robot, margin.width, margin.kinematics

    @property
    def checks(self) -> int:
        return self.margin.checks + self.exact.checks

    def contacts(self, q: np.ndarray, first_only: bool = True) -> list[Contact]:
        """Collisions at ``q``: the grown object's with most obstacles, the exact one's with the rest."""
        poses = self.kinematics.link_poses(q, self.width)
        found = self.margin._contacts(poses, first_only)
        if not (first_only and found):
            found += self.exact._contacts(poses, first_only)
        return found[:1] if first_only else found

    def _valid_at(self, poses: dict[str, np.ndarray]) -> bool:
        return self.margin._valid_at(poses) and self.exact._valid_at(poses)

    def _step_at(self, poses: dict[str, np.ndarray], delta: np.ndarray) -> float | None:
        steps = (self.margin._step_at(poses, delta), self.exact._step_at(poses, delta))
        return None if None in steps else min(steps)


def transit_checker(robot: Robot, cmap: CollisionMap, width: float, held: tuple[ObjectModel, np.ndarray],
                    padded: tuple[ObjectModel, np.ndarray], ends: Iterable[np.ndarray],
                    target: tuple[ObjectModel, np.ndarray] | None = None, carry_tilt: float | None = None,
                    plain: MotionChecker | None = None) -> MotionChecker | CheckerPair | None:
    """The checker a held object's transit between ``ends`` (rad) plans with: ``padded`` (the
    held object grown by the margin) against every obstacle but those an end has within the
    margin, ``held`` exactly against those. None where an end touches something with the arm or
    the exact object, or the grown object touches the arm, or more than :data:`MOST_RELAXED`
    obstacles lie within the margin: no margin helps there. ``plain``: the caller's checker of
    ``padded`` against everything (these same arguments), when it plans many transits in one map:
    building it is most of the cost where no end is near anything."""
    ends = [np.asarray(q, dtype=float) for q in ends]
    obstacles = set(cmap.as_fixtures()) | ({TARGET} if target is not None else set())
    relaxed: list[str] = []
    while True:
        margin = plain if plain is not None and not relaxed else MotionChecker(
            robot, cmap.without(relaxed), width, padded, target=None if TARGET in relaxed else target,
            carry_tilt=carry_tilt)
        touching = next((c for q in ends for c in margin.contacts(q)), None)
        if touching is None:
            break
        if touching.body_a != HELD or touching.body_b not in obstacles or len(relaxed) >= MOST_RELAXED:
            return None
        relaxed.append(touching.body_b)
    if not relaxed:
        return margin
    exact = MotionChecker(robot, cmap.only(relaxed), width, held, target=target if TARGET in relaxed else None)
    if not all(exact.valid(q) for q in ends):
        return None
    return CheckerPair(margin, exact, tuple(relaxed))
