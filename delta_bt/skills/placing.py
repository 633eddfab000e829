"""A place's demonstrated motion fitted to where the object goes: under a shelf board, between two.

The place demonstration, carried over to the held object (:func:`place_frames`), sets it down a
little above its spot, exactly where it was asked to stand. It lowers the object from about 12 cm
above its spot. On a shelf the board
above leaves less room than that: the motion is then kept below the board, and it enters
horizontally along the gripper's axis, the way a bottle is slid onto a shelf. An object set
between two others stands in the middle of the free stretch of the line joining them
(:func:`between_spot`), or is refused before the arm moves when that stretch is too short. The
hand lets go as wide as the room around allows (:func:`release_width`).
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skill_config import POLICIES
from delta_bt.skills.carrying import held_demonstration, tool_poses
from delta_bt.world.scene import Fixture

#: Horizontal entry (m) before the lowered demonstration, and the spacing of its poses; kept
#: between the object's top and the board above it (m); kept between a placed object's footprint
#: and each of its two neighbours' (m). Reasons in ``config/skills.yaml``: place.
ENTRY, STEP = POLICIES.place.entry, POLICIES.place.entry_step
KEEP = POLICIES.place.board_keep
#: m, how far beyond the footprint a board over a spot counts (``config/skills.yaml``: place.board_reach).
BOARD_REACH = POLICIES.place.board_reach
BETWEEN_KEEP = POLICIES.place.between_keep
#: m, a placed object is released this far above its support (``config/skills.yaml``:
#: place.release_height).
RELEASE_HEIGHT = POLICIES.place.release_height
#: How much wider than the grasp (m) the hand opens to let go, widest first (``config/skills.yaml``:
#: retreat.release_openings).
RELEASE_OPENINGS = POLICIES.retreat.release_openings


def place_frames(T_ref_obj: np.ndarray, T_ref_ee: np.ndarray, T_obj_tool: np.ndarray, T_base_spot: np.ndarray,
                 symmetric: bool, release_height: float = RELEASE_HEIGHT) -> tuple[np.ndarray, np.ndarray]:
    """``(T_base_ref, T_ref_tool)``: the frame and the tool poses (N, 4, 4) in it of a place of the
    held object (the tool at ``T_obj_tool`` in its frame) at ``T_base_spot`` (where it is to stand),
    from the demonstrated object poses ``T_ref_obj`` and hand poses ``T_ref_ee``.

    The object is carried over as held (:func:`delta_bt.skills.carrying.held_demonstration`; a
    symmetric one's frame turned with the grasp, the spot's turned the same way, so that the same
    object pose is reached); released ``release_height`` m above the spot; and the demonstrated
    final pose, a little off the reference after parsing, lands exactly on the spot. The result is
    used as demonstrated about the frame (:func:`delta_bt.skills.shaping.as_demonstrated`)."""
    demo, T_obj_tool, turn = held_demonstration(T_ref_obj, T_ref_ee, T_obj_tool, symmetric)
    T_base_ref = geo.transform(t=[0.0, 0.0, release_height]) @ T_base_spot @ geo.transform(geo.rot_z(turn))
    return T_base_ref @ geo.invert(demo[-1]), tool_poses(demo, T_obj_tool)


def under_board(T_base_tool: np.ndarray, T_base_spot: np.ndarray, height: float, radius: float,
                fixtures: dict[str, Fixture], name: str = "it", min_room: float = POLICIES.place.min_room
                ) -> tuple[np.ndarray | None, str]:
    """A place's tool poses (N, 4, 4, base frame) kept under a board above the spot
    ``T_base_spot`` when its room (above an object ``height`` m tall, of footprint ``radius`` m,
    less :data:`KEEP`; a board within :data:`BOARD_REACH` of it) is less than the motion rises:
    lowered only as far as the room allows, entering horizontally as far as it must
    (:func:`enter_under`, :func:`entry_length`). ``(None, why)`` when the room is under
    ``min_room`` m (``name``: the object, for the reason); the same poses (the very array) in the
    open."""
    W = np.asarray(T_base_tool, dtype=float)
    xy, z = T_base_spot[:2, 3], float(T_base_spot[2, 3])
    room = headroom(xy, z, height, radius + BOARD_REACH, fixtures) - KEEP
    if room >= float(W[:, 2, 3].max() - W[-1, 2, 3]):
        return W, ""
    if room < min_room:
        return None, f"no room above {name} there ({max(room, 0.0) * 1000:.0f} mm)"
    return enter_under(W, room, entry_length(W, xy, z, height, radius, fixtures)), ""


def release_width(grasp_width: float, max_width: float, free, openings=RELEASE_OPENINGS) -> float:
    """The opening (m) to let go of an object held at ``grasp_width``: the widest of ``openings``
    wider, within the gripper's ``max_width``, at which ``free(width)`` (the fingers touch nothing
    but the object let go); the narrowest when none is free (the retreat's check then decides)."""
    widths = [min(max_width, grasp_width + extra) for extra in sorted(openings, reverse=True)]
    return next((w for w in widths if free(w)), widths[-1])


def headroom(xy: np.ndarray, z_bottom: float, height: float, radius: float, fixtures: dict[str, Fixture]) -> float:
    """Free height (m) above an object ``height`` tall standing at ``xy`` on ``z_bottom``, up to the
    lowest fixture over its footprint (``radius``); infinite under the open sky."""
    top = z_bottom + height
    room = np.inf
    for fixture in fixtures.values():
        corners = fixture.corners()
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        over = np.all(lo[:2] < np.asarray(xy) + radius) and np.all(hi[:2] > np.asarray(xy) - radius)
        if over and lo[2] >= top - 1e-6:
            room = min(room, float(lo[2] - top))
    return room


def enter_under(T_base_tool: np.ndarray, rise: float, entry: float = ENTRY, step: float = STEP) -> np.ndarray:
    """Tool poses (N, 4, 4) of a place kept at most ``rise`` above the final pose, preceded by a
    horizontal entry of ``entry`` metres along the final tool axis, at that height."""
    T = np.asarray(T_base_tool, dtype=float).copy()
    final = T[-1]
    T[:, 2, 3] = final[2, 3] + np.minimum(T[:, 2, 3] - final[2, 3], rise)
    axis = np.array([final[0, 2], final[1, 2], 0.0])
    if np.linalg.norm(axis) < 1e-6:  # a tool pointing straight down: nothing to slide along
        return T
    axis /= np.linalg.norm(axis)
    line = np.repeat(T[:1], int(np.ceil(entry / step)), axis=0)
    line[:, :3, 3] -= np.outer(np.linspace(entry, step, len(line)), axis)
    return np.concatenate([line, T])


def entry_length(T_base_tool: np.ndarray, xy: np.ndarray, z_bottom: float, height: float, radius: float,
                 fixtures: dict[str, Fixture], longest: float = ENTRY, step: float = STEP) -> float:
    """How far (m) a place's horizontal entry must reach back along the final tool axis from the
    object's spot ``xy`` for the object to start out from under every board (plus one step), at
    most ``longest``: an object set near a shelf's front needs a short entry, which keeps the arm
    away from its own base."""
    axis = np.array([T_base_tool[-1, 0, 2], T_base_tool[-1, 1, 2]])
    if np.linalg.norm(axis) < 1e-6:
        return longest
    axis /= np.linalg.norm(axis)
    for t in np.arange(0.0, longest, step):
        if not np.isfinite(headroom(np.asarray(xy) - t * axis, z_bottom, height, radius, fixtures)):
            return min(t + step, longest)
    return longest


def depth_axis(location) -> np.ndarray:
    """A shelf location's depth axis (unit, xy), pointing in from its open front: the location's own
    x axis (a shelf's depth runs along its x)."""
    return np.array([np.cos(location.yaw), np.sin(location.yaw)])


def back_spot(location, radius: float, margin: float = 0.02, step: float = 0.005) -> np.ndarray:
    """The point (m) of a shelf ``location`` farthest back along its depth axis from the centre where
    an object of footprint ``radius`` still stands ``margin`` inside: on a shelf an object goes to
    the back, leaving the front for the ones placed in front of it."""
    center = np.asarray(location.center, dtype=float)
    axis = depth_axis(location)
    c, s = np.cos(location.yaw), np.sin(location.yaw)
    corners = (radius + margin) * np.array([[c, -s], [s, c]]) @ np.array([[1, 1, -1, -1], [1, -1, 1, -1]])
    best = center
    for t in np.arange(step, float(np.hypot(*location.size)), step):
        xy = center + axis * t
        if not all(location.contains(xy + corner) for corner in corners.T):
            break
        best = xy
    return best


def between_spot(xy_a: np.ndarray, radius_a: float, xy_b: np.ndarray, radius_b: float, radius: float,
                 keep: float = BETWEEN_KEEP) -> tuple[np.ndarray | None, str]:
    """Where (xy, m) an object of footprint ``radius`` stands between objects at ``xy_a`` and
    ``xy_b`` (footprint radii ``radius_a``, ``radius_b``): on the segment joining their centres, in
    the middle of the stretch where it keeps ``keep`` from both. ``(None, why)`` when that stretch
    is empty (the two stand too close for it)."""
    a, b = np.asarray(xy_a, dtype=float)[:2], np.asarray(xy_b, dtype=float)[:2]
    length = float(np.linalg.norm(b - a))
    lo, hi = radius_a + radius + keep, length - radius_b - radius - keep
    if hi < lo:
        need = radius_a + radius_b + 2 * (radius + keep)
        return None, (f"{length * 1000:.0f} mm apart centre to centre, and it needs {need * 1000:.0f} mm "
                      f"({radius * 2000:.0f} mm wide, {keep * 1000:.0f} mm kept on each side)")
    return a + (b - a) / length * (lo + hi) / 2, ""


def taken_by(xy: np.ndarray, radius: float, others: dict[str, tuple[np.ndarray, float]],
             keep: float = BETWEEN_KEEP) -> str | None:
    """The first of ``others`` (name -> (xy, footprint radius), m) standing within ``keep`` of a
    footprint of ``radius`` at ``xy``, or None: where an object is to be set down, nothing else
    may stand."""
    for name, (other, r) in others.items():
        if np.linalg.norm(np.asarray(other, dtype=float)[:2] - np.asarray(xy, dtype=float)[:2]) < radius + r + keep:
            return name
    return None
