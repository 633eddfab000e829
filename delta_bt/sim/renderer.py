"""The simulated eye-in-hand stereo camera (SIMULATION): ray-cast RGB, depth and instance masks.

Rays are cast (trimesh with embree) from the left and right optical frames of the robot model
through every pixel of the rectified pinhole model in ``camera.yaml``. A pixel sees the first
surface its ray meets. Opaque surfaces are shaded by a head light (Lambert) in their colour.
Transparent surfaces (glass) show what lies behind them: the ray continues, bent by the surface
normal (a thin-lens stand-in for refraction), and the background is seen tinted and dimmed, with
a specular highlight where the surface faces the camera, so stereo matching on glass sees the
background's texture, displaced.

Sensor depth model of a commodity stereo camera (the ZED's), documented and seeded:

* On opaque surfaces the depth is the true surface depth plus Gaussian noise of standard
  deviation ``sigma_at_1m * z**2`` (stereo depth error grows with z^2 for a fixed disparity error).
* On transparent surfaces the sensor reads the background behind the glass (the texture it
  matches is the background's), with the same noise, or nothing (NaN) with probability
  ``transparent_dropout`` (specular glare and low texture break the match).
* Beyond the camera's depth range, and where no surface is hit, the reading is missing (NaN).

``true_depth`` and ``instance`` (object name index, -1 for fixtures and background) are the
renderer's ground truth: SIMULATION ONLY, for oracle segmentation and for measuring errors.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from delta_bt import geometry as geo
from delta_bt.world.interfaces import CameraInterface, StereoFrame
from delta_bt.world.robot_config import CameraConfig, Robot
from delta_bt.world.scene import Fixture, PlacedObject

_BACKGROUND = np.array([0.82, 0.84, 0.86])
#: Texture: a fine checker modulates every opaque surface so that stereo matching has features.
_CHECKER = 0.01  # m


@dataclass(frozen=True)
class SensorModel:
    """Depth sensor behaviour (see the module docstring)."""

    sigma_at_1m: float = 0.01
    transparent_dropout: float = 0.3
    refraction: float = 0.08  # ray bend per unit of the normal's sideways component
    glass_tint: float = 0.85
    highlight: float = 0.6


@dataclass(frozen=True, eq=False)
class Render:
    """One camera's ground-truth render: RGB (uint8 HxWx3), true depth (m, NaN where nothing),
    instance index per pixel (-1: none) and whether the first surface is transparent."""

    rgb: np.ndarray
    true_depth: np.ndarray
    instance: np.ndarray
    transparent: np.ndarray
    background_depth: np.ndarray


def _fixture_mesh(f: Fixture) -> trimesh.Trimesh:
    if f.kind == "box":
        mesh = trimesh.creation.box(f.dims)
    else:
        mesh = trimesh.creation.cylinder(radius=f.dims[0], height=f.dims[1], sections=32)
    mesh.apply_transform(f.T_world_fixture)
    return mesh


@dataclass
class _SceneMeshes:
    mesh: trimesh.Trimesh
    face_owner: np.ndarray  # per face: index into owners
    owners: list[str]
    colors: np.ndarray  # per owner RGB
    transparent: np.ndarray  # per owner
    object_index: np.ndarray  # per owner: index into object names, -1 for fixtures


class StereoRenderer:
    """Renders the scene from the robot's stereo camera.

    Args:
        robot: the robot (its camera frames and intrinsics).
        width, height: image size (px); intrinsics are scaled from ``camera.yaml``.
        sensor: the depth sensor model.
    """

    def __init__(self, robot: Robot, width: int = 640, height: int = 360, sensor: SensorModel = SensorModel()):
        self.robot = robot
        self.camera: CameraConfig = robot.camera.scaled(width, height)
        self.sensor = sensor
        u, v = np.meshgrid(np.arange(width) + 0.0, np.arange(height) + 0.0)
        cam = self.camera
        rays = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u)], axis=-1)
        self._rays_cam = rays.reshape(-1, 3)
        self._ray_norms = np.linalg.norm(self._rays_cam, axis=1)

    def _meshes(self, fixtures: dict[str, Fixture], objects: dict[str, PlacedObject]) -> _SceneMeshes:
        parts, owners, colors, transparent, index = [], [], [], [], []
        names = list(objects)
        for name, obj in objects.items():
            mesh = obj.model.mesh.copy()
            mesh.apply_transform(obj.T_world_object)
            parts.append(mesh)
            owners.append(name)
            colors.append(obj.model.spec.color[:3])
            transparent.append(obj.model.transparent)
            index.append(names.index(name))
        for f in fixtures.values():
            parts.append(_fixture_mesh(f))
            owners.append(f.name)
            colors.append(f.color[:3])
            transparent.append(False)
            index.append(-1)
        face_owner = np.concatenate([np.full(len(p.faces), i) for i, p in enumerate(parts)])
        return _SceneMeshes(trimesh.util.concatenate(parts), face_owner, owners, np.array(colors),
                            np.array(transparent), np.array(index))

    def render(self, T_base_cam: np.ndarray, fixtures: dict[str, Fixture], objects: dict[str, PlacedObject],
               scene: _SceneMeshes | None = None) -> Render:
        """Ground-truth render from the optical frame ``T_base_cam``."""
        scene = scene if scene is not None else self._meshes(fixtures, objects)
        cam = self.camera
        origins = np.broadcast_to(T_base_cam[:3, 3], (len(self._rays_cam), 3))
        dirs = (self._rays_cam / self._ray_norms[:, None]) @ T_base_cam[:3, :3].T
        hit, tri, first_pts = self._cast(scene.mesh, origins, dirs)
        owner = np.full(len(dirs), -1)
        owner[hit] = scene.face_owner[tri[hit]]
        depth = np.full(len(dirs), np.nan)
        local = (first_pts[hit] - T_base_cam[:3, 3]) @ T_base_cam[:3, :3]
        depth[hit] = local[:, 2]
        normals = np.zeros((len(dirs), 3))
        normals[hit] = scene.mesh.face_normals[tri[hit]]
        shade = np.clip(np.abs(np.einsum("ij,ij->i", normals, dirs)), 0.0, 1.0)
        rgb = np.tile(_BACKGROUND, (len(dirs), 1))
        checker = ((np.floor(first_pts / _CHECKER).sum(axis=1) % 2) * 0.15 + 0.85)[:, None]
        opaque = hit & ~scene.transparent[np.maximum(owner, 0)]
        rgb[opaque] = scene.colors[owner[opaque]] * (0.35 + 0.65 * shade[opaque, None]) * checker[opaque]
        glass = hit & scene.transparent[np.maximum(owner, 0)]
        background_depth = depth.copy()
        if glass.any():
            # Continue the rays past the glass, bent by the surface normal, ignoring transparent owners.
            bent = dirs[glass] + self.sensor.refraction * (normals[glass] - np.einsum(
                "ij,ij->i", normals[glass], dirs[glass])[:, None] * dirs[glass])
            bent /= np.linalg.norm(bent, axis=1)[:, None]
            behind_rgb, behind_depth = self._behind(scene, first_pts[glass] + 1e-4 * bent, bent, T_base_cam)
            highlight = self.sensor.highlight * shade[glass] ** 8
            tint = np.asarray(scene.colors[owner[glass]])
            rgb[glass] = np.clip(behind_rgb * self.sensor.glass_tint * tint + highlight[:, None], 0.0, 1.0)
            background_depth[glass] = behind_depth
        shape = (cam.height, cam.width)
        instance = np.full(len(dirs), -1)
        instance[hit] = scene.object_index[owner[hit]]
        return Render((rgb.reshape(*shape, 3) * 255).astype(np.uint8), depth.reshape(shape),
                      instance.reshape(shape), glass.reshape(shape), background_depth.reshape(shape))

    def _behind(self, scene: _SceneMeshes, origins: np.ndarray, dirs: np.ndarray, T_base_cam: np.ndarray):
        rgb = np.tile(_BACKGROUND, (len(dirs), 1))
        depth = np.full(len(dirs), np.nan)
        todo = np.arange(len(dirs))
        pts_origin = origins.copy()
        for _ in range(4):  # pass through up to four glass surfaces
            if len(todo) == 0:
                break
            hit, tri, pts = self._cast(scene.mesh, pts_origin[todo], dirs[todo])
            owner = np.full(len(todo), -1)
            owner[hit] = scene.face_owner[tri[hit]]
            is_glass = hit & scene.transparent[np.maximum(owner, 0)]
            solid = hit & ~is_glass
            idx = todo[solid]
            normals = scene.mesh.face_normals[tri[solid]]
            shade = np.clip(np.abs(np.einsum("ij,ij->i", normals, dirs[idx])), 0.0, 1.0)
            checker = (np.floor(pts[solid] / _CHECKER).sum(axis=1) % 2) * 0.15 + 0.85
            rgb[idx] = scene.colors[owner[solid]] * (0.35 + 0.65 * shade)[:, None] * checker[:, None]
            depth[idx] = ((pts[solid] - T_base_cam[:3, 3]) @ T_base_cam[:3, :3])[:, 2]
            pts_origin[todo[is_glass]] = pts[is_glass] + 1e-4 * dirs[todo[is_glass]]
            todo = todo[is_glass]
        return rgb, depth

    @staticmethod
    def _cast(mesh: trimesh.Trimesh, origins: np.ndarray, dirs: np.ndarray):
        """(hit mask, triangle index or -1, first hit point) per ray."""
        n = len(origins)
        hit, tri, pts = np.zeros(n, dtype=bool), np.full(n, -1), np.zeros((n, 3))
        if n == 0:
            return hit, tri, pts
        locs, rays, tris = mesh.ray.intersects_location(np.ascontiguousarray(origins), np.ascontiguousarray(dirs),
                                                        multiple_hits=False)
        hit[rays], tri[rays], pts[rays] = True, tris, locs
        return hit, tri, pts

    def sensor_depth(self, render: Render, rng: np.random.Generator) -> np.ndarray:
        """The raw depth a commodity stereo sensor reports for ``render`` (m, NaN where missing)."""
        depth = np.where(render.transparent, render.background_depth, render.true_depth)
        drop = render.transparent & (rng.random(depth.shape) < self.sensor.transparent_dropout)
        noisy = depth + rng.normal(0.0, 1.0, depth.shape) * self.sensor.sigma_at_1m * depth**2
        noisy[drop] = np.nan
        noisy[(noisy < self.camera.min_depth) | (noisy > self.camera.max_depth)] = np.nan
        return noisy


@dataclass
class SimCamera(CameraInterface):
    """The simulator's camera: captures the stereo pair at the simulated arm's configuration.

    Args:
        sim: the kinematic simulator (``delta_bt.sim.simulator.KinematicSimulator``).
        renderer: the renderer (default 640 x 360).
        seed: seed of the sensor noise.
    """

    sim: object
    renderer: StereoRenderer | None = None
    seed: int = 0
    last_left: Render | None = field(default=None, init=False)
    last_raw_depth: np.ndarray | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        self.renderer = self.renderer if self.renderer is not None else StereoRenderer(self.sim.robot)
        self._rng = np.random.default_rng(self.seed)
        self._captures = 0

    def capture(self) -> StereoFrame:
        """Render both cameras; keeps the left ground truth and raw sensor depth for inspection."""
        robot = self.sim.robot
        poses = robot.link_poses(self.sim.joint_positions(), self.sim.gripper_width())
        T_left, T_right = poses[robot.camera.left_frame], poses[robot.camera.right_frame]
        meshes = self.renderer._meshes(self.sim.scene.fixtures, self.sim.objects)
        left = self.renderer.render(T_left, self.sim.scene.fixtures, self.sim.objects, meshes)
        right = self.renderer.render(T_right, self.sim.scene.fixtures, self.sim.objects, meshes)
        self.last_left = left
        self.last_raw_depth = self.renderer.sensor_depth(left, self._rng)
        self._captures += 1
        return StereoFrame(left.rgb, right.rgb, T_left, self.renderer.camera.K, self.renderer.camera.baseline,
                           float(self.sim.state.time), self.last_raw_depth)


def pixel_ray(camera: CameraConfig, u: float, v: float) -> np.ndarray:
    """Unit direction (camera frame) of pixel (u, v)."""
    d = np.array([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0])
    return d / np.linalg.norm(d)


def project(camera: CameraConfig, T_base_cam: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Pixel coordinates (N, 2) of base-frame points."""
    local = geo.apply(geo.invert(T_base_cam), points)
    return np.column_stack([camera.fx * local[:, 0] / local[:, 2] + camera.cx,
                            camera.fy * local[:, 1] / local[:, 2] + camera.cy])
