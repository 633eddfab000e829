"""Meshes a user adds to the database: canonicalised and indexed in the user data folder.

Every mesh is canonical: metric scale, its up axis along +z, its footprint's principal axes along
x and y, centred on the footprint with its base at z = 0 (:func:`canonicalise`), the object frame
that the trajectories and the hand-frame convention of the demonstrations assume.
``delta-bt mesh add FILE --name N`` canonicalises a mesh from an OBJ/STL/PLY/GLB file (trimesh)
and records it in the user data folder's ``meshes/index.yaml`` (:func:`delta_bt.user_data.mesh_dir`,
never the installed package) with its category and material.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import yaml

from delta_bt import config
from delta_bt.errors import ConfigError
from delta_bt.files import write_text_atomic
from delta_bt.user_data import mesh_dir
from delta_bt.world.objects import load_catalogue


@dataclass(frozen=True)
class MeshEntry:
    """One database mesh: name, category, material, and where it comes from."""

    name: str
    category: str
    material: str
    source: str


def canonicalise(mesh: trimesh.Trimesh, scale: float = 1.0, up: str = "z") -> trimesh.Trimesh:
    """Metric scale (``scale`` times the file's units), the ``up`` axis of the file turned to +z,
    the footprint's principal axes along x and y, centred on the footprint, base at z = 0."""
    mesh = mesh.copy()
    mesh.apply_scale(scale)
    turn = {"z": np.eye(4), "y": trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]),
            "x": trimesh.transformations.rotation_matrix(-np.pi / 2, [0, 1, 0])}
    if up not in turn:
        raise ConfigError(f"up axis must be x, y or z, got '{up}'")
    mesh.apply_transform(turn[up])
    xy = mesh.vertices[:, :2] - mesh.vertices[:, :2].mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov(xy.T))
    major = vectors[:, -1]
    angle = -np.arctan2(major[1], major[0])
    mesh.apply_transform(trimesh.transformations.rotation_matrix(angle, [0, 0, 1]))
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return mesh


def load_index(directory: Path | None = None) -> dict[str, MeshEntry]:
    """Added meshes (``index.yaml`` of ``directory``, default the user's :func:`delta_bt.user_data.mesh_dir`)."""
    path = (directory or mesh_dir()) / "index.yaml"
    if not path.is_file():
        return {}
    doc = config.read_yaml(path)
    raw = doc.data or {}
    if not isinstance(raw, dict):
        raise ConfigError("expected a mapping of mesh names", source=str(path))
    return {name: config.build(MeshEntry, doc, (name,), value={"name": name, **value}) for name, value in raw.items()}


def add_mesh(file: str | Path, name: str, category: str, material: str = "opaque", scale: float = 1.0,
             up: str = "z", directory: Path | None = None) -> Path:
    """Canonicalise the mesh in ``file`` and add it to the database as ``name`` (in ``directory``,
    default the user's :func:`delta_bt.user_data.mesh_dir`)."""
    directory = directory or mesh_dir()
    if material not in ("opaque", "transparent"):
        raise ConfigError(f"material must be opaque or transparent, got '{material}'")
    if name in load_catalogue() or name in load_index(directory):
        raise ConfigError(f"a mesh called '{name}' is already in the database")
    try:
        mesh = trimesh.load(str(file), force="mesh")
    except (ValueError, OSError) as exc:
        raise ConfigError(f"cannot read the mesh: {exc}", source=str(file)) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ConfigError("the file holds no triangle mesh", source=str(file))
    directory.mkdir(parents=True, exist_ok=True)
    out = directory / f"{name}.ply"
    canonicalise(mesh, scale, up).export(str(out))
    index = {n: {"category": e.category, "material": e.material, "source": e.source}
             for n, e in load_index(directory).items()}
    index[name] = {"category": category, "material": material, "source": str(file)}
    write_text_atomic(directory / "index.yaml", yaml.safe_dump(index, sort_keys=True))
    return out


def list_meshes(directory: Path | None = None) -> list[MeshEntry]:
    """The catalogue's objects and the added meshes."""
    out = [MeshEntry(n, m.spec.category, m.spec.material, "catalogue") for n, m in load_catalogue().items()]
    return out + list(load_index(directory).values())
