"""The 3D scene in meshcat: fixtures, the robot at its configuration, objects at their estimated
poses and, in a live simulated run, their true ones (the viewer's own view of the simulator, never
in the run's log), collision boxes, demonstrated and retargeted waypoints as frames, the planned
tool path and the perceived cloud.

Input is the ``scene`` section of snapshots (:mod:`delta_bt.bt.snapshot`), merged into a
:class:`SceneState`; a :class:`ScenePublisher` thread draws the newest state at a bounded rate,
so that meshcat's request-reply round trips never run on the executive's tick.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from delta_bt import geometry as geo
from delta_bt.bt.snapshot import GEOMETRY_LAYERS
from delta_bt.viz.meshcat_import import geometry as g
from delta_bt.viz.meshcat_process import MeshcatClient
from delta_bt.world.liquids import liquid_mesh

#: Most scene redraws per second.
DRAW_RATE = 30.0
#: Fixtures are drawn at most this opaque, so that the objects behind shelf boards and the fingers'
#: contacts with dividers stay visible (meshcat's Scene panel hides them: scene > fixtures).
FIXTURE_OPACITY = 0.35
#: The camera's direction from the workspace's centre (the orbit target), in meshcat's camera
#: frame (y up), and its distance in workspace radii.
VIEW_DIRECTION = np.array([1.5, 0.9, 0.5])
VIEW_RADII = 2.4
#: meshcat cylinders run along y; ours along z.
_Y_TO_Z = geo.transform(geo.rot_x(np.pi / 2))
_BOX_CORNERS = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
_BOX_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                       [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def _hex(rgba) -> int:
    r, gr, b = (round(255 * float(c)) for c in rgba[:3])
    return (r << 16) | (gr << 8) | b


def _matrix(pose: dict) -> np.ndarray:
    return geo.transform(geo.quat_to_matrix(np.asarray(pose["quat_wxyz"])), np.asarray(pose["position"]))


def _shape_geometry(shape):
    """meshcat geometry of a robot collision shape (box, cylinder or sphere)."""
    if shape.kind == "box":
        return g.Box(list(shape.dims))
    if shape.kind == "cylinder":
        return g.Cylinder(shape.dims[1], shape.dims[0])
    return g.Sphere(shape.dims[0])


def _shape_transform(shape) -> np.ndarray:
    """The shape's pose in its link's frame, as meshcat draws it (its cylinders run along y)."""
    return shape.T_link_shape @ (_Y_TO_Z if shape.kind == "cylinder" else np.eye(4))


def camera_view(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(orbit target, camera position relative to it in meshcat's y-up camera frame), both in m,
    that frame the workspace spanned by ``points`` (N, 3; base frame): the target at the centre of
    their bounds, the camera :data:`VIEW_RADII` half-diagonals away (at least 0.3 m) along
    :data:`VIEW_DIRECTION`."""
    lo, hi = np.min(points, axis=0), np.max(points, axis=0)
    radius = max(0.3, float(np.linalg.norm(hi - lo)) / 2)
    return (lo + hi) / 2, VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION) * radius * VIEW_RADII


class SceneState:
    """The scene as last reported: the per-tick part replaced by each snapshot, each geometry
    layer kept with the key (tick or log index) of the snapshot that last carried it."""

    def __init__(self) -> None:
        self.current: dict = {}
        self.layers: dict[str, tuple[object, object]] = {}

    def merge(self, scene: dict, key: object) -> None:
        """Take a snapshot's ``scene`` section."""
        self.current = {k: v for k, v in scene.items() if k != "geometry"}
        for layer, value in scene.get("geometry", {}).items():
            self.layers[layer] = (key, value)

    def copy(self) -> SceneState:
        state = SceneState()
        state.current, state.layers = self.current, dict(self.layers)
        return state


class SceneDrawer:
    """Draws a scene and robot into meshcat through ``vis`` (a ``meshcat.Visualizer``)."""

    def __init__(self, vis, scene, robot) -> None:
        self.vis, self.scene, self.robot = vis, scene, robot
        self._drawn: dict[str, object] = {}  # what is on screen: transforms and layer keys

    def draw_static(self) -> None:
        """Fixtures, object meshes (true and estimated), the robot's link shapes, the camera."""
        vis = self.vis
        vis.delete()
        for name, f in self.scene.fixtures.items():
            path = vis["scene/fixtures"][name.replace("/", ".")]
            material = g.MeshLambertMaterial(color=_hex(f.color), opacity=min(float(f.color[3]), FIXTURE_OPACITY),
                                             transparent=True)
            if f.kind == "box":
                path.set_object(g.Box(list(f.dims)), material)
                path.set_transform(f.T_world_fixture)
            else:
                path.set_object(g.Cylinder(f.dims[1], f.dims[0]), material)
                path.set_transform(f.T_world_fixture @ _Y_TO_Z)
        for name, obj in self.scene.objects.items():
            mesh = g.TriangularMeshGeometry(obj.model.mesh.vertices, obj.model.mesh.faces)
            spec = obj.model.spec
            clear = spec.material == "transparent"
            vis["scene/objects"][name].set_object(mesh, g.MeshPhongMaterial(
                color=_hex(spec.color), transparent=clear, opacity=0.35 if clear else 1.0))
            vis["scene/objects"][name].set_transform(obj.T_world_object)
            estimated = vis["perception/estimated"][name]
            estimated.set_object(mesh, g.MeshBasicMaterial(color=0xFF8800, wireframe=True))
            estimated.set_property("visible", False)
        for i, shape in enumerate(self.robot.model.shapes):
            path = vis["robot"][shape.link][f"shape{i}"]
            path.set_object(_shape_geometry(shape), g.MeshLambertMaterial(color=0x9FA8B5))
            path.set_transform(_shape_transform(shape))
        points = [np.zeros(3)] + [f.T_world_fixture[:3, 3] for f in self.scene.fixtures.values()] + [
            o.T_world_object[:3, 3] for o in self.scene.objects.values()]
        target, position = camera_view(np.asarray(points))
        vis["/Cameras/default"].set_transform(geo.transform(geo.rot_z(-0.6), target))
        vis["/Cameras/default/rotated/<object>"].set_property("position", position.tolist())
        self._drawn = {}

    def update(self, state: SceneState) -> None:
        """Bring the drawing to ``state``, sending only what changed since the last update."""
        current = state.current
        if "q" in current:
            key = (tuple(current["q"]), current.get("gripper_width", 0.0))
            if self._drawn.get("robot") != key:
                poses = self.robot.link_poses(np.asarray(current["q"]), current.get("gripper_width", 0.0))
                for link in {s.link for s in self.robot.model.shapes}:
                    self.vis["robot"][link].set_transform(poses[link])
                self._drawn["robot"] = key
        for group, prefix in (("truth", "scene/objects"), ("estimated", "perception/estimated")):
            shown = current.get(group, {})
            for name in self.scene.objects:
                pose = shown.get(name)
                key = None if pose is None else (tuple(pose["position"]), tuple(pose["quat_wxyz"]))
                if self._drawn.get((group, name), "unset") == key:
                    continue
                if pose is not None:
                    self.vis[prefix][name].set_transform(_matrix(pose))
                if group == "estimated":
                    self.vis[prefix][name].set_property("visible", pose is not None)
                self._drawn[(group, name)] = key
        for name, pose in current.get("truth", {}).items():
            liquid = pose.get("liquid")
            key = None if liquid is None else (liquid["ml"], liquid["color"])
            if name in self.scene.objects and self._drawn.get(("liquid", name)) != key:
                self._draw_liquid(name, liquid)
                self._drawn[("liquid", name)] = key
        for layer in GEOMETRY_LAYERS:
            key, value = state.layers.get(layer, (None, None))
            if self._drawn.get(layer, "unset") != key:
                getattr(self, f"_draw_{layer}")(value)
                self._drawn[layer] = key

    def _draw_liquid(self, name: str, liquid: dict | None) -> None:
        """The liquid ``name`` holds (``{"ml", "color", "rgb"}``), drawn in the object's frame."""
        path = self.vis["scene/objects"][name]["liquid"]
        body = None if liquid is None else liquid_mesh(self.scene.objects[name].model, liquid["ml"])
        if body is None:
            path.delete()
            return
        path.set_object(g.TriangularMeshGeometry(*body),
                        g.MeshLambertMaterial(color=_hex(liquid["rgb"]), transparent=True, opacity=0.8))

    def _draw_contact(self, contact) -> None:
        """The contact that failed the last motion (``{"point", "bodies", "q"}``): a red ball at the
        point and the arm, ghosted red, at the configuration where it touched."""
        path = self.vis["plan/contact"]
        if not contact:
            path.delete()
            return
        path["point"].set_object(g.Sphere(0.012), g.MeshLambertMaterial(color=0xFF2020))
        path["point"].set_transform(geo.transform(t=contact["point"]))
        if contact.get("q") is None:
            return
        poses = self.robot.link_poses(np.asarray(contact["q"]), contact.get("width", 0.0))
        ghost = g.MeshLambertMaterial(color=0xFF6060, transparent=True, opacity=0.3)
        for i, shape in enumerate(self.robot.model.shapes):
            link = path["arm"][f"shape{i}"]
            link.set_object(_shape_geometry(shape), ghost)
            link.set_transform(poses[shape.link] @ _shape_transform(shape))

    def _draw_collision_boxes(self, boxes) -> None:
        path = self.vis["plan/collision_boxes"]
        if not boxes:
            path.delete()
            return
        vertices = np.vstack([np.asarray(b["center"]) + _BOX_CORNERS * np.asarray(b["size"]) for b in boxes])
        faces = np.vstack([_BOX_FACES + 8 * i for i in range(len(boxes))])
        path.set_object(g.TriangularMeshGeometry(vertices, faces),
                        g.MeshLambertMaterial(color=0x3366FF, transparent=True, opacity=0.35))

    def _draw_waypoints(self, waypoints) -> None:
        for kind, scale, line_colour in (("demonstrated", 0.03, 0xB070FF), ("retargeted", 0.045, 0x20C060)):
            frames = None if waypoints is None else waypoints.get(kind)
            path = self.vis["plan"][kind]
            if not frames:
                path.delete()
                continue
            T = np.stack([_matrix(p) for p in frames])
            origins = T[:, :3, 3]
            ends = origins[:, None, :] + scale * np.transpose(T[:, :3, :3], (0, 2, 1))  # (N, axis, xyz)
            segments = np.stack([np.repeat(origins[:, None, :], 3, axis=1), ends], axis=2).reshape(-1, 3)
            colours = np.tile(np.repeat(np.eye(3), 2, axis=0), (len(T), 1))
            path["frames"].set_object(g.LineSegments(
                g.PointsGeometry(segments.T.astype(np.float32), colours.T.astype(np.float32)),
                g.LineBasicMaterial(vertexColors=True)))
            path["line"].set_object(g.Line(g.PointsGeometry(origins.T.astype(np.float32)),
                                           g.LineBasicMaterial(color=line_colour)))

    def _draw_path(self, points) -> None:
        path = self.vis["plan/path"]
        if not points:
            path.delete()
            return
        path.set_object(g.Line(g.PointsGeometry(np.asarray(points, dtype=np.float32).T),
                               g.LineBasicMaterial(color=0xFFCC00)))

    def _draw_cloud(self, points) -> None:
        path = self.vis["perception/cloud"]
        if not points:
            path.delete()
            return
        P = np.asarray(points, dtype=np.float32)
        height = (P[:, 2] - P[:, 2].min()) / max(float(np.ptp(P[:, 2])), 1e-6)
        colours = np.stack([0.2 + 0.8 * height, 0.8 - 0.5 * height, 1.0 - 0.8 * height], axis=1)
        path.set_object(g.PointCloud(P.T, colours.T.astype(np.float32), size=0.006))


class ScenePublisher:
    """Draws the newest submitted :class:`SceneState` into meshcat from its own thread, at most
    :data:`DRAW_RATE` times a second; :meth:`submit` never waits for meshcat."""

    def __init__(self, zmq_url: str) -> None:
        self.zmq_url = zmq_url
        self.error = ""
        self._cond = threading.Condition()
        self._scene = None  # (scene, robot) once known
        self._pending: SceneState | None = None
        self._submitted = self._drawn = self._draws = 0
        self._stopping = False
        self._thread = threading.Thread(target=self._loop, name="viewer-meshcat", daemon=True)
        self._thread.start()

    def set_scene(self, scene, robot) -> None:
        """The scene and robot to draw (once, before the first state)."""
        with self._cond:
            self._scene = (scene, robot)
            self._cond.notify_all()

    def submit(self, state: SceneState) -> None:
        """Make ``state`` the next to draw (replacing one not drawn yet)."""
        with self._cond:
            self._pending = state
            self._submitted += 1
            self._cond.notify_all()

    def flush(self, timeout: float) -> bool:
        """Wait until the last submitted state is drawn; False if ``timeout`` (s) passed first."""
        with self._cond:
            return self._cond.wait_for(lambda: self._drawn >= self._submitted or self.error, timeout) and \
                not self.error

    @property
    def draws(self) -> int:
        """How many states were drawn."""
        return self._draws

    def close(self) -> None:
        with self._cond:
            self._stopping = True
            self._cond.notify_all()
        self._thread.join(5.0)

    def _loop(self) -> None:
        client = MeshcatClient(self.zmq_url)
        try:
            with self._cond:
                self._cond.wait_for(lambda: self._stopping or self._scene is not None)
                if self._stopping:
                    return
            drawer = SceneDrawer(client.visualizer(), *self._scene)
            drawer.draw_static()
            while True:
                with self._cond:
                    self._cond.wait_for(lambda: self._stopping or self._pending is not None)
                    if self._stopping:
                        return
                    state, number = self._pending, self._submitted
                    self._pending = None
                started = time.monotonic()
                drawer.update(state)
                self._draws += 1
                with self._cond:
                    self._drawn = max(self._drawn, number)
                    self._cond.notify_all()
                time.sleep(max(0.0, 1.0 / DRAW_RATE - (time.monotonic() - started)))
        except Exception as exc:  # the 3D view must not take the run down with it
            with self._cond:
                self.error = f"{type(exc).__name__}: {exc}"
                self._cond.notify_all()
        finally:
            client.close()
