"""Collision queries between the robot and its world with python-fcl (used by the simulator and
the motion planner).

Bodies: the robot's primitive link shapes (from the URDF), the scene's fixtures (boxes and
cylinders) and the objects (their meshes as BVH models). A held object travels with the tool.

Resting contact: an object standing on a support touches it exactly, which an exact contact
query cannot tell from a collision. Object collision meshes are therefore lifted by
``CONTACT_MARGIN`` (1 mm) in their own frame: resting objects never report contact with their
support, while anything pressing 1 mm or more into a surface does.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from delta_bt import geometry as geo
from delta_bt.types import Contact
from delta_bt.world.objects import ObjectModel
from delta_bt.world.robot_config import Robot
from delta_bt.world.robot_model import CollisionShape
from delta_bt.world.scene import Fixture

#: Lift (m) of object collision meshes above their base, see the module docstring.
CONTACT_MARGIN = 0.001


def _primitive(kind: str, dims: tuple[float, ...]) -> fcl.CollisionGeometry:
    if kind == "box":
        return fcl.Box(*dims)
    if kind == "cylinder":
        return fcl.Cylinder(dims[0], dims[1])
    return fcl.Sphere(dims[0])


def _transform(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(T[:3, :3], T[:3, 3])


@dataclass
class _Body:
    name: str
    obj: fcl.CollisionObject
    T_offset: np.ndarray  # shape pose in the body's frame (link frame, object frame)
    radius: float = 0.0  # bounding-sphere radius about the shape's origin (m)
    #: A box holding the shape, in the shape's frame: (centre, half extents), m.
    box: tuple[np.ndarray, np.ndarray] = (np.zeros(3), np.zeros(3))
    #: For a mesh, that box as a primitive: a distance to it is a cheap lower bound of the mesh's.
    proxy: fcl.CollisionObject | None = None

    def pose(self, T_world_shape: np.ndarray) -> None:
        """Place the shape (and its proxy box) at ``T_world_shape``."""
        self.obj.setTransform(_transform(T_world_shape))
        if self.proxy is not None:
            self.proxy.setTransform(_transform(T_world_shape @ geo.transform(t=self.box[0])))


def _distance(a: _Body, b: _Body, request: fcl.DistanceRequest) -> float:
    """The distance (m, 0 when touching) between two bodies; a mesh's proxy box first, the mesh itself
    only where the box touches."""
    if a.proxy is not None or b.proxy is not None:
        bound = fcl.distance(a.proxy or a.obj, b.proxy or b.obj, request, fcl.DistanceResult())
        if bound > 0.0:
            return float(bound)
    return max(0.0, float(fcl.distance(a.obj, b.obj, request, fcl.DistanceResult())))


def _half_extents(kind: str, dims: tuple[float, ...]) -> np.ndarray:
    if kind == "box":
        return np.asarray(dims, dtype=float) / 2
    if kind == "cylinder":
        return np.array([dims[0], dims[0], dims[1] / 2])
    return np.full(3, float(dims[0]))


def _bounding_radius(kind: str, dims: tuple[float, ...]) -> float:
    if kind == "box":
        return float(np.linalg.norm(dims) / 2)
    if kind == "cylinder":
        return float(np.hypot(dims[0], dims[1] / 2))
    return float(dims[0])


class CollisionWorld:
    """Contact queries between the robot (with any held object) and the rest of the world.

    Args:
        robot: the loaded robot.
        fixtures: the scene's fixtures.
        objects: object name -> its catalogue model.

    The base link never moves, so it is left out of the world query (it stands on its mount);
    held objects are still checked against it.
    """

    def __init__(self, robot: Robot, fixtures: dict[str, Fixture], objects: dict[str, ObjectModel]) -> None:
        self.robot = robot
        self._links = [self._link_body(s) for s in robot.model.shapes]
        self._static_links = {robot.model.root}
        self._geometries: list[fcl.CollisionGeometry] = []
        self._names: dict[int, str] = {}  # id of each world geometry -> body name, to read contacts
        self._fixtures = {name: self._world_body(name, _primitive(f.kind, f.dims), f.T_world_fixture,
                                                 box=(np.zeros(3), _half_extents(f.kind, f.dims)))
                          for name, f in fixtures.items()}
        lift = np.eye(4)
        lift[2, 3] = CONTACT_MARGIN
        self._objects = {name: self._world_body(name, self._bvh(m), lift, lift,
                                                float(np.linalg.norm(m.mesh.vertices, axis=1).max()),
                                                (m.mesh.bounds.mean(axis=0), np.ptp(m.mesh.bounds, axis=0) / 2))
                         for name, m in objects.items()}
        self._boxes: tuple | None = None  # the obstacles' boxes in the world, while nothing moves
        gripper_links = {robot.config.tool_frame, robot.config.flange_frame, "gripper_base_link",
                         *(robot.model.joint(j).child for j in robot.config.gripper.finger_joints)}
        self._gripper_links = gripper_links
        index = {}
        for i, body in enumerate(self._links):
            index.setdefault(body.name, []).append(i)
        pairs = [(i, j) for a, b in robot.config.collision_pairs for i in index.get(a, []) for j in index.get(b, [])]
        self._pair_a = np.array([i for i, _ in pairs], dtype=int)
        self._pair_b = np.array([j for _, j in pairs], dtype=int)
        self._radii = np.array([b.radius for b in self._links])
        self._link_pairs = [(self._links[a], self._links[b]) for a, b in zip(self._pair_a, self._pair_b)]
        self._moving_links = np.array([k for k, b in enumerate(self._links) if b.name not in self._static_links], int)
        # the links a held object is checked against (not the gripper's, which hold it)
        self._below_gripper = np.array([k for k, b in enumerate(self._links) if b.name not in self._gripper_links], int)
        self._centres = np.zeros((len(self._links), 3))
        self._held: str | None = None
        self._T_tool_held = np.eye(4)
        self._world = fcl.DynamicAABBTreeCollisionManager()
        self._world.registerObjects([b.obj for b in self._fixtures.values()] + [b.obj for b in self._objects.values()])
        self._world.setup()

    def _world_body(self, name: str, geometry: fcl.CollisionGeometry, T_world: np.ndarray,
                    T_offset: np.ndarray | None = None, radius: float = 0.0,
                    box: tuple[np.ndarray, np.ndarray] = (np.zeros(3), np.zeros(3))) -> _Body:
        self._names[id(geometry)] = name
        self._geometries.append(geometry)  # keep each geometry alive and its id unique
        body = _Body(name, fcl.CollisionObject(geometry), np.eye(4) if T_offset is None else T_offset, radius, box,
                     fcl.CollisionObject(fcl.Box(*(2 * box[1]))) if isinstance(geometry, fcl.BVHModel) else None)
        body.pose(T_world)
        return body

    @staticmethod
    def _bvh(model: ObjectModel) -> fcl.BVHModel:
        bvh = fcl.BVHModel()
        mesh = model.mesh
        bvh.beginModel(len(mesh.vertices), len(mesh.faces))
        bvh.addSubModel(mesh.vertices, mesh.faces)
        bvh.endModel()
        return bvh

    def _link_body(self, shape: CollisionShape) -> _Body:
        return _Body(shape.link, fcl.CollisionObject(_primitive(shape.kind, shape.dims)), shape.T_link_shape,
                     _bounding_radius(shape.kind, shape.dims))

    # -- world state ---------------------------------------------------------------------------
    def set_object_pose(self, name: str, T_world_object: np.ndarray) -> None:
        """Move object ``name`` (its canonical frame) to ``T_world_object``."""
        body = self._objects[name]
        body.pose(T_world_object @ body.T_offset)
        self._boxes = None
        if name != self._held:
            self._world.update(body.obj)

    def attach(self, name: str, T_tool_object: np.ndarray) -> None:
        """Carry object ``name`` with the tool frame; it leaves the static world."""
        self._held = name
        self._boxes = None
        self._T_tool_held = T_tool_object.copy()
        self._world.unregisterObject(self._objects[name].obj)
        self._world.update()

    def detach(self, T_world_object: np.ndarray) -> None:
        """Put the held object back into the world at ``T_world_object``."""
        if self._held is None:
            return
        name, self._held = self._held, None
        self._boxes = None
        self._world.registerObject(self._objects[name].obj)
        self.set_object_pose(name, T_world_object)
        self._world.update()

    # -- queries -------------------------------------------------------------------------------
    def robot_contacts(self, link_poses: dict[str, np.ndarray], first_only: bool = True) -> list[Contact]:
        """Contacts of the robot (links and held object) with the world and with itself.

        Args:
            link_poses: ``T_world_link`` of every link (from :meth:`Robot.link_poses`).
            first_only: stop at the first contact found.
        """
        contacts: list[Contact] = []
        moving = self._place(link_poses)
        request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
        data = fcl.CollisionData(request=request)  # building one costs more than a query: share it
        for body in moving:
            if not first_only:
                data = fcl.CollisionData(request=request)
            self._world.collide(body.obj, data, fcl.defaultCollisionCallback)
            if data.result.is_collision:
                c = data.result.contacts[0]
                # fcl orders the pair its own way; a held object's own geometry has a name too
                names = [self._names.get(id(c.o1)), self._names.get(id(c.o2))]
                other = next((n for n in names if n is not None and n != body.name), "?")
                contacts.append(Contact(body.name, other, tuple(float(v) for v in c.pos)))
                if first_only:
                    return contacts
        contacts.extend(self._self_contacts(first_only and not contacts))
        return contacts[:1] if first_only else contacts

    def _place(self, link_poses: dict[str, np.ndarray]) -> list[_Body]:
        """Pose every link shape (and the held object) at ``link_poses``; the bodies that move, in
        the order of :meth:`moving_bodies`."""
        moving = []
        for i, body in enumerate(self._links):
            T = link_poses[body.name] @ body.T_offset
            self._centres[i] = T[:3, 3]
            body.obj.setTransform(_transform(T))
            if body.name not in self._static_links:
                moving.append(body)
        if self._held is not None:
            held = self._objects[self._held]
            T_world_object = link_poses[self.robot.config.tool_frame] @ self._T_tool_held
            held.pose(T_world_object @ held.T_offset)
            moving.append(held)
        return moving

    def moving_bodies(self) -> list[tuple[str, np.ndarray, float]]:
        """(link, ``T_link_shape``, bounding radius in m) of each body that moves with the arm, in
        the order :meth:`clearances` reports them; a held object's link is the tool frame."""
        bodies = [(self._links[k].name, self._links[k].T_offset, self._links[k].radius) for k in self._moving_links]
        if self._held is not None:
            held = self._objects[self._held]
            bodies.append((self.robot.config.tool_frame, self._T_tool_held @ held.T_offset, held.radius))
        return bodies

    def self_pairs(self) -> list[tuple[int, int]]:
        """The pairs of bodies checked against each other, as indices into :meth:`moving_bodies`
        (-1: the static base), in the order :meth:`clearances` reports them."""
        moving = {int(k): i for i, k in enumerate(self._moving_links)}  # link shape -> moving body
        pairs = [(moving.get(int(a), -1), moving.get(int(b), -1)) for a, b in zip(self._pair_a, self._pair_b)]
        if self._held is not None:
            pairs += [(len(moving), moving.get(int(k), -1)) for k in self._below_gripper]
        return pairs

    def clearances(self, link_poses: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lower bounds (m) of the distances at ``link_poses``: of each moving body to the fixtures and
        objects, and between the bodies of each of :meth:`self_pairs` (0 where they touch); and
        each moving body's centre (the centre of its bounding sphere).

        The distances to the world are bounds from the bodies' bounding spheres and the obstacles'
        boxes (no query); :meth:`refine` makes one body's exact. Between the bodies, a pair whose
        bounding spheres are apart is bounded by the gap between the spheres, the rest are exact
        distances (fcl).
        """
        moving = self._place(link_poses)
        held = self._objects[self._held] if self._held is not None else None
        self._bounds, centres = self._sphere_bounds()
        self._moving, self._obstacles = moving, self._obstacle_boxes()[0]
        world = np.maximum(self._bounds.min(axis=1, initial=np.inf), 0.0)
        gap = np.linalg.norm(self._centres[self._pair_a] - self._centres[self._pair_b], axis=1)
        bound = gap - self._radii[self._pair_a] - self._radii[self._pair_b]
        pairs = self._link_pairs
        if held is not None:
            others = self._below_gripper
            bound = np.concatenate([bound, np.linalg.norm(self._centres[others] - centres[-1], axis=1)
                                    - held.radius - self._radii[others]])
            pairs = pairs + [(held, self._links[k]) for k in others]
        own = np.empty(len(pairs))
        request = fcl.DistanceRequest()
        for k, (a, b) in enumerate(pairs):
            own[k] = bound[k] if bound[k] > 0.0 else _distance(a, b, request)
        return world, own, centres

    def _sphere_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """At the poses of the last :meth:`_place`: lower bounds (m, negative where they overlap) of
        the distance of each moving body's bounding sphere to each obstacle's box (bodies x
        obstacles), and the spheres' centres."""
        centres = self._centres[self._moving_links]
        radii = self._radii[self._moving_links]
        if self._held is not None:
            held = self._objects[self._held]
            centres = np.vstack([centres, held.obj.getTranslation()])
            radii = np.append(radii, held.radius)
        _, box_centres, rotations, halves = self._obstacle_boxes()
        local = np.einsum("boj,oji->boi", centres[:, None] - box_centres[None], rotations)  # in each box's frame
        outside = np.maximum(np.abs(local) - halves[None], 0.0)
        return np.linalg.norm(outside, axis=2) - radii[:, None], centres

    def refine(self, body: int) -> float:
        """The exact distance (m, 0 when touching) of moving body ``body`` (an index into
        :meth:`moving_bodies`) to the world, at the poses of the last :meth:`clearances`: the
        obstacles are queried nearest bound first, until the next bound is past the nearest found."""
        bounds = self._bounds[body]
        request = fcl.DistanceRequest()
        nearest = np.inf
        for o in np.argsort(bounds):
            if bounds[o] >= nearest:
                break
            nearest = min(nearest, _distance(self._moving[body], self._obstacles[o], request))
            if nearest <= 0.0:
                return 0.0
        return float(nearest)

    def _obstacle_boxes(self) -> tuple[list[_Body], np.ndarray, np.ndarray, np.ndarray]:
        """The fixtures and the objects not held, with their boxes' centres, rotations and half
        extents in the world."""
        if self._boxes is None:
            bodies = list(self._fixtures.values()) + [b for n, b in self._objects.items() if n != self._held]
            rotations = np.array([b.obj.getRotation() for b in bodies]).reshape(-1, 3, 3)
            centres = np.array([b.obj.getTranslation() + b.obj.getRotation() @ b.box[0] for b in bodies]).reshape(-1, 3)
            self._boxes = (bodies, centres, rotations, np.array([b.box[1] for b in bodies]).reshape(-1, 3))
        return self._boxes

    def _self_contacts(self, first_only: bool) -> list[Contact]:
        found = []
        # Only pairs whose bounding spheres overlap can touch.
        gap = np.linalg.norm(self._centres[self._pair_a] - self._centres[self._pair_b], axis=1)
        near = np.nonzero(gap <= self._radii[self._pair_a] + self._radii[self._pair_b])[0]
        pairs = [(self._links[self._pair_a[k]], self._links[self._pair_b[k]]) for k in near]
        if self._held is not None:
            held = self._objects[self._held]
            centre = held.obj.getTranslation()
            pairs += [(held, self._links[k]) for k in self._below_gripper
                      if np.linalg.norm(self._centres[k] - centre) <= held.radius + self._radii[k]]
        for a, b in pairs:
            contact = self._collide(a, b)
            if contact is not None:
                found.append(contact)
                if first_only:
                    return found
        return found

    @staticmethod
    def _collide(a: _Body, b: _Body) -> Contact | None:
        request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
        result = fcl.CollisionResult()
        if fcl.collide(a.obj, b.obj, request, result) and result.contacts:
            return Contact(a.name, b.name, tuple(float(v) for v in result.contacts[0].pos))
        return None

    def object_contacts(self, name: str, T_world_object: np.ndarray) -> list[Contact]:
        """Contacts of object ``name`` placed at ``T_world_object`` with fixtures and other objects."""
        probe = self._objects[name]
        saved = probe.obj.getTransform()
        probe.obj.setTransform(_transform(T_world_object @ probe.T_offset))
        found = []
        for other in list(self._fixtures.values()) + [b for n, b in self._objects.items() if n != name]:
            contact = self._collide(probe, other)
            if contact is not None:
                found.append(contact)
        probe.obj.setTransform(saved)
        return found
