"""Where the open fingers fit: the entry's direction along the walls that flank it, and a grasp's
sideways shift that centres the fingers between obstacles.

Between the dividers of a tight shelf, or between two bottles in a row, the open fingers have a
few millimetres on each side. The demonstrated grasp closes about the object's axis, and the
object seldom stands in the middle of its gap. This shifts the grasp along the closing axis (the
tool's y) so that the outer faces of the fingers are equally far from the nearest obstacle on
each side of the corridor they sweep on a straight entry, never so far that an inner face would
touch the object. Before that, :func:`entry_turn` lays a straight entry along the walls on its
sides (a compartment's dividers): an entry along the ray from the robot's base crosses them at an
angle wherever the compartment is off that ray.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from delta_bt import geometry as geo
from delta_bt.skill_config import POLICIES
from delta_bt.world.collision_map import CollisionMap
from delta_bt.world.robot_config import Robot
from delta_bt.world.scene import Fixture

#: Obstacles farther than this (m) beyond a finger's outer face do not constrain it; an obstacle
#: on one side only keeps at least this (m) from the finger; a wall is a fixture whose longer
#: horizontal side is at least this many times its shorter one (``config/skills.yaml``: corridor).
REACH = POLICIES.corridor.reach
ONE_SIDED_CLEARANCE = POLICIES.corridor.one_sided_clearance
WALL_ASPECT = POLICIES.corridor.wall_aspect


def lateral_shift(T_base_grasp: np.ndarray, obstacles: dict[str, Fixture], opening: float, thickness: float,
                  pad_half_width: float, z_range: tuple[float, float], limit: float) -> float:
    """The shift (m, along the grasp's tool y) that centres the open fingers in their corridor.

    Args:
        T_base_grasp: the tool pose at the grasp.
        obstacles: everything the fingers may touch (the target object excluded).
        opening: the distance between the inner finger faces (m).
        thickness: a finger's thickness along the closing axis (m).
        pad_half_width: half the finger's extent along the tool x (m).
        z_range: the tool-z interval the fingers sweep, in the grasp's tool frame (m).
        limit: the largest shift allowed (the inner faces' clearance to the object).
    """
    T_tool_world = geo.invert(T_base_grasp)
    outer = opening / 2 + thickness
    low, high = -np.inf, np.inf  # nearest obstacle faces below and above the corridor (tool y)
    for fixture in obstacles.values():
        local = geo.apply(T_tool_world, fixture.corners())  # its bounding box in the tool frame
        lo, hi = local.min(axis=0), local.max(axis=0)
        if hi[0] < -pad_half_width or lo[0] > pad_half_width or hi[2] < z_range[0] or lo[2] > z_range[1]:
            continue
        if lo[1] > 0 and lo[1] < outer + REACH:
            high = min(high, lo[1])
        elif hi[1] < 0 and hi[1] > -outer - REACH:
            low = max(low, hi[1])
    if np.isfinite(low) and np.isfinite(high):
        shift = (low + high) / 2
    elif np.isfinite(high):
        shift = min(0.0, high - ONE_SIDED_CLEARANCE - outer)
    elif np.isfinite(low):
        shift = max(0.0, low + ONE_SIDED_CLEARANCE + outer)
    else:
        shift = 0.0
    return float(np.clip(shift, -limit, limit))


def _walls_beside(T_base_grasp: np.ndarray, fixtures, opening: float, thickness: float, depth: float,
                  heights: tuple[float, float]):
    """The long horizontal axis (unit, xy, pointing the entry's way) of each box fixture that
    flanks a straight entry of ``depth`` m onto the grasp: wall-like (:data:`WALL_ASPECT`), at
    least ``depth`` long, overlapping the finger ``heights`` (world z, m) and within
    :data:`REACH` of a finger's outer face beside the entry."""
    p = T_base_grasp[:2, 3]
    a = T_base_grasp[:2, 2] / np.linalg.norm(T_base_grasp[:2, 2])
    c = np.array([-a[1], a[0]])  # horizontal, across the entry
    outer = opening / 2 + thickness
    for fixture in fixtures:
        if fixture.kind != "box":
            continue
        size = np.asarray(fixture.box_size)
        R = fixture.T_world_fixture[:3, :3]
        long_axis = 0 if size[0] >= size[1] else 1
        if size[long_axis] < max(depth, WALL_ASPECT * size[1 - long_axis]):
            continue
        corners = fixture.corners()
        if corners[:, 2].max() < heights[0] or corners[:, 2].min() > heights[1]:
            continue
        along, across = (corners[:, :2] - p) @ a, (corners[:, :2] - p) @ c
        if along.max() < -depth or along.min() > 0.0:
            continue  # not beside the entry
        if not (0.0 < across.min() < outer + REACH or -outer - REACH < across.max() < 0.0):
            continue  # across the entry, or too far aside to guide it
        u = R[:2, long_axis] / np.linalg.norm(R[:2, long_axis])
        yield u if u @ a >= 0 else -u


def entry_turn(T_base_grasp: np.ndarray, fixtures, opening: float, thickness: float, depth: float,
               heights: tuple[float, float], max_turn: float) -> float:
    """The turn (rad, about the vertical through the grasp point) that lays a straight entry of
    ``depth`` m along the walls flanking it (:func:`_walls_beside`), so that the fingers run
    parallel to a compartment's dividers; 0 when no wall flanks it or the walls would turn the
    entry by more than ``max_turn``. Walls on both sides turn it by the mean of their angles.

    Args:
        T_base_grasp: the tool pose at the grasp (its z the approach, horizontal or nearly).
        fixtures: the known fixtures (the walls' geometry; a voxelised cloud is not a wall).
        opening: the distance between the inner finger faces (m).
        thickness: a finger's thickness along the closing axis (m).
        depth: the straight entry's length (m).
        heights: the world-z interval (m) the fingers occupy.
        max_turn: the largest turn (rad) made.
    """
    a = T_base_grasp[:2, 2]
    if np.linalg.norm(a) < 1e-6:
        return 0.0  # a grasp from straight above: no entry to lay along anything
    a = a / np.linalg.norm(a)
    turns = [float(np.arctan2(a[0] * u[1] - a[1] * u[0], a @ u))
             for u in _walls_beside(T_base_grasp, fixtures, opening, thickness, depth, heights)]
    turns = [t for t in turns if abs(t) <= max_turn]
    return float(np.mean(turns)) if turns else 0.0


#: The most (rad) the walls beside a grasp's entry turn it; what centring the fingers keeps
#: between an inner face and the object (m); a grasp's straight entry (m). Reasons in
#: ``config/skills.yaml``: grasp.
ENTRY_MAX_TURN = float(np.radians(POLICIES.grasp.entry_max_turn_deg))
CORRIDOR_KEEP = POLICIES.grasp.corridor_keep
STRAIGHT = POLICIES.grasp.straight


def finger_size(robot: Robot) -> tuple[float, float]:
    """A finger's thickness along the closing axis and its pads' extent along the tool x (m)."""
    gripper = robot.config.gripper
    links = {robot.model.joints[j].child for j in gripper.finger_joints}
    fingers = [s for s in robot.model.shapes if s.link in links and s.kind == "box"]
    return max((s.dims[1] for s in fingers), default=0.0), gripper.pad_width


@dataclass(frozen=True)
class GraspCorridor:
    """Where the open fingers fit around a grasp of an object ``radius`` m at its grasp band, for
    ``robot``'s fingers opened to ``width`` m among ``cmap``'s obstacles (the target's own points
    removed), with a straight entry of ``straight`` m: the corridor of
    :mod:`delta_bt.skills.grasping`'s policy."""

    robot: Robot
    cmap: CollisionMap
    width: float
    radius: float
    straight: float = STRAIGHT

    def entry_turn(self, T_base_grasp: np.ndarray) -> float:
        """The turn (rad) about the vertical through the grasp that lays its straight entry along
        the known walls beside it (:func:`entry_turn`)."""
        thickness, pad = finger_size(self.robot)
        z = float(T_base_grasp[2, 3])
        return entry_turn(T_base_grasp, self.cmap.fixtures, self.width, thickness, self.straight,
                          (z - pad / 2, z + pad / 2), ENTRY_MAX_TURN)

    def centred(self, T_base_obj: np.ndarray, T_obj_grasp: np.ndarray) -> np.ndarray:
        """``T_base_obj`` moved along the grasp's closing axis so that the fingers centre in their
        corridor (:func:`lateral_shift`), by at most what keeps :data:`CORRIDOR_KEEP` between an
        inner face and the object."""
        gripper = self.robot.config.gripper
        thickness, _ = finger_size(self.robot)
        T_grasp = T_base_obj @ T_obj_grasp
        z_lo, z_hi = gripper.pad_z_range
        limit = max(0.0, (self.width - 2 * self.radius) / 2 - CORRIDOR_KEEP)
        shift = lateral_shift(T_grasp, self.cmap.as_fixtures(), self.width, thickness, gripper.pad_width / 2,
                              (z_lo - self.straight, z_hi), limit)
        return geo.transform(t=T_grasp[:3, 1] * shift) @ T_base_obj
