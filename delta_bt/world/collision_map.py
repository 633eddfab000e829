"""Collision map for motion planning: voxel boxes from a point cloud plus the known fixtures.

Points (base frame, m) are binned into cubic voxels of ``voxel`` size; occupied voxels are merged
into as few axis-aligned boxes as a greedy sweep finds (runs along x, then equal runs along y,
then equal rectangles along z), as the paper's "approximated collision map" of blue boxes.
The target object's own points can be removed before a grasp (a vertical cylinder around it),
and the held object is carried with the gripper by the collision checker.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from delta_bt import geometry as geo
from delta_bt.world.scene import Fixture


@dataclass(frozen=True)
class Box:
    """An axis-aligned box: ``center`` and ``size`` (m, base frame)."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]


@dataclass(frozen=True)
class CollisionMap:
    """Obstacles for the motion planner: merged voxel boxes and known fixtures."""

    boxes: tuple[Box, ...]
    fixtures: tuple[Fixture, ...] = ()
    voxel: float = 0.02

    def as_fixtures(self) -> dict[str, Fixture]:
        """Every obstacle as a fixture (``map/<i>`` for the boxes), for :class:`CollisionWorld`."""
        out = {f.name: f for f in self.fixtures}
        for i, box in enumerate(self.boxes):
            out[f"map/{i}"] = Fixture(f"map/{i}", "box", box.size, geo.transform(t=box.center),
                                      (0.2, 0.4, 0.9, 0.5), False)
        return out

    def without(self, names) -> CollisionMap:
        """This map less the obstacles ``names`` (as :meth:`as_fixtures` names them)."""
        names = set(names)
        return CollisionMap(tuple(b for i, b in enumerate(self.boxes) if f"map/{i}" not in names),
                            tuple(f for f in self.fixtures if f.name not in names), self.voxel)

    def only(self, names) -> CollisionMap:
        """The obstacles ``names`` of this map (as :meth:`as_fixtures` names them)."""
        names = set(names)
        return CollisionMap(tuple(b for i, b in enumerate(self.boxes) if f"map/{i}" in names),
                            tuple(f for f in self.fixtures if f.name in names), self.voxel)

    def occupied(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (N, 3) lies inside one of the boxes."""
        points = np.atleast_2d(points)
        inside = np.zeros(len(points), dtype=bool)
        for box in self.boxes:
            half = np.asarray(box.size) / 2
            inside |= np.all(np.abs(points - np.asarray(box.center)) <= half + 1e-12, axis=1)
        return inside


def inside_cylinder(points: np.ndarray, center_xy: np.ndarray, radius: float, z_range: tuple[float, float],
                    ) -> np.ndarray:
    """Whether each of ``points`` (N, 3; m) lies inside a vertical cylinder (an object's own points)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    return (np.linalg.norm(points[:, :2] - np.asarray(center_xy), axis=1) <= radius) & (
        points[:, 2] >= z_range[0]) & (points[:, 2] <= z_range[1])


def near_object(points: np.ndarray, T: np.ndarray, radius: float, height: float, margin: float) -> np.ndarray:
    """Whether each of ``points`` (N, 3; m) lies within ``margin`` (m) of an object's hull (a
    cylinder of ``radius`` and ``height`` up its own z axis from its frame ``T``, upright or not:
    an object in the gripper tilts as it pours)."""
    local = geo.apply(geo.invert(T), np.asarray(points, dtype=float).reshape(-1, 3))
    return (np.hypot(local[:, 0], local[:, 1]) < radius + margin) & (local[:, 2] > -margin) & (
        local[:, 2] < height + margin)


def remove_cylinder(points: np.ndarray, center_xy: np.ndarray, radius: float, z_range: tuple[float, float],
                    ) -> np.ndarray:
    """``points`` without those inside a vertical cylinder (an object's own points, before a grasp)."""
    points = np.asarray(points, dtype=float)
    return points[~inside_cylinder(points, center_xy, radius, z_range)]


def seen_through(points: np.ndarray, eyes: np.ndarray, center_xy: np.ndarray, radius: float,
                 z_range: tuple[float, float], near: float, far: float) -> np.ndarray:
    """Whether each of ``points`` (N, 3; m) was measured on a ray, from its camera at ``eyes`` (N, 3),
    that passes through a vertical cylinder (axis at ``center_xy``, ``radius``, heights ``z_range``),
    at most ``near`` (m) before the ray enters it or ``far`` after it leaves: where a stereo
    network's error on a glass object puts that object's points, along the rays that see it, not
    around it. A ray that crosses only the cylinder's top rim counts: it passes through the glass."""
    points, eyes = np.asarray(points, float).reshape(-1, 3), np.asarray(eyes, float).reshape(-1, 3)
    ray = points - eyes
    length = np.linalg.norm(ray, axis=1)
    d = ray / np.maximum(length, 1e-9)[:, None]
    # the horizontal circle: |e + s d - c|^2 = r^2 in the ray's length s, a s^2 + 2 b s + k = 0
    offset = eyes[:, :2] - np.asarray(center_xy, float)
    a = np.einsum("ij,ij->i", d[:, :2], d[:, :2])
    b = np.einsum("ij,ij->i", d[:, :2], offset)
    k = np.einsum("ij,ij->i", offset, offset) - radius**2
    vertical = a < 1e-12
    root = np.sqrt(np.maximum(b**2 - a * k, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        s_in = np.where(vertical, np.where(k <= 0, -np.inf, np.inf), (-b - root) / a)
        s_out = np.where(vertical, np.where(k <= 0, np.inf, -np.inf), (-b + root) / a)
        # the slab between the heights
        low, high = (z_range[0] - eyes[:, 2]) / d[:, 2], (z_range[1] - eyes[:, 2]) / d[:, 2]
    flat = np.abs(d[:, 2]) < 1e-12
    inside_z = (eyes[:, 2] >= z_range[0]) & (eyes[:, 2] <= z_range[1])
    z_in = np.where(flat, np.where(inside_z, -np.inf, np.inf), np.minimum(low, high))
    z_out = np.where(flat, np.where(inside_z, np.inf, -np.inf), np.maximum(low, high))
    enter, leave = np.maximum(s_in, z_in), np.minimum(s_out, z_out)
    crosses = (b**2 - a * k >= 0) & (enter <= leave) & (leave > 0)
    return crosses & (length >= enter - near) & (length <= leave + far)


def fixture_distance(points: np.ndarray, fixtures) -> np.ndarray:
    """Each point's distance (m) to the nearest of ``fixtures`` (boxes and upright cylinders; inf
    when there are none): how far it is from the known environment."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    nearest = np.full(len(points), np.inf)
    for f in fixtures:
        local = geo.apply(geo.invert(f.T_world_fixture), points)
        if f.kind == "box":
            outside = np.maximum(np.abs(local) - np.asarray(f.dims) / 2, 0.0)
            distance = np.linalg.norm(outside, axis=1)
        else:
            radial = np.maximum(np.hypot(local[:, 0], local[:, 1]) - f.dims[0], 0.0)
            distance = np.hypot(radial, np.maximum(np.abs(local[:, 2]) - f.dims[1] / 2, 0.0))
        nearest = np.minimum(nearest, distance)
    return nearest


def behind_fixtures(points: np.ndarray, origin: np.ndarray, fixtures, margin: float = 0.0,
                    through: float = 0.002) -> np.ndarray:
    """Whether each point (N, 3; m) lies behind a known box fixture as seen from ``origin`` (a
    camera): its ray from the origin enters the box more than ``margin`` (m, the point's own depth
    error) before reaching it and runs more than ``through`` (m) inside it. A camera cannot see
    through a solid fixture, so such a point is a wrong stereo match (a surface nearer than the
    matcher's range, say, where the ray grazes a board's edge). Cylinders (thin supports) are not
    tested."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    origin = np.asarray(origin, dtype=float)
    out = np.zeros(len(points), dtype=bool)
    for f in fixtures:
        if f.kind != "box" or not len(points):
            continue
        inverse = geo.invert(f.T_world_fixture)
        o = geo.apply(inverse, origin[None])[0]
        ray = geo.apply(inverse, points) - o  # from the camera to each point, in the box's frame
        half = np.asarray(f.dims) / 2
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-half - o) / ray, (half - o) / ray  # slab entries and exits, as fractions of the ray
        t1 = np.where(ray == 0.0, np.where(np.abs(o) <= half, -np.inf, np.inf), t1)
        t2 = np.where(ray == 0.0, np.inf, t2)  # a ray parallel to a slab: inside it throughout, or never
        enter = np.minimum(t1, t2).max(axis=1)
        leave = np.maximum(t1, t2).min(axis=1)
        length = np.linalg.norm(ray, axis=1)
        # the ray is inside the box over [enter, leave] (fractions of the way to the point)
        crossed = (np.minimum(leave, 1.0) - np.maximum(enter, 0.0)) * length
        out |= (enter < leave) & (enter < 1.0) & (leave > 0.0) & (crossed > through) & (
            enter * length < length - margin)
    return out


def build_map(points: np.ndarray, voxel: float = 0.02, fixtures: tuple[Fixture, ...] = (), min_points: int = 1,
              ) -> CollisionMap:
    """Voxelise ``points`` (N, 3; m) at ``voxel`` (m) and merge occupied voxels into boxes.

    Args:
        points: the cloud in the base frame.
        voxel: voxel edge length (m).
        fixtures: known fixtures to include as they are.
        min_points: distinct points needed to call a voxel occupied (1 keeps thin surfaces): points
            in one cell of a quarter of the voxel count once, so that the same stray reading seen
            again in the next frames of a view does not add up to a surface.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if voxel <= 0.0:
        raise ValueError("voxel size must be positive")
    if len(points) == 0:
        return CollisionMap((), tuple(fixtures), voxel)
    fine = np.unique(np.floor(points / (voxel / 4)).astype(np.int64), axis=0)
    keys = np.floor_divide(fine, 4)
    origin = keys.min(axis=0)
    cells, counts = np.unique(keys - origin, axis=0, return_counts=True)
    cells = cells[counts >= min_points]
    if len(cells) == 0:
        return CollisionMap((), tuple(fixtures), voxel)
    grid = np.zeros(cells.max(axis=0) + 1, dtype=bool)
    grid[tuple(cells.T)] = True
    boxes = []
    for lo, hi in _merge(grid):
        lo_m = (origin + np.asarray(lo)) * voxel
        hi_m = (origin + np.asarray(hi)) * voxel
        boxes.append(Box(tuple(float(v) for v in (lo_m + hi_m) / 2), tuple(float(v) for v in hi_m - lo_m)))
    return CollisionMap(tuple(boxes), tuple(fixtures), voxel)


def _merge(grid: np.ndarray) -> list[tuple[tuple[int, int, int], tuple[int, int, int]]]:
    """Greedy box cover of the True cells: (low corner, high corner exclusive) in cell units."""
    todo = grid.copy()
    nx, ny, nz = grid.shape
    boxes = []
    # The occupied cells in the sweep's order (z, then y, then x): a sparse grid is not walked whole.
    occupied = np.argwhere(grid)
    for x, y, z in occupied[np.lexsort((occupied[:, 0], occupied[:, 1], occupied[:, 2]))].tolist():
        if not todo[x, y, z]:
            continue
        x1 = x
        while x1 + 1 < nx and todo[x1 + 1, y, z]:
            x1 += 1
        y1 = y
        while y1 + 1 < ny and todo[x:x1 + 1, y1 + 1, z].all():
            y1 += 1
        z1 = z
        while z1 + 1 < nz and todo[x:x1 + 1, y:y1 + 1, z1 + 1].all():
            z1 += 1
        todo[x:x1 + 1, y:y1 + 1, z:z1 + 1] = False
        boxes.append(((x, y, z), (x1 + 1, y1 + 1, z1 + 1)))
    return boxes
