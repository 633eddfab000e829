"""Making room for a grasp: which neighbour stands in the hand's way, and where to set it aside.

A grasp comes at its object from the robot's side (its approach faces the robot's base, then
turns about the object's axis). An object standing in front of the target, nearer than the open
hand is wide, blocks every such approach; a person moves it aside first. The corridor of the
approach runs from the target's centre towards the base for :attr:`ClearPolicy.corridor_length`,
as wide as the open hand (:attr:`ClearPolicy.hand_half_width` each side of its axis); a neighbour
whose footprint reaches into it blocks (:func:`blockers`, nearest first). It is set down again on
the same location where it keeps :attr:`ClearPolicy.keep` from every other object, the target
and the corridor, and stands :attr:`ClearPolicy.edge_margin` inside the location: of those spots
on a grid of :attr:`ClearPolicy.grid_step`, the one nearest where it stood (:func:`aside_spot`),
so that the arm carries it the least. Where the location has no such spot (a crowded staging
area), it is parked off it on a known support (:func:`parking_spot`): not on any named location,
clear of the other fixtures standing there and of every object, within the arm's comfortable
reach (:attr:`ClearPolicy.park_reach`), and put back once the grasped object has been set down.

Pure geometry in the base frame (m, xy), the robot's base at the origin: no world, no robot.
"""

from __future__ import annotations

import numpy as np

from delta_bt.skill_config import POLICIES, ClearPolicy

Footprints = dict[str, tuple[np.ndarray, float]]


def _corridor_distance(points: np.ndarray, target_xy: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """(distance from the corridor's axis, distance along it) of each of ``points`` (N, 2): the
    axis runs from ``target_xy`` towards the origin for ``length``; along it is clipped to the
    segment, so beyond its ends the distance is to the nearest end."""
    toward = -np.asarray(target_xy, float) / max(float(np.linalg.norm(target_xy)), 1e-9)
    rel = np.asarray(points, float).reshape(-1, 2) - np.asarray(target_xy, float)
    along = rel @ toward
    clipped = np.clip(along, 0.0, length)
    return np.linalg.norm(rel - np.outer(clipped, toward), axis=1), along


def blockers(target_xy: np.ndarray, others: Footprints, policy: ClearPolicy = POLICIES.clear) -> list[str]:
    """The names among ``others`` (name -> (xy, footprint radius)) whose footprints reach into the
    approach corridor to ``target_xy`` (see the module docstring), in front of the target (not
    behind it), nearest the target first."""
    found = []
    for name, (xy, radius) in others.items():
        off, along = _corridor_distance(np.asarray(xy, float)[None, :2], target_xy, policy.corridor_length)
        if along[0] > 0.0 and off[0] < policy.hand_half_width + radius:
            found.append((float(along[0]), name))
    return [name for _, name in sorted(found)]


def aside_spot(location, moved: str, radius: float, target_xy: np.ndarray, target_radius: float,
               others: Footprints, seen: np.ndarray | None = None,
               policy: ClearPolicy = POLICIES.clear) -> np.ndarray | None:
    """Where (xy) to set ``moved`` (footprint ``radius``) down on ``location`` (a
    :class:`delta_bt.world.scene.Location`) out of the way of the grasp of the target at
    ``target_xy`` (``target_radius``), among ``others`` (name -> (xy, radius); ``moved``'s own entry
    is left out), nor near the points ``seen`` standing on it ((M, 2)): see the module docstring.
    None when no spot is free."""
    c, s = np.cos(location.yaw), np.sin(location.yaw)
    axes = np.array([[c, -s], [s, c]])
    half = np.asarray(location.size, float) / 2 - radius - policy.edge_margin
    if np.any(half < 0):
        return None
    grid = [np.arange(-h, h + 1e-9, policy.grid_step) for h in half]
    local = np.array(np.meshgrid(*grid, indexing="ij")).reshape(2, -1).T
    spots = np.asarray(location.center, float) + local @ axes.T
    free = _free(spots, moved, radius, target_xy, target_radius, others, policy, seen)
    if not free.any():
        return None
    start = others[moved][0] if moved in others else target_xy
    candidates = spots[free]
    return candidates[int(np.argmin(np.linalg.norm(candidates - np.asarray(start, float)[:2], axis=1)))]


def _free(spots: np.ndarray, moved: str, radius: float, target_xy: np.ndarray, target_radius: float,
          others: Footprints, policy: ClearPolicy, seen: np.ndarray | None = None) -> np.ndarray:
    """Which ``spots`` (N, 2) leave :attr:`ClearPolicy.keep` between ``moved``'s footprint there and
    every other object's, the target's, the target's approach corridor and the points ``seen``
    ((M, 2): something stands there that the robot has not named)."""
    free = np.ones(len(spots), bool)
    if seen is not None and len(seen):
        from scipy.spatial import cKDTree

        nearest, _ = cKDTree(np.asarray(seen, float)[:, :2]).query(spots)
        free &= nearest >= radius + policy.keep
    standing = [(xy, r) for name, (xy, r) in others.items() if name != moved] + [(target_xy, target_radius)]
    for xy, r in standing:
        free &= np.linalg.norm(spots - np.asarray(xy, float)[:2], axis=1) >= radius + r + policy.keep
    off, _ = _corridor_distance(spots, target_xy, policy.corridor_length)
    return free & (off >= policy.hand_half_width + radius + policy.keep)


def parking_spot(supports, locations, moved: str, radius: float, target_xy: np.ndarray, target_radius: float,
                 others: Footprints, fixtures=(), seen: np.ndarray | None = None,
                 policy: ClearPolicy = POLICIES.clear):
    """``(fixture, xy)``: where to park ``moved`` (footprint ``radius``) off every named location,
    on the top of one of ``supports`` (:class:`delta_bt.world.scene.Fixture`), out of the way of
    the grasp at ``target_xy`` (see the module docstring); ``locations`` are the named ones, kept
    :attr:`ClearPolicy.keep` clear of its footprint; ``fixtures`` the others that may stand on a
    support (a shelf's walls), kept as clear, as are the points ``seen``. The spot nearest where
    ``moved`` stood; None when no support has one."""
    start = np.asarray(others[moved][0] if moved in others else target_xy, float)[:2]
    lo, hi = policy.park_reach
    best, best_distance = None, np.inf
    for support in supports:
        corners = support.corners()[:, :2]
        grid = [np.arange(a, b + 1e-9, policy.grid_step) for a, b in zip(corners.min(axis=0), corners.max(axis=0))]
        spots = np.array(np.meshgrid(*grid, indexing="ij")).reshape(2, -1).T
        reach = np.linalg.norm(spots, axis=1)
        spots = spots[(reach >= lo) & (reach <= hi)]
        clear = policy.keep + radius
        spots = spots[[support.over_top(xy, radius + policy.edge_margin)
                       and not any(f.over_top(xy, -clear) for f in fixtures if f.name != support.name
                                   and f.top_z > support.top_z + 1e-3)
                       and not any(_near_rectangle(loc, xy, clear) for loc in locations) for xy in spots]]
        if not len(spots):
            continue
        free = _free(spots, moved, radius, target_xy, target_radius, others, policy, seen)
        if not free.any():
            continue
        distances = np.linalg.norm(spots[free] - start, axis=1)
        k = int(np.argmin(distances))
        if distances[k] < best_distance:
            best, best_distance = (support, spots[free][k]), float(distances[k])
    return best


def _near_rectangle(location, xy: np.ndarray, margin: float) -> bool:
    """Whether ``xy`` lies within ``margin`` of ``location``'s rectangle (or in it)."""
    c, s = np.cos(-location.yaw), np.sin(-location.yaw)
    dx, dy = xy[0] - location.center[0], xy[1] - location.center[1]
    return bool(abs(c * dx - s * dy) <= location.size[0] / 2 + margin and abs(s * dx + c * dy) <= location.size[1] / 2
                + margin)
