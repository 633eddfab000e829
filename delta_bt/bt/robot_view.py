"""What the robot sees and keeps of its views, and where it looks from: a mixin of
:class:`delta_bt.bt.robot_skills.RobotSkills` (the views' geometry is :mod:`delta_bt.bt.views`).

Each view's point cloud joins the robot's memory less what it knows: the known fixtures' points
(within the stereo depth's error at their range), its own gripper's and the held object's,
including the scene pixels the held object hides from the right camera
(:mod:`delta_bt.perception.own_view`). The collision map is the known fixtures, each located
object as its hull and voxels of the rest.
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.bt.belief import believed_poses
from delta_bt.bt.views import (
    NEAR_MARGIN,
    VIEW_AIM,
    VIEW_AIM_HOLDING,
    backed_off,
    tool_camera,
    view_pose,
)
from delta_bt.perception.cloud import depth_to_points, veil_pixels
from delta_bt.perception.own_view import hull_mask, own_split
from delta_bt.perception.segmentation import surface_tolerance
from delta_bt.world.collision_map import (
    behind_fixtures,
    build_map,
    fixture_distance,
    inside_cylinder,
    near_object,
    seen_through,
)
from delta_bt.world.objects import ObjectModel
from delta_bt.world.scene import Fixture

#: Points within this distance (m) of the tool or the wrist are the robot's own gripper.
SELF_RADIUS = 0.09
#: Cloud points within this distance (m) of a known fixture belong to it (3 sigma of the depth noise).
FIXTURE_TOLERANCE = 0.012
#: The stereo depth's disparity error (px, 1 sigma) the map allows for: a learned stereo network's
#: is about half a pixel (config/perception.yaml); at 0.5 m that is 3 mm of depth, at 1 m 13 mm.
DISPARITY_SIGMA_PX = 0.5
#: The collision map's voxel (m).
MAP_VOXEL = 0.02
#: The cloud's points this near (m) the held object, where it is now, are left out of the map:
#: nothing solid is where the object is (points there are its own spread or a neighbour's edge
#: bleed), and a voxel holding them, up to a voxel beyond them, would block its every move.
HELD_CLEAR = 1.5 * MAP_VOXEL
#: A map voxel (2 cm) needs points in this many of its 5 mm cells: a surface seen face-on fills a
#: dozen of a face's 16 at 0.5 m (points 3 mm apart), ten at 1 m; a stray reading seen again in the
#: next frames of a view fills one, or two where its repeats straddle a cell's edge (a stray of
#: three pixels seen from one view in the chemical lab, seed 9300, filled 4).
MIN_VOXEL_POINTS = 6
#: How much farther (m) a transparent object's points spread from it: the learned-stereo stand-in's
#: median error on glass is about 15 mm, and its errors lie along the view (towards the background).
GLASS_SPREAD = 0.025
#: How far (m) in front of a glass object, along the rays that see it, its points may be: the
#: stand-in's errors on glass come in patches, one pixel in a hundred 56-58 mm too near and one in
#: a thousand 69-74 mm (percentiles over the chemical lab's glass in two views, seeds 2000 and
#: 2003); such a patch stands in the map as a phantom that the wrist camera meets when the gripper
#: lifts or sets down the object.
GLASS_NEAR = 0.075
#: How far (m) beyond a glass object, along the rays that pass through it, its points may be:
#: where the network's depth through glass lies between the glass and what is behind it (a rim
#: against the table it looks down on, above all). Of the stray points above the table beyond a
#: glass in the chemical lab (seeds 2000 and 2003, two views of each object), 90 % lie within
#: 7.5 cm of where the ray leaves the glass and 93 % within this (at variation 0, six of them
#: 10-15 cm beyond a beaker's rim, 3 cm above the table, blocked the place of the cup behind it).
#: The price: an unknown object up to this far behind a glass, seen only through it, is not in the
#: map until it is seen past it.
GLASS_FAR = 0.15


#: An object just let go stands in the map this much (m) wider until it is seen again: where it
#: stands is where the hand meant to leave it, off by its pose in the hand (a glass's up to a
#: centimetre, its outline-based estimate before the grasp).
RELEASED_MARGIN = 0.01


class RobotView:
    """The views' memory, the collision map and the camera's views (see the module docstring); mixed
    into ``RobotSkills`` (its environment, models, memory, camera, depth estimator, tool pose and
    moves)."""

    def _map(self, without: str | None = None):
        """The collision map: the known fixtures, each object the robot has located or glimpsed
        (:meth:`_located`) as its hull (cylinders stacked up its axis, each as wide as the object
        over its band: :meth:`ObjectModel.stacked_hull`; where 2 cm voxels would close the gaps
        between bottles, and a glass's depth leaves holes) and voxels of the other points seen.
        ``without`` (a grasp's target, a pour's container) is left out altogether: the planners
        check it as its mesh."""
        fixtures = list(self.env.fixtures.values())
        # the cloud holds no fixture's points (:meth:`_add_view`): those are in the map exactly
        cloud = self.memory.cloud if self.collision_checking else np.zeros((0, 3))
        keep = np.ones(len(cloud), bool)
        if self.memory.held is not None and len(cloud):  # where it is now, nothing else is: free space
            keep &= ~self._by_held(cloud, HELD_CLEAR)
        for name, T in self._located().items() if self.collision_checking else ():
            model = self.models[name]
            apart = name in (without, self.memory.held)  # not an obstacle here
            keep &= ~self._own_points(cloud, self.memory.eyes, T, model, apart)
            if not apart:
                grow = RELEASED_MARGIN if name in self.memory.unseen_since_release else 0.0
                fixtures += [Fixture(f"object/{name}" + (f"/{k}" if k else ""), "cylinder", (r + grow, z1 - z0),
                                     T @ geo.transform(t=[0.0, 0.0, (z0 + z1) / 2]), (0.6, 0.6, 0.9, 0.5), False)
                             for k, (z0, z1, r) in enumerate(model.stacked_hull())]
        self.last_map = build_map(cloud[keep], MAP_VOXEL, tuple(fixtures), min_points=MIN_VOXEL_POINTS)
        return self.last_map

    def _located(self) -> dict[str, np.ndarray]:
        """Where the robot believes each object it has seen stands (:func:`believed_poses`)."""
        return believed_poses(self.memory.poses, self.memory.glimpses,
                              {name: model.footprint_radius for name, model in self.models.items()})

    def _not_self(self, cloud: np.ndarray) -> np.ndarray:
        """The view's points without the robot's own gripper and the object it holds (the wrist
        camera sees both)."""
        T_tool = self._tool_pose()
        keep = np.linalg.norm(cloud - T_tool[:3, 3], axis=1) > SELF_RADIUS
        keep &= np.linalg.norm(cloud - (T_tool @ [0.0, 0.0, -0.1, 1.0])[:3], axis=1) > SELF_RADIUS
        if self.memory.held is not None:
            glass = self.models[self.memory.held].transparent
            keep &= ~self._by_held(cloud, 0.02 + (GLASS_SPREAD if glass else 0.0))  # glass: its points spread
        return cloud[keep]

    def _by_held(self, cloud: np.ndarray, margin: float) -> np.ndarray:
        """Which of ``cloud``'s points lie within ``margin`` (m) of the held object's hull where it is now."""
        model = self.models[self.memory.held]
        return near_object(cloud, self._tool_pose() @ self.memory.T_tool_held, model.footprint_radius, model.height,
                           margin)

    def _add_view(self, cloud: np.ndarray) -> None:
        """Add a view's points to the map's cloud: not the robot's own, nor beyond the camera's range,
        nor on a known fixture within three standard deviations of the stereo depth's error at the
        point's distance (it grows with the square of the distance: :data:`DISPARITY_SIGMA_PX`), nor
        behind a known fixture as the camera sees it (a wrong match: the camera cannot see through it)."""
        cam = self.robot.camera
        eye = self._eye()
        rng = np.linalg.norm(cloud - eye, axis=1)
        tolerance = surface_tolerance(rng, cam.fx, cam.baseline, FIXTURE_TOLERANCE, 3 * DISPARITY_SIGMA_PX)
        fixtures = tuple(self.env.fixtures.values())
        keep = (rng <= cam.max_depth) & (fixture_distance(cloud, fixtures) > tolerance)
        keep[keep] &= ~behind_fixtures(cloud[keep], eye, fixtures, tolerance[keep])
        seen = self._not_self(cloud[keep])
        self.memory.cloud = np.vstack([self.memory.cloud, seen])
        self.memory.eyes = np.vstack([self.memory.eyes, np.tile(eye, (len(seen), 1))])

    def _look(self):
        frame = self.camera.capture()
        depth = self.depth.estimate(frame)
        own = self._own_pixels(frame, depth)
        if own is not None:
            depth = np.where(own, np.nan, depth)
        depth = np.where(veil_pixels(depth), np.nan, depth)  # no veil between surfaces at depth steps
        self._add_view(depth_to_points(depth, frame.K, frame.T_base_left, stride=2))

    def _own_points(self, cloud: np.ndarray, eyes: np.ndarray, T: np.ndarray, model: ObjectModel,
                    apart: bool) -> np.ndarray:
        """Which of ``cloud``'s points (seen from ``eyes``) are the object ``model`` at ``T``'s own: within
        :meth:`_own_radius` of its axis, and for glass also along the rays that saw it, up to
        :data:`GLASS_NEAR` in front of it or :data:`GLASS_FAR` beyond it
        (:func:`delta_bt.world.collision_map.seen_through`)."""
        heights = (T[2, 3] - 0.01, T[2, 3] + model.height + 0.02)
        own = inside_cylinder(cloud, T[:2, 3], self._own_radius(model, apart), heights)
        if model.transparent and len(cloud):
            own |= seen_through(cloud, eyes, T[:2, 3], model.footprint_radius, heights, GLASS_NEAR, GLASS_FAR)
        return own

    def _forget(self, T: np.ndarray, model: ObjectModel) -> None:
        """Drop the points of the object ``model`` that stood at ``T`` (it has left its place)."""
        keep = ~self._own_points(self.memory.cloud, self.memory.eyes, T, model, True)
        self.memory.cloud, self.memory.eyes = self.memory.cloud[keep], self.memory.eyes[keep]

    @staticmethod
    def _own_radius(model: ObjectModel, apart: bool) -> float:
        """How far (m) from a located object's axis the cloud's points are its own: its footprint and
        the depth's noise (3 sigma), more for one about to be handled, and more again for glass, whose
        points a learned stereo network spreads towards what it sees through it."""
        return model.footprint_radius + (0.015 if apart else FIXTURE_TOLERANCE) + (
            GLASS_SPREAD if model.transparent else 0.0)

    def _own_split(self, frame, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(the pixels of ``frame`` that show the held object: its model projected from the grasp, 10
        px wider, 20 px for glass, whose rims and reflections show past its outline so near the
        camera; those whose stereo match, by ``depth``, lands on it in the right image:
        :func:`delta_bt.perception.own_view.own_split`); None when nothing is held."""
        if self.memory.held is None:
            return None
        model = self.models[self.memory.held]
        T = self._tool_pose() @ self.memory.T_tool_held
        vertices = geo.apply(geo.invert(frame.T_base_left) @ T, np.asarray(model.mesh.vertices))
        return own_split(vertices, depth, frame.K, frame.baseline, 20 if model.transparent else 10)

    def _own_pixels(self, frame, depth: np.ndarray) -> np.ndarray | None:
        """Both of :meth:`_own_split`'s pixels: none of them has a depth of the scene; None."""
        split = self._own_split(frame, depth)
        return None if split is None else split[0] | split[1]

    def _known_pixels(self, frame, known: dict[str, np.ndarray]) -> np.ndarray | None:
        """The pixels of ``frame`` where the objects the robot has located (name -> pose) stand, their
        models projected (3 px wider); None when there are none."""
        masks = []
        for other, T in known.items():
            vertices = geo.apply(geo.invert(frame.T_base_left) @ T, np.asarray(self.models[other].mesh.vertices))
            if (vertices[:, 2] > 0.05).all():
                masks.append(hull_mask(vertices, frame.K, frame.left.shape[:2], grow_px=3))
        return np.logical_or.reduce(masks) if masks else None

    def _view_pose(self, location: str) -> np.ndarray:
        aim = VIEW_AIM if self.memory.held is None else VIEW_AIM_HOLDING
        return view_pose(self.robot, self.env.locations[location], aim)

    def _view(self, location: str, see: np.ndarray | None = None, back: float = 0.0) -> tuple[bool, str]:
        """Bring the camera back to its view of ``location`` if manipulation moved it away
        (eye in hand: the planner's ``facing`` holds, the camera's pose may not). The view may be
        moved ``back`` (m) along the camera's axis (it sees more of the location), and one that must
        show the points ``see`` (base frame) backs off until they lie beyond the stereo depth's
        nearest range (:func:`backed_off`, :data:`NEAR_MARGIN`); where the arm cannot get there,
        the plain view."""
        T = self._view_pose(location)
        T_cam = tool_camera(self.robot)
        T_back = geo.transform(t=-back * (T @ T_cam)[:3, 2]) @ T
        if see is not None:
            cam = self.robot.camera
            nearest = max(cam.min_depth, self.depth.nearest(cam.fx, cam.baseline)) + NEAR_MARGIN
            T_back = backed_off(T_back, T_cam, see, nearest)
        if not np.allclose(T_back, T):
            ok, _ = self._move_to(T_back, f"view {location}")
            if ok:
                return True, ""
        d, a = geo.pose_distance(self._tool_pose(), T)
        if d < 0.02 and a < np.radians(5.0):
            return True, ""
        return self._move_to(T, f"view {location}")
