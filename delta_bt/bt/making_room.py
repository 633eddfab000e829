"""Making room for a grasp: a mixin of :class:`delta_bt.bt.robot_skills.RobotSkills` that moves a
neighbour standing in the hand's way aside before a pick, and puts it back afterwards.

When no motion reaches a grasp, the objects standing in front of the target within the open
hand's width (:func:`delta_bt.skills.clearing.blockers`; every object named in the scene is
looked for in the location's view first: an opaque one the task never named is only points in
the map) are set aside in turn, nearest first, and the grasp is planned again after each: on the
same location where it has room (:func:`delta_bt.skills.clearing.aside_spot`), else parked off it
on a known support (:func:`delta_bt.skills.clearing.parking_spot`), from where it is put back
where it stood once the hand is free again (after the next place). Symbolically nothing changes:
the neighbour stays ``at`` its location for the planner, and is there again when the task ends.
"""

from __future__ import annotations

import numpy as np

from delta_bt.skills import clearing
from delta_bt.types import GroundAction
from delta_bt.world.scene import Location

#: At most this many neighbours are set aside for one grasp.
MAX_MOVED = 2


class MakingRoom:
    """See the module docstring; mixed into ``RobotSkills``."""

    #: Whether a neighbour is being moved now (its pick and place make no room themselves).
    moving_aside: bool = False

    def _blocked(self, action: GroundAction, attempt: int, reason: str) -> tuple[bool, str]:
        """A pick of ``action``'s object found no motion (``reason``): set the neighbours in its way
        aside and pick it again, or fail with ``reason`` and what stood in the way."""
        if self.moving_aside or self.memory.held is not None:
            return False, reason
        name, location = action.args[0], action.args[1]
        moved = []
        if not self._view(location)[0]:
            return False, reason
        for _ in range(MAX_MOVED):
            ok, why, other = self._set_aside_one(name, location, attempt, moved)
            if other is None:  # nothing (more) in the way
                break
            if not ok:
                return False, f"{reason}; moving '{other}' out of the way failed: {why}"
            moved.append(other)
            ok, why = self._view(location)
            if ok:
                self.moving_aside = True  # the pick again, without moving more
                try:
                    ok, why = self._pick(action, attempt)
                finally:
                    self.moving_aside = False
            if ok:
                return True, ""
            reason = why
        if moved:
            return False, f"{reason} (after moving {', '.join(repr(m) for m in moved)} out of the way)"
        return False, reason

    def _neighbours(self, name: str, location: str) -> dict[str, tuple[np.ndarray, float]]:
        """The objects the robot knows stand on ``location``, but ``name``: looked for in this view
        first when it has not located them."""
        for other in self.env.objects:
            located = self._located()
            if other != name and other not in located and other != self.memory.held:
                seen = self._locate(other, location, add=False)
                # one detection of two objects of a kind (two cola bottles) is the one located already
                taken = seen.found and any(np.linalg.norm(T[:2, 3] - seen.pose[:2, 3]) < self.models[k].footprint_radius
                                           for k, T in located.items())
                if seen.found and not taken and self.env.locations[location].contains(seen.pose[:2, 3]):
                    self.memory.poses[other] = seen.pose
        loc = self.env.locations[location]
        return {other: (T[:2, 3], self.models[other].footprint_radius) for other, T in self._located().items()
                if other not in (name, self.memory.held) and loc.contains(T[:2, 3])}

    def _set_aside_one(self, name: str, location: str, attempt: int, moved: list[str]):
        """(ok, why, the neighbour moved or None when none is in the way)."""
        others = self._neighbours(name, location)
        target_xy, target_r = self.memory.poses[name][:2, 3], self.models[name].footprint_radius
        ahead = [b for b in clearing.blockers(target_xy, others) if b not in moved]
        if not ahead:
            return True, "", None
        other = ahead[0]
        radius = others[other][1]
        if other not in self.memory.poses:  # glimpsed only: looked for before it is handled
            ok, why = self._lookfor(GroundAction("lookfor", (other, location)), attempt)
            if not ok:
                return False, why, other
        loc = self.env.locations[location]
        seen = self._standing_points(other)
        spot = clearing.aside_spot(loc, other, radius, target_xy, target_r, others, seen)
        where = location
        if spot is None:
            supports = [f for f in self.env.fixtures.values() if f.support]
            parked = clearing.parking_spot(supports, list(self.env.locations.values()), other, radius, target_xy,
                                           target_r, others, fixtures=list(self.env.fixtures.values()), seen=seen)
            if parked is None:
                return False, f"no free spot for it on {location} or beside it", other
            support, spot = parked
            where = f"aside_{other}"
            size = 2 * radius + 0.04
            self.env.locations[where] = Location(where, support.name, (float(spot[0]), float(spot[1])),
                                                 (size, size), 0.0, support.top_z)
        before = self.memory.poses[other].copy()
        self.moving_aside = True
        try:
            ok, why = self._pick(GroundAction("pick", (other, location)), attempt)
            if ok:
                ok, why = self._set_down(self._surface_pose(spot, where), attempt, f"set {other} aside", where)
                if not ok and self.memory.held == other:  # set down again where it stood
                    self._set_down(before, attempt, f"put {other} back", location)
        finally:
            self.moving_aside = False
        if where != location and ok:
            self.memory.parked[other] = (before, location, where)
            self.memory.released_at[other] = location  # for the planner it has not left its location
        elif where != location:
            self.env.locations.pop(where, None)
        return ok, why, other

    def _standing_points(self, moved: str) -> np.ndarray:
        """The map's points (xy) that stand above a support (1 cm up or more), but ``moved``'s own:
        where something the robot has not named stands."""
        cloud = self.memory.cloud
        if not len(cloud):
            return np.zeros((0, 2))
        tops = np.array([f.top_z for f in self.env.fixtures.values() if f.support] or [0.0])
        low = np.abs(cloud[:, 2:3] - tops[None, :]).min(axis=1) < 0.01
        own = self._own_points(cloud, self.memory.eyes, self.memory.poses[moved], self.models[moved], True)
        return cloud[~low & ~own][:, :2]

    def _put_back_parked(self, what: str) -> tuple[bool, str]:
        """Put every parked neighbour back where it stood (the hand is free: a place just ended)."""
        if self.moving_aside:
            return True, ""
        for other, (before, location, where) in list(self.memory.parked.items()):
            self.moving_aside = True
            try:
                ok, why = self._lookfor(GroundAction("lookfor", (other, where)), 0)
                if ok:
                    ok, why = self._pick(GroundAction("pick", (other, where)), 0)
                if ok:
                    ok, why = self._set_down(before, 0, f"put {other} back", location)
            finally:
                self.moving_aside = False
            if not ok:
                return False, f"{what}: putting '{other}' back where it stood failed: {why}"
            del self.memory.parked[other]
            self.env.locations.pop(where, None)
        return True, ""
