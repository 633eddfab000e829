"""The simulator's physical rules: when a grasp holds, when a placement is stable, how liquid pours.

Each rule is a pure function of geometry; the tolerances and their reasoning are in
``config/sim.yaml`` (loaded into :class:`SimConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.world.robot_config import GripperConfig
from delta_bt.world.scene import Fixture, PlacedObject

_SAMPLE_STEP = 0.001  # m, spacing of the axis samples the grasp rule uses


@dataclass(frozen=True)
class GraspTolerances:
    """See ``config/sim.yaml``: grasp."""

    max_axis_tilt_deg: float
    min_contact_length: float
    min_width: float


@dataclass(frozen=True)
class PlaceTolerances:
    """See ``config/sim.yaml``: place."""

    max_release_height: float
    max_tilt_deg: float
    support_margin: float
    floor_z: float


@dataclass(frozen=True)
class PourModel:
    """See ``config/sim.yaml``: pour."""

    max_flow_ml_s: float
    full_flow_extra_deg: float
    stream_radius: float
    max_receiver_tilt_deg: float


@dataclass(frozen=True)
class ExecutionLimits:
    """See ``config/sim.yaml``: execution."""

    max_step_rad: float
    velocity_tolerance: float
    start_tolerance: float
    gripper_step: float


@dataclass(frozen=True)
class SimConfig:
    """All simulator tolerances (``config/sim.yaml``)."""

    grasp: GraspTolerances
    place: PlaceTolerances
    pour: PourModel
    execution: ExecutionLimits


def load_sim_config(path: str | Path | None = None) -> SimConfig:
    """Read the simulator tolerances (default ``config/sim.yaml``)."""
    return config.load(SimConfig, Path(path) if path is not None else config.CONFIG_ROOT / "sim.yaml")


# -- grasp ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class GraspCheck:
    """Result of the grasp rule for one object.

    ``between`` says whether the fingers close on the object at all; ``width`` (m) is where they
    stop on it; ``holds`` whether the grasp holds; ``reason`` explains a grasp that does not.
    """

    between: bool
    holds: bool
    width: float
    reason: str
    T_tool_object: np.ndarray


def check_grasp(T_world_tool: np.ndarray, open_width: float, obj: PlacedObject, gripper: GripperConfig,
                tol: GraspTolerances) -> GraspCheck:
    """Whether closing the gripper at ``T_world_tool`` with fingers ``open_width`` (m) apart holds ``obj``.

    The fingers close along the tool's y axis; their pads span ``gripper.pad_width`` along tool x
    and ``gripper.pad_z_range`` along tool z. The object's axis must be perpendicular to the
    closing axis within ``max_axis_tilt_deg``; the part of the body inside the pad rectangle must
    fit between the open fingers; the fingers stop on its widest part there, which must lie in
    the object's grasp band over at least ``min_contact_length``.
    """
    T_tool_object = geo.invert(T_world_tool) @ obj.T_world_object
    model = obj.model
    heights = np.arange(0.0, model.height + _SAMPLE_STEP / 2, _SAMPLE_STEP)
    axis_points = geo.apply(T_tool_object, np.column_stack([np.zeros_like(heights), np.zeros_like(heights), heights]))
    radii = np.asarray(model.outer_radius_at(heights))
    z_lo, z_hi = gripper.pad_z_range
    in_pads = (np.abs(axis_points[:, 0]) <= gripper.pad_width / 2) & (axis_points[:, 2] >= z_lo) & (
        axis_points[:, 2] <= z_hi)
    # Body sections overlapping the pad rectangle (conservatively, by their radius).
    near = (np.abs(axis_points[:, 0]) <= gripper.pad_width / 2 + radii) & (axis_points[:, 2] >= z_lo - radii) & (
        axis_points[:, 2] <= z_hi + radii) & (radii > 0.0)
    if not np.any(near):
        return GraspCheck(False, False, 0.0, "nothing between the fingers", T_tool_object)
    fits = np.abs(axis_points[:, 1]) + radii <= open_width / 2 + 1e-9
    if not np.all(fits[near]):
        return GraspCheck(False, False, open_width, f"the open fingers intersect '{obj.name}'", T_tool_object)
    if not np.any(in_pads):
        return GraspCheck(True, False, 2.0 * float(radii[near].max()),
                          f"the axis of '{obj.name}' misses the pads (they span +-{gripper.pad_width * 500:.0f} mm "
                          f"along tool x and {z_lo * 1000:.0f} to {z_hi * 1000:.0f} mm along tool z)", T_tool_object)
    contact_radius = float(radii[in_pads].max())
    width = 2.0 * contact_radius
    tilt = np.degrees(np.arcsin(min(1.0, abs(float(T_tool_object[1, 2])))))
    contact = in_pads & (radii >= contact_radius - _SAMPLE_STEP)
    band_lo, band_hi = model.spec.grasp_band
    in_band = contact & (heights >= band_lo) & (heights <= band_hi)
    length = float(np.count_nonzero(in_band)) * _SAMPLE_STEP
    if tilt > tol.max_axis_tilt_deg:
        reason = f"object axis {tilt:.1f} deg off the plane of the pads (at most {tol.max_axis_tilt_deg:g} deg)"
    elif width < tol.min_width:
        reason = f"contact width {width * 1000:.1f} mm is below the gripper's minimum {tol.min_width * 1000:.1f} mm"
    elif width > gripper.max_width:
        reason = f"contact width {width * 1000:.1f} mm exceeds the {gripper.max_width * 1000:.0f} mm stroke"
    elif np.count_nonzero(contact) > np.count_nonzero(in_band) + 1:
        reason = (f"fingers close on heights outside the grasp band {band_lo * 1000:.0f}-{band_hi * 1000:.0f} mm "
                  f"of '{obj.type}'")
    elif length < tol.min_contact_length:
        reason = f"contact {length * 1000:.1f} mm along the axis is below {tol.min_contact_length * 1000:.1f} mm"
    else:
        return GraspCheck(True, True, width, "", T_tool_object)
    return GraspCheck(True, False, width, reason, T_tool_object)


# -- place ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlaceOutcome:
    """Where a released object ends up: ``T_world_object``, on ``support`` (a fixture name, or
    ``floor``), ``upright`` or toppled, and why it toppled."""

    T_world_object: np.ndarray
    support: str
    upright: bool
    reason: str


def support_below(xy: np.ndarray, z_low: float, fixtures: dict[str, Fixture], margin: float) -> Fixture | None:
    """The highest support fixture whose top face lies under ``xy`` (m, ``margin`` inside its edge)
    and not above ``z_low`` (m) by more than 1 mm."""
    best = None
    for f in fixtures.values():
        if f.support and f.top_z <= z_low + 0.001 and f.over_top(xy, margin) and (best is None or f.top_z > best.top_z):
            best = f
    return best


def topple(obj: PlacedObject, T_world_object: np.ndarray, direction: np.ndarray, surface_z: float) -> np.ndarray:
    """Pose of ``obj`` lying on its side on the surface at ``surface_z`` (m), fallen along ``direction``."""
    d = np.array([direction[0], direction[1], 0.0])
    if np.linalg.norm(d) < 1e-9:
        d = T_world_object[:3, 0].copy()
        d[2] = 0.0
    if np.linalg.norm(d) < 1e-9:
        d = np.array([1.0, 0.0, 0.0])
    d /= np.linalg.norm(d)
    axis = np.cross([0.0, 0.0, 1.0], d)
    R = geo.axis_angle_to_matrix(axis, np.pi / 2) @ geo.rot_z(geo.yaw_of(T_world_object[:3, :3]))
    base = T_world_object[:3, 3]
    T = geo.transform(R, (base[0], base[1], 0.0))
    lowest = geo.apply(T, obj.model.mesh.vertices)[:, 2].min()
    T[2, 3] = surface_z - lowest
    return T


def settle(obj: PlacedObject, T_released: np.ndarray, fixtures: dict[str, Fixture],
           tol: PlaceTolerances) -> PlaceOutcome:
    """Where ``obj`` released at ``T_released`` comes to rest (interpenetration is checked by the caller)."""
    vertices = geo.apply(T_released, obj.model.mesh.vertices)
    z_low = float(vertices[:, 2].min())
    com = geo.apply(T_released, obj.model.mesh.center_mass)
    support = support_below(com[:2], z_low, fixtures, tol.support_margin)
    tilt = np.degrees(geo.tilt_angle(T_released[:3, :3]))
    fall = T_released[:3, 2]
    if support is None:
        return PlaceOutcome(topple(obj, T_released, fall, tol.floor_z), "floor", False,
                            "no support surface under its centre of mass: it fell to the floor")
    drop = z_low - support.top_z
    if drop > tol.max_release_height:
        reason = (f"released {drop * 1000:.0f} mm above '{support.name}' (at most "
                  f"{tol.max_release_height * 1000:.0f} mm settles upright)")
    elif tilt > tol.max_tilt_deg:
        reason = f"released tilted {tilt:.1f} deg (at most {tol.max_tilt_deg:g} deg settles upright)"
    else:
        yaw = geo.yaw_of(T_released[:3, :3]) if tilt < 89.0 else 0.0
        T = geo.transform(geo.rot_z(yaw), (T_released[0, 3], T_released[1, 3], support.top_z))
        return PlaceOutcome(T, support.name, True, "")
    return PlaceOutcome(topple(obj, T_released, fall, support.top_z), support.name, False, reason)


# -- pour -------------------------------------------------------------------------------------
def spout_point(obj: PlacedObject, T_world_object: np.ndarray) -> np.ndarray:
    """World position (m) of the lowest point of the object's rim (where a pour leaves)."""
    R = T_world_object[:3, :3]
    down_local = R.T @ np.array([0.0, 0.0, -1.0])
    d = np.array([down_local[0], down_local[1], 0.0])
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-9 else np.array([1.0, 0.0, 0.0])
    return geo.apply(T_world_object, np.array([*(obj.model.rim_inner_radius * d[:2]), obj.model.height]))


def flow_rate(obj: PlacedObject, T_world_object: np.ndarray, model: PourModel) -> float:
    """Flow (mL/s) leaving ``obj`` at its current tilt: 0 below the pour threshold."""
    volume = obj.liquid.volume_ml
    if volume <= 0.0 or not obj.model.has_opening:
        return 0.0
    excess = geo.tilt_angle(T_world_object[:3, :3]) - obj.model.pour_threshold(volume)
    if excess <= 0.0:
        return 0.0
    return model.max_flow_ml_s * min(1.0, excess / np.radians(model.full_flow_extra_deg))


def receiver(spout: np.ndarray, source: str, objects: dict[str, PlacedObject], model: PourModel) -> str | None:
    """The container whose opening catches a stream falling from ``spout`` (m), if any."""
    for name, other in objects.items():
        if name == source or not other.model.has_opening:
            continue
        T = other.T_world_object
        if np.degrees(geo.tilt_angle(T[:3, :3])) > model.max_receiver_tilt_deg:
            continue
        centre = geo.apply(T, np.array([0.0, 0.0, other.model.height]))
        inside = np.hypot(*(spout[:2] - centre[:2])) <= other.model.rim_inner_radius - model.stream_radius
        if spout[2] > centre[2] and inside:
            return name
    return None
