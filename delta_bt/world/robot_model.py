"""Kinematic tree of a robot read from its URDF: forward kinematics and primitive collision shapes.

This is delta-bt's own numpy kinematics, used by the simulator and as an independent check of
placo's model. Only what delta-bt's robot descriptions use is read: revolute, prismatic and
fixed joints, and box, cylinder and sphere collision geometry.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from delta_bt import geometry as geo
from delta_bt.errors import RobotModelError, UnknownNameError


@dataclass(frozen=True)
class Joint:
    """One URDF joint. ``T_parent_joint`` is the fixed origin; motion is about/along ``axis``."""

    name: str
    kind: str  # "revolute", "prismatic" or "fixed"
    parent: str
    child: str
    T_parent_joint: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float


@dataclass(frozen=True)
class CollisionShape:
    """A primitive collision shape of ``link``: kind "box" (size xyz, m), "cylinder" (radius, length
    along local z, m) or "sphere" (radius, m), placed at ``T_link_shape``."""

    link: str
    kind: str
    dims: tuple[float, ...]
    T_link_shape: np.ndarray


def _floats(text: str | None, count: int, where: str) -> np.ndarray:
    values = np.array([float(v) for v in (text or " ".join(["0"] * count)).split()])
    if values.shape != (count,):
        raise RobotModelError(f"{where}: expected {count} numbers, got '{text}'")
    return values


def _origin(element: ET.Element | None, where: str) -> np.ndarray:
    if element is None:
        return np.eye(4)
    xyz = _floats(element.get("xyz"), 3, where)
    rpy = _floats(element.get("rpy"), 3, where)
    return geo.transform(geo.rpy_to_matrix(*rpy), xyz)


class RobotModel:
    """A robot's kinematic tree with forward kinematics over named joints.

    Args:
        urdf_path: the URDF file.
    """

    def __init__(self, urdf_path: str | Path) -> None:
        self.urdf_path = Path(urdf_path)
        try:
            root = ET.parse(self.urdf_path).getroot()
        except FileNotFoundError:
            raise RobotModelError(f"{self.urdf_path}: URDF file not found") from None
        except ET.ParseError as exc:
            raise RobotModelError(f"{self.urdf_path}: invalid URDF XML: {exc}") from None
        self.links = [link.get("name") for link in root.findall("link")]
        self.joints: dict[str, Joint] = {}
        for j in root.findall("joint"):
            self.joints[j.get("name")] = self._parse_joint(j)
        self.shapes = [s for link in root.findall("link") for s in self._parse_shapes(link)]
        children = {j.child for j in self.joints.values()}
        roots = [name for name in self.links if name not in children]
        if len(roots) != 1:
            raise RobotModelError(f"{self.urdf_path}: expected one root link, found {roots}")
        self.root = roots[0]
        self._order = self._topological_joints()
        self.movable = [j.name for j in self._order if j.kind != "fixed"]

    def _parse_joint(self, j: ET.Element) -> Joint:
        name = j.get("name")
        where = f"{self.urdf_path}: joint '{name}'"
        kind = j.get("type")
        if kind == "continuous":
            raise RobotModelError(f"{where}: continuous joints need a finite planning range; "
                                  "declare them revolute with limits (e.g. +-2*pi)")
        if kind not in ("revolute", "prismatic", "fixed"):
            raise RobotModelError(f"{where}: joint type '{kind}' is not supported; use revolute, prismatic or fixed")
        limit = j.find("limit")
        lower = float(limit.get("lower", 0.0)) if limit is not None else 0.0
        upper = float(limit.get("upper", 0.0)) if limit is not None else 0.0
        velocity = float(limit.get("velocity", 0.0)) if limit is not None else 0.0
        axis_el = j.find("axis")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, where)
        return Joint(name, kind, j.find("parent").get("link"), j.find("child").get("link"),
                     _origin(j.find("origin"), where), axis / np.linalg.norm(axis), lower, upper, velocity)

    def _parse_shapes(self, link: ET.Element) -> list[CollisionShape]:
        shapes = []
        for c in link.findall("collision"):
            where = f"{self.urdf_path}: collision of link '{link.get('name')}'"
            g = c.find("geometry")
            shape = next(iter(g), None) if g is not None else None
            if shape is None:
                raise RobotModelError(f"{where}: missing geometry")
            if shape.tag == "box":
                dims = tuple(_floats(shape.get("size"), 3, where))
            elif shape.tag == "cylinder":
                dims = (float(shape.get("radius")), float(shape.get("length")))
            elif shape.tag == "sphere":
                dims = (float(shape.get("radius")),)
            else:
                raise RobotModelError(f"{where}: geometry '{shape.tag}' is not supported; use box, cylinder or sphere")
            shapes.append(CollisionShape(link.get("name"), shape.tag, dims, _origin(c.find("origin"), where)))
        return shapes

    def _topological_joints(self) -> list[Joint]:
        by_parent: dict[str, list[Joint]] = {}
        for joint in self.joints.values():
            by_parent.setdefault(joint.parent, []).append(joint)
        order, stack = [], [self.root]
        while stack:
            for joint in by_parent.get(stack.pop(), []):
                order.append(joint)
                stack.append(joint.child)
        return order

    def joint(self, name: str) -> Joint:
        """The joint called ``name``."""
        if name not in self.joints:
            raise UnknownNameError("joint", name, list(self.joints))
        return self.joints[name]

    def forward_kinematics(self, positions: dict[str, float]) -> dict[str, np.ndarray]:
        """Pose ``T_root_link`` of every link for the given joint positions (rad or m).

        Joints missing from ``positions`` are taken at 0.
        """
        poses = {self.root: np.eye(4)}
        for joint in self._order:
            T = poses[joint.parent] @ joint.T_parent_joint
            q = positions.get(joint.name, 0.0)
            if joint.kind == "revolute" and q != 0.0:
                T = T @ geo.transform(geo.axis_angle_to_matrix(joint.axis, q))
            elif joint.kind == "prismatic" and q != 0.0:
                T = T @ geo.transform(t=joint.axis * q)
            poses[joint.child] = T
        return poses

    def forward_kinematics_batch(self, positions: dict[str, np.ndarray], count: int) -> dict[str, np.ndarray]:
        """Like :meth:`forward_kinematics` for ``count`` configurations at once.

        Args:
            positions: joint name -> (count,) array of positions (rad or m); missing joints at 0.
            count: number of configurations.

        Returns:
            link name -> (count, 4, 4) array of ``T_root_link``.
        """
        poses = {self.root: np.broadcast_to(np.eye(4), (count, 4, 4))}
        for joint in self._order:
            T = poses[joint.parent] @ joint.T_parent_joint
            q = positions.get(joint.name)
            if q is not None and joint.kind == "revolute":
                K = geo.skew(joint.axis)
                s, c = np.sin(q)[:, None, None], np.cos(q)[:, None, None]
                motion = np.zeros((count, 4, 4))
                motion[:, :3, :3] = np.eye(3) + s * K + (1.0 - c) * (K @ K)
                motion[:, 3, 3] = 1.0
                T = T @ motion
            elif q is not None and joint.kind == "prismatic":
                T = T.copy()
                T[:, :3, 3] += (T[:, :3, :3] @ joint.axis) * np.asarray(q)[:, None]
            poses[joint.child] = T
        return poses

    def frame(self, positions: dict[str, float], link: str) -> np.ndarray:
        """Pose ``T_root_link`` of one link."""
        if link not in self.links:
            raise UnknownNameError("link", link, self.links)
        return self.forward_kinematics(positions)[link]
