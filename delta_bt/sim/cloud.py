"""Ground-truth point clouds of a simulated scene (SIMULATION ONLY).

Stands in for the camera-derived cloud until perception produces one: points sampled uniformly
on the surfaces of the objects (and optionally the fixtures), in the base frame.
"""

from __future__ import annotations

import numpy as np
import trimesh

from delta_bt import geometry as geo
from delta_bt.world.scene import PlacedObject


def object_cloud(objects: dict[str, PlacedObject], spacing: float = 0.005, seed: int = 0,
                 skip: tuple[str, ...] = ()) -> np.ndarray:
    """Points (N, 3; m) on the objects' surfaces, about one per ``spacing``^2, except ``skip``."""
    rng = np.random.default_rng(seed)
    clouds = []
    for name, obj in objects.items():
        if name in skip:
            continue
        mesh: trimesh.Trimesh = obj.model.mesh
        count = max(50, int(mesh.area / spacing**2))
        points, _ = trimesh.sample.sample_surface(mesh, count, seed=int(rng.integers(1 << 31)))
        clouds.append(geo.apply(obj.T_world_object, points))
    return np.vstack(clouds) if clouds else np.zeros((0, 3))
