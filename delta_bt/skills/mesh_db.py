"""The mesh database: the object meshes pose estimation and trajectories refer to.

Every mesh is canonical: metric scale, its up axis along +z, its footprint's principal axes along
x and y, centred on the footprint with its base at z = 0
(:func:`delta_bt.skills.mesh_index.canonicalise`): the object frame
that the trajectories and the hand-frame convention of the demonstrations assume. The catalogue's
generated objects are canonical by construction; meshes a user adds are canonicalised and indexed
by :mod:`delta_bt.skills.mesh_index` (``delta-bt mesh add``).

What the robot's pose estimator gets is :func:`load_mesh_database`: by default simulated image-to-3D
reconstructions of the catalogue objects (:func:`reconstruct`: scale error, smoothing, decimation,
every number in :class:`ReconstructionParams`), never the simulator's exact instance meshes.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace
from functools import cached_property
from itertools import pairwise

import numpy as np
import trimesh

from delta_bt.errors import UnknownNameError
from delta_bt.world.objects import HandleSpec, ObjectModel, ObjectSpec, load_catalogue

# --- Reconstructions -----------------------------------------------------------------------------
# The robot never sees the simulator's exact instance meshes: the database holds what an
# image-to-3D method (InstantMesh, Hunyuan3D) would give for each catalogue object. This is a
# simulation of that method's errors, applied to the catalogue's revolved profile, not a
# reconstruction from images.


@dataclass(frozen=True)
class ReconstructionParams:
    """The simulated image-to-3D errors. Lengths in metres."""

    # Image-to-3D output has no metric scale; it is rescaled from one view (mask extent and stereo
    # depth): a 1 px mask edge error each side of a ~70 mm object 0.5 m away (~90 px wide at
    # fx = 640 px) is ~2 %, plus ~1 % depth error on glass. Fraction, drawn uniformly in +-bound.
    max_scale_error: float = 0.03
    # Volumetric extraction (a grid of a few hundred cells across the object: ~1 mm cells) and
    # the generator's prior round sharp corners over a couple of cells. m, diffusion length.
    smoothing_length_m: float = 0.002
    # Arc-length spacing the profile is resampled at before smoothing, well below the smoothing
    # length so the smoothing acts on the shape rather than on the sample spacing. m.
    resample_step_m: float = 0.0005
    # Laplacian step per iteration (0 to 0.5): 0.5 is the largest that keeps the explicit
    # scheme free of oscillation. Dimensionless.
    smoothing_weight: float = 0.5
    # Reconstructed meshes are decimated to a face budget: profile points whose removal moves the
    # profile by less than this are dropped (Douglas-Peucker). m.
    decimation_tolerance_m: float = 0.0003
    # Facets around the axis, against the exact models' 48: chord error 1 - cos(pi / 32) = 0.5 %
    # of the radius (0.17 mm on a 35 mm radius), the decimated mesh's coarser tessellation. Count.
    revolve_sections: int = 32

    @property
    def smoothing_iterations(self) -> int:
        """Laplacian iterations giving ``smoothing_length_m`` (sigma): each step of weight w on
        samples h apart spreads a point over a variance of w h^2, so sigma^2 = n w h^2."""
        if self.smoothing_length_m <= 0.0:
            return 0
        return max(1, round(self.smoothing_length_m ** 2 / (self.smoothing_weight * self.resample_step_m ** 2)))


RECONSTRUCTION = ReconstructionParams()
MESH_SOURCES = ("reconstructed", "exact")


def reconstruction_seed(name: str) -> int:
    """The seed of ``name``'s reconstruction: CRC-32 of the name, the same on every machine."""
    return zlib.crc32(name.encode("utf-8"))


def scale_factor(seed: int, params: ReconstructionParams = RECONSTRUCTION) -> float:
    """The reconstruction's uniform scale (dimensionless), in ``1 +- max_scale_error``."""
    u = np.random.default_rng(seed).uniform(-1.0, 1.0)
    return 1.0 + params.max_scale_error * float(u)


def _resample(pts: np.ndarray, step: float) -> np.ndarray:
    # Keeps every original vertex; a flat segment's samples keep its exact z (a + t * 0 == a).
    # Spacing at most ``step`` (1e-9 absorbs rounding: 0.096 m / 0.001 m is 96, not 97).
    out = [pts[0]]
    for a, b in pairwise(pts):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step - 1e-9)))
        out += [a + (b - a) * (k / n) for k in range(1, n)] + [b]
    return np.array(out)


def smooth_profile(profile: np.ndarray, params: ReconstructionParams = RECONSTRUCTION) -> np.ndarray:
    """Laplacian smoothing of an (r, z) profile (m) that rounds corners over ``smoothing_length_m``.

    The profile is resampled every ``resample_step_m`` and each point moves ``smoothing_weight``
    of the way to its neighbours' mean, ``smoothing_iterations`` times. The end on the cavity
    floor takes its mirror image across the axis as second neighbour (the revolved surface is
    smooth there). Held: both ends on the axis (r = 0), the base (points at z = 0 keep z = 0)
    and the rim (points at the top keep the height), so height and base are unchanged; radii
    may move along them. Each step is a convex combination, so 0 <= z <= height and r >= 0
    hold. A zero ``smoothing_length_m`` returns the profile as it is, not resampled.
    """
    if params.smoothing_iterations == 0:
        return np.array(profile, dtype=float)
    pts = _resample(np.asarray(profile, dtype=float), params.resample_step_m)
    height = pts[:, 1].max()
    base, top = pts[:, 1] == 0.0, pts[:, 1] == height
    w = params.smoothing_weight
    for _ in range(params.smoothing_iterations):
        mean = np.empty_like(pts)
        mean[1:-1] = (pts[:-2] + pts[2:]) / 2.0
        mean[0] = pts[0]
        mean[-1] = (0.0, pts[-2, 1])  # mean of the neighbour and its mirror image
        pts = pts + w * (mean - pts)
        pts[base, 1] = 0.0
        pts[top, 1] = height
        pts[[0, -1], 0] = 0.0
    return pts


def decimate_profile(profile: np.ndarray, tolerance: float, keep: tuple[int, ...] = ()) -> np.ndarray:
    """Douglas-Peucker: drop points whose removal moves the polyline by at most ``tolerance`` (m).

    Both ends and the indices in ``keep`` always stay.
    """
    pts = np.asarray(profile, dtype=float)
    kept = np.zeros(len(pts), dtype=bool)
    anchors = sorted({0, len(pts) - 1, *keep})
    kept[anchors] = True
    stack = list(pairwise(anchors))
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = pts[i], pts[j]
        ab = b - a
        t = np.clip((pts[i + 1:j] - a) @ ab / max(float(ab @ ab), 1e-30), 0.0, 1.0)
        dist = np.linalg.norm(pts[i + 1:j] - (a + t[:, None] * ab), axis=1)
        k = int(np.argmax(dist))
        if dist[k] > tolerance:
            kept[i + 1 + k] = True
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return pts[kept]


def scale_spec(spec: ObjectSpec, scale: float) -> ObjectSpec:
    """``spec`` with its profile, grasp band and handle scaled uniformly by ``scale``."""
    handle = spec.handle
    if handle is not None:
        handle = HandleSpec(handle.radius * scale, handle.tube_radius * scale, handle.height * scale)
    profile = tuple((float(r) * scale, float(z) * scale) for r, z in spec.profile)
    band = (spec.grasp_band[0] * scale, spec.grasp_band[1] * scale)
    return replace(spec, profile=profile, grasp_band=band, handle=handle)


def reconstruct(spec: ObjectSpec, seed: int, params: ReconstructionParams = RECONSTRUCTION) -> ObjectSpec:
    """A simulated image-to-3D reconstruction of ``spec`` (pure: same inputs, same result).

    The profile is smoothed (:func:`smooth_profile`), decimated (:func:`decimate_profile`,
    keeping the base's outer end and the rim's two ends so height and base stay exact) and the
    whole object, handle and grasp band included, scaled by :func:`scale_factor` of ``seed``.
    """
    pts = smooth_profile(np.array(spec.profile, dtype=float), params)
    base = np.flatnonzero(pts[:, 1] == 0.0)
    top = np.flatnonzero(pts[:, 1] == pts[:, 1].max())
    pts = decimate_profile(pts, params.decimation_tolerance_m, keep=(int(base[-1]), int(top[0]), int(top[-1])))
    smoothed = replace(spec, profile=tuple((float(r), float(z)) for r, z in pts))
    return scale_spec(smoothed, scale_factor(seed, params))


class ReconstructedModel(ObjectModel):
    """An :class:`ObjectModel` of a reconstruction, its mesh revolved with ``sections`` facets."""

    def __init__(self, name: str, spec: ObjectSpec, sections: int) -> None:
        super().__init__(name, spec)
        self.sections = sections

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """Watertight mesh in the canonical frame (m), ``sections`` facets around the axis."""
        body = trimesh.creation.revolve(np.array(self.spec.profile, dtype=float), sections=self.sections)
        if body.volume < 0:
            body.invert()
        if self.spec.handle is not None:
            body = trimesh.util.concatenate([body, self._handle_mesh(self.spec.handle)])
        return body


def padded(model: ObjectModel, margin: float) -> ObjectModel:
    """``model`` grown by ``margin`` (m) outwards and upwards (its profile's radii, where not on the
    axis, and its height; its base stays): a safety margin to check motions with."""
    height = model.height
    profile = tuple((float(r) + margin if r > 0 else 0.0, float(z) * (height + margin) / height)
                    for r, z in model.spec.profile)
    spec = replace(model.spec, profile=profile)
    if isinstance(model, ReconstructedModel):
        return ReconstructedModel(model.name, spec, model.sections)
    return ObjectModel(model.name, spec)


def reconstruct_model(name: str, spec: ObjectSpec, params: ReconstructionParams = RECONSTRUCTION) -> ObjectModel:
    """The database's reconstruction of catalogue object ``name``, seeded by its name."""
    return ReconstructedModel(name, reconstruct(spec, reconstruction_seed(name), params), params.revolve_sections)


def load_mesh_database(source: str = "reconstructed") -> dict[str, ObjectModel]:
    """The mesh database the robot's pose estimator uses, by name.

    Args:
        source: ``"reconstructed"`` (default): one simulated reconstruction per catalogue object
            (:func:`reconstruct_model`), the same on every run and machine, nothing written.
            ``"exact"``: the catalogue's own models, the simulator's truth, for debugging and
            benchmarks only.

    Meshes added with :func:`delta_bt.skills.mesh_index.add_mesh` are not in this dict: an :class:`ObjectModel` is built
    from a revolved profile (``world/objects.py``), not from an arbitrary mesh, so their derived
    geometry (rim, capacity, grasp band) is unknown. :func:`delta_bt.skills.mesh_index.list_meshes`
    lists them.

    Raises:
        UnknownNameError: ``source`` is not one of :data:`MESH_SOURCES`.
    """
    if source not in MESH_SOURCES:
        raise UnknownNameError("mesh source", source, MESH_SOURCES)
    catalogue = load_catalogue()
    if source == "exact":
        return catalogue
    return {name: reconstruct_model(name, model.spec) for name, model in catalogue.items()}


def describe(models: dict[str, ObjectModel]) -> dict[str, list[str]]:
    """Mesh name -> descriptive words (category, material, description words), the ``meshes``
    argument of :func:`delta_bt.planning.mesh_select.select_mesh`."""
    return {name: [m.spec.category, m.spec.material, *m.spec.description.replace(",", " ").split()]
            for name, m in models.items()}
