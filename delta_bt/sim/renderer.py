"""The simulated eye-in-hand stereo camera (SIMULATION): ray-cast RGB, depth and instance masks.

Rays are cast (trimesh with embree) from the left and right optical frames of the robot model
through every pixel of the rectified pinhole model in ``camera.yaml``. A pixel sees the first
surface its ray meets. Opaque surfaces are shaded by a head light (Lambert) in their colour,
modulated by a non-periodic procedural texture fixed to the world (value noise of four octaves,
4 to 32 mm; a periodic pattern would make stereo matches ambiguous, real surfaces are not
periodic). Transparent surfaces (glass) show what lies behind them: the ray continues, bent by
the surface normal (a thin-lens stand-in for refraction), and the background is seen tinted and
dimmed, with a specular highlight where the surface faces the camera, so stereo matching on glass
sees the background's texture, displaced. Glass also reflects a plain environment colour with
Schlick's Fresnel reflectance (n = 1.5: 4 % facing the camera, rising to 100 % at grazing
incidence), so its silhouettes show as bright rims, as a real camera sees them. A container's
liquid is a body filling its cavity to the level (:func:`delta_bt.world.liquids.liquid_mesh`, in
the container's frame: level while it stands upright), transparent like glass (n = 1.33) and
coloured by absorption: light that crosses :data:`LIQUID_REFERENCE_PATH` of it keeps the
liquid's colour (``config/liquids.yaml``) per channel (Beer-Lambert), so what is seen through a
filled glass takes the liquid's hue, as dyed water does.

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
from delta_bt.world.liquids import liquid_mesh, load_color_table
from delta_bt.world.robot_config import CameraConfig, Robot
from delta_bt.world.scene import Fixture, PlacedObject

_BACKGROUND = np.array([0.82, 0.84, 0.86])
#: Texture: value-noise octaves (lattice spacing, m, and weight) that modulate every opaque surface.
#: The spacings are not in integer ratios, so the sum repeats nowhere in a scene.
_TEXTURE_OCTAVES = ((0.0037, 0.45), (0.0071, 0.3), (0.0133, 0.15), (0.029, 0.1))
_TEXTURE_CONTRAST = 0.6  # the texture factor spans [1 - contrast, 1]
#: Random lattice values, indexed by the lattice point modulo 64 per axis (a fixed table: deterministic).
_LATTICE_BITS = 6
_LATTICE = np.random.default_rng(20240611).random(1 << (3 * _LATTICE_BITS)).astype(np.float32)
#: What glass reflects: a plain bright environment (RGB in [0, 1]).
_ENVIRONMENT = np.array([0.95, 0.95, 0.95])
_GLASS_R0 = 0.04  # Fresnel reflectance at normal incidence, ((n - 1) / (n + 1))**2 for n = 1.5
#: Absorption of glass (1/m): a 2 mm wall passed twice keeps 85 %, a grazing 20 mm chord through
#: the wall at a silhouette 45 %, so the silhouettes of glass show as darker rims.
_GLASS_ABSORPTION = 40.0
_LIQUID_R0 = 0.02  # ((n - 1) / (n + 1))**2 for water, n = 1.33
#: Light crossing this much liquid (m) keeps the liquid's colour per channel (Beer-Lambert): a 3 cm
#: glass of dyed water shows its colour, a thin film barely tints.
LIQUID_REFERENCE_PATH = 0.03
#: Transparent surfaces a ray passes at most (a filled glass behind another: 2 walls and 2 liquid
#: faces each, entering and leaving).
_MAX_SURFACES = 12


def texture(points: np.ndarray) -> np.ndarray:
    """Procedural surface texture at world points (N, 3) (m): a factor in [1 - contrast, 1].

    Value noise: per octave, random values on a cubic lattice blended trilinearly with smoothstep
    weights; the octaves are summed by weight. Fixed to the world, so both cameras see the same
    pattern, and not periodic, so a stereo match is unique.
    """
    mask, bits = (1 << _LATTICE_BITS) - 1, _LATTICE_BITS
    total = np.zeros(len(points), dtype=np.float32)
    points = points.astype(np.float32)
    for octave, (spacing, weight) in enumerate(_TEXTURE_OCTAVES):
        scaled = points * np.float32(1.0 / spacing) + np.float32(17.3 * octave)
        base = np.floor(scaled)
        f = scaled - base
        f *= f * (3.0 - 2.0 * f)
        cells = base.astype(np.int32) & mask
        x = (cells[:, 0] << (2 * bits), ((cells[:, 0] + 1) & mask) << (2 * bits))
        y = (cells[:, 1] << bits, ((cells[:, 1] + 1) & mask) << bits)
        z = (cells[:, 2], (cells[:, 2] + 1) & mask)
        fx, fy, fz = f[:, 0], f[:, 1], f[:, 2]
        planes = []
        for zi in z:
            rows = []
            for yi in y:
                a, b = _LATTICE[x[0] + yi + zi], _LATTICE[x[1] + yi + zi]
                rows.append(a + fx * (b - a))
            planes.append(rows[0] + fy * (rows[1] - rows[0]))
        total += np.float32(weight) * (planes[0] + fz * (planes[1] - planes[0]))
    return 1.0 - _TEXTURE_CONTRAST + _TEXTURE_CONTRAST * total.astype(float)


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
    liquid: np.ndarray  # per owner: whether it is a liquid body
    absorption: np.ndarray  # per owner: per-channel absorption coefficient (1/m), 0 for all but liquids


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
        self.colors = load_color_table()
        u, v = np.meshgrid(np.arange(width) + 0.0, np.arange(height) + 0.0)
        cam = self.camera
        rays = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u)], axis=-1)
        self._rays_cam = rays.reshape(-1, 3)
        self._ray_norms = np.linalg.norm(self._rays_cam, axis=1)

    def _meshes(self, fixtures: dict[str, Fixture], objects: dict[str, PlacedObject]) -> _SceneMeshes:
        parts, owners, colors, transparent, index, liquid, absorption = [], [], [], [], [], [], []

        def add(mesh, owner, color, clear, k, absorb=(0.0, 0.0, 0.0)):
            parts.append(mesh)
            owners.append(owner)
            colors.append(color)
            transparent.append(clear)
            index.append(k)
            liquid.append(any(absorb))
            absorption.append(absorb)

        names = list(objects)
        for name, obj in objects.items():
            mesh = obj.model.mesh.copy()
            mesh.apply_transform(obj.T_world_object)
            add(mesh, name, obj.model.spec.color[:3], obj.model.transparent, names.index(name))
            body = liquid_mesh(obj.model, obj.liquid.volume_ml)
            if body is not None:
                rgb = np.clip(self.colors.colors[obj.liquid.color(self.colors)], 1e-3, 1.0)
                add(trimesh.Trimesh(geo.apply(obj.T_world_object, body[0]), body[1], process=False),
                    f"{name}/liquid", (1.0, 1.0, 1.0), True, names.index(name),
                    tuple(-np.log(rgb) / LIQUID_REFERENCE_PATH))
        for f in fixtures.values():
            add(_fixture_mesh(f), f.name, f.color[:3], False, -1)
        face_owner = np.concatenate([np.full(len(p.faces), i) for i, p in enumerate(parts)])
        return _SceneMeshes(trimesh.util.concatenate(parts), face_owner, owners, np.array(colors),
                            np.array(transparent), np.array(index), np.array(liquid), np.array(absorption))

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
        opaque = hit & ~scene.transparent[np.maximum(owner, 0)]
        rgb[opaque] = (scene.colors[owner[opaque]] * (0.35 + 0.65 * shade[opaque, None])
                       * texture(first_pts[opaque])[:, None])
        glass = hit & scene.transparent[np.maximum(owner, 0)]
        background_depth = depth.copy()
        if glass.any():
            # Continue the rays past the glass, bent by the surface normal, ignoring transparent owners.
            bent = dirs[glass] + self.sensor.refraction * (normals[glass] - np.einsum(
                "ij,ij->i", normals[glass], dirs[glass])[:, None] * dirs[glass])
            bent /= np.linalg.norm(bent, axis=1)[:, None]
            behind_rgb, behind_depth = self._behind(scene, first_pts[glass] + 1e-4 * bent, bent, T_base_cam,
                                                    owner[glass])
            highlight = self.sensor.highlight * shade[glass] ** 8
            tint = np.asarray(scene.colors[owner[glass]])
            # Schlick's Fresnel term with the smooth (vertex-interpolated) normal: real glass has no facets.
            cos_incidence = np.abs(np.einsum("ij,ij->i", self._smooth_normals(scene.mesh, tri[glass], first_pts[glass]),
                                             dirs[glass]))
            r0 = np.where(scene.liquid[owner[glass]], _LIQUID_R0, _GLASS_R0)
            fresnel = (r0 + (1.0 - r0) * (1.0 - np.clip(cos_incidence, 0.0, 1.0)) ** 5)[:, None]
            seen = (1.0 - fresnel) * behind_rgb * self.sensor.glass_tint * tint + fresnel * _ENVIRONMENT
            rgb[glass] = np.clip(seen + highlight[:, None], 0.0, 1.0)
            background_depth[glass] = behind_depth
        shape = (cam.height, cam.width)
        instance = np.full(len(dirs), -1)
        instance[hit] = scene.object_index[owner[hit]]
        return Render((rgb.reshape(*shape, 3) * 255).astype(np.uint8), depth.reshape(shape),
                      instance.reshape(shape), glass.reshape(shape), background_depth.reshape(shape))

    def _behind(self, scene: _SceneMeshes, origins: np.ndarray, dirs: np.ndarray, T_base_cam: np.ndarray,
                entered: np.ndarray):
        """Colour and depth of what the rays from a transparent surface (of owner ``entered``) meet
        first that is not transparent, dimmed by absorption along their path inside glass and
        coloured by it inside liquids (Beer-Lambert)."""
        rgb = np.tile(_BACKGROUND, (len(dirs), 1))
        depth = np.full(len(dirs), np.nan)
        todo = np.arange(len(dirs))
        pts_origin = origins.copy()
        # the rays start just inside the surface they entered: a glass wall or a liquid's face
        in_glass = ~scene.liquid[entered]
        in_liquid = np.where(scene.liquid[entered], entered, -1)  # the liquid body a ray is in, -1: none
        path = np.zeros(len(dirs))  # m travelled inside glass
        optical = np.zeros((len(dirs), 3))  # per-channel optical depth of the liquids passed
        for _ in range(_MAX_SURFACES):
            if len(todo) == 0:
                break
            hit, tri, pts = self._cast(scene.mesh, pts_origin[todo], dirs[todo])
            owner = np.full(len(todo), -1)
            owner[hit] = scene.face_owner[tri[hit]]
            is_glass = hit & scene.transparent[np.maximum(owner, 0)]
            is_liquid = is_glass & scene.liquid[np.maximum(owner, 0)]
            solid = hit & ~is_glass
            step = np.linalg.norm(pts - pts_origin[todo], axis=1)
            inside = hit & in_glass[todo]
            path[todo[inside]] += step[inside]
            wet = hit & (in_liquid[todo] >= 0)
            optical[todo[wet]] += step[wet, None] * scene.absorption[in_liquid[todo[wet]]]
            walls = is_glass & ~is_liquid
            in_glass[todo[walls]] = ~in_glass[todo[walls]]
            leaving = is_liquid & (in_liquid[todo] == owner)
            in_liquid[todo[is_liquid]] = np.where(leaving[is_liquid], -1, owner[is_liquid])
            idx = todo[solid]
            normals = scene.mesh.face_normals[tri[solid]]
            shade = np.clip(np.abs(np.einsum("ij,ij->i", normals, dirs[idx])), 0.0, 1.0)
            rgb[idx] = scene.colors[owner[solid]] * ((0.35 + 0.65 * shade) * texture(pts[solid]))[:, None]
            depth[idx] = ((pts[solid] - T_base_cam[:3, 3]) @ T_base_cam[:3, :3])[:, 2]
            pts_origin[todo[is_glass]] = pts[is_glass] + 1e-4 * dirs[todo[is_glass]]
            todo = todo[is_glass]
        return rgb * np.exp(-_GLASS_ABSORPTION * path[:, None] - optical), depth

    @staticmethod
    def _smooth_normals(mesh: trimesh.Trimesh, tri: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Unit normals at ``points`` on triangles ``tri``, interpolated from the vertex normals."""
        bary = trimesh.triangles.points_to_barycentric(mesh.triangles[tri], points)
        normals = np.einsum("ij,ijk->ik", bary, mesh.vertex_normals[mesh.faces[tri]])
        return normals / np.maximum(np.linalg.norm(normals, axis=1), 1e-12)[:, None]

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
