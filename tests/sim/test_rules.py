"""Each simulator rule on both sides of its tolerance."""

import numpy as np
import pytest
from helpers import SCENES, horizontal_grasp_pose

from delta_bt import geometry as geo
from delta_bt.sim import rules
from delta_bt.world.liquids import Liquid
from delta_bt.world.objects import ObjectModel, ObjectSpec
from delta_bt.world.scene import PlacedObject, load_scene


@pytest.fixture(scope="module")
def cfg():
    return rules.load_sim_config()


@pytest.fixture(scope="module")
def scene():
    return load_scene(SCENES / "chemical_lab.yaml")


def placed(catalogue, kind="beaker", xyz=(0.6, 0.0, 0.0), R=None, liquid=None):
    return PlacedObject(kind, kind, catalogue[kind], geo.transform(R, xyz), Liquid(dict(liquid or {})))


def grasp(catalogue, robot, cfg, T_tool, obj, width=0.08):
    return rules.check_grasp(T_tool, width, obj, robot.config.gripper, cfg.grasp)


# -- grasp -----------------------------------------------------------------------------------
def test_centred_grasp_in_the_band_holds(catalogue, robot, cfg):
    obj = placed(catalogue)
    check = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6, 0.0, 0.05]), obj)
    assert check.holds and check.width == pytest.approx(0.07)


def test_axis_tilt_tolerance(catalogue, robot, cfg):
    limit = np.radians(cfg.grasp.max_axis_tilt_deg)
    for delta, holds in ((-0.01, True), (0.01, False)):
        obj = placed(catalogue, R=geo.rot_x(limit + delta), xyz=(0.6, 0.0, 0.0))
        centre = geo.apply(obj.T_world_object, [0.0, 0.0, 0.05])
        check = grasp(catalogue, robot, cfg, horizontal_grasp_pose(centre), obj, width=0.1)
        assert check.between and check.holds is holds, check.reason
    assert "off the plane of the pads" in check.reason


def test_grasp_band_tolerance(catalogue, robot, cfg):
    obj = placed(catalogue)
    _, hi = obj.model.spec.grasp_band  # beaker: 20-85 mm; the pads span +-10 mm vertically
    inside = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6, 0.0, hi - 0.011]), obj)
    outside = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6, 0.0, hi - 0.008]), obj)
    assert inside.holds and not outside.holds and "grasp band" in outside.reason


def test_pads_must_cover_the_axis(catalogue, robot, cfg):
    obj = placed(catalogue)
    pad_half = robot.config.gripper.pad_width / 2
    z_lo, z_hi = robot.config.gripper.pad_z_range
    # Tool x points down: a vertical axis crosses the pads over the full 20 mm whatever the depth,
    # so move along the approach (tool z) past the pad's far end.
    near = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6 - z_hi + 0.001, 0.0, 0.05]), obj)
    far = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6 - z_hi - 0.001, 0.0, 0.05]), obj)
    assert near.holds and not far.holds and "misses the pads" in far.reason
    assert pad_half > 0 and z_lo < 0


def test_contact_length_tolerance(catalogue, robot, cfg):
    # Lay the beaker on its side along the approach: the pads (20 mm along tool x) now see the axis
    # only where it crosses the pad plane: a contact of about zero length.
    obj = placed(catalogue, R=geo.rot_y(np.pi / 2), xyz=(0.55, 0.0, 0.035))
    check = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6, 0.0, 0.035]), obj)
    assert not check.holds
    # Upright, the axis runs 20 mm across the pads: far above the 5 mm minimum.
    assert grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.6, 0.0, 0.05]), placed(catalogue)).holds


def test_width_must_fit_between_the_open_fingers_and_the_stroke(catalogue, robot, cfg):
    obj = placed(catalogue)
    T = horizontal_grasp_pose([0.6, 0.0, 0.05])
    assert grasp(catalogue, robot, cfg, T, obj, width=0.071).holds
    narrow = grasp(catalogue, robot, cfg, T, obj, width=0.069)
    assert not narrow.holds and "intersect" in narrow.reason
    big = ObjectModel("drum", ObjectSpec("drum", "opaque", (1, 1, 1, 1), ((0, 0), (0.056, 0), (0.056, 0.1), (0, 0.1)),
                                         (0.0, 0.1)))
    drum = PlacedObject("drum", "drum", big, geo.transform(t=(0.6, 0.0, 0.0)))
    check = rules.check_grasp(T, 0.2, drum, robot.config.gripper, cfg.grasp)
    assert not check.holds and "stroke" in check.reason


def test_nothing_between_the_fingers(catalogue, robot, cfg):
    check = grasp(catalogue, robot, cfg, horizontal_grasp_pose([0.3, 0.3, 0.05]), placed(catalogue))
    assert not check.between and check.width == 0.0


# -- place -----------------------------------------------------------------------------------
def test_release_height_tolerance(catalogue, cfg, scene):
    limit = cfg.place.max_release_height
    low = rules.settle(placed(catalogue, xyz=(0.6, 0.0, limit - 0.001)), geo.transform(t=(0.6, 0, limit - 0.001)),
                       scene.fixtures, cfg.place)
    high = rules.settle(placed(catalogue), geo.transform(t=(0.6, 0, limit + 0.001)), scene.fixtures, cfg.place)
    assert low.upright and low.T_world_object[2, 3] == pytest.approx(0.0) and low.support == "lab_bench"
    assert not high.upright and "released 16 mm above" in high.reason


def test_release_tilt_tolerance(catalogue, cfg, scene):
    limit = np.radians(cfg.place.max_tilt_deg)
    obj = placed(catalogue)
    for delta, upright in ((-0.01, True), (0.01, False)):
        T = geo.transform(geo.rot_x(limit + delta), (0.6, 0.0, 0.0))
        lowest = geo.apply(T, obj.model.mesh.vertices)[:, 2].min()
        T[2, 3] -= lowest - 0.002
        outcome = rules.settle(obj, T, scene.fixtures, cfg.place)
        assert outcome.upright is upright, outcome.reason
        if upright:
            assert geo.tilt_angle(outcome.T_world_object[:3, :3]) == pytest.approx(0.0)
        else:
            assert geo.tilt_angle(outcome.T_world_object[:3, :3]) == pytest.approx(np.pi / 2)


def test_centre_of_mass_must_be_over_the_support(catalogue, cfg):
    shelf = load_scene(SCENES / "tight_shelf.yaml")
    coaster = shelf.fixtures["coaster"]
    radius = coaster.dims[0]
    cx, cy = coaster.T_world_fixture[:2, 3]
    obj = placed(catalogue)
    inside = rules.settle(obj, geo.transform(t=(cx + radius - cfg.place.support_margin - 0.002, cy, coaster.top_z)),
                          shelf.fixtures, cfg.place)
    assert inside.upright and inside.support == "coaster"
    # Past the coaster's edge the object lands on the table 5 mm lower instead: still upright.
    beyond = rules.settle(obj, geo.transform(t=(cx + radius + 0.01, cy, coaster.top_z)), shelf.fixtures, cfg.place)
    assert beyond.upright and beyond.support == "table"
    # Over nothing at all it falls to the floor.
    off = rules.settle(obj, geo.transform(t=(2.0, 0.0, 0.1)), shelf.fixtures, cfg.place)
    assert not off.upright and off.support == "floor"


# -- pour ------------------------------------------------------------------------------------
def test_flow_starts_at_the_pour_threshold(catalogue, cfg):
    obj = placed(catalogue, liquid={"blue": 80.0})
    threshold = obj.model.pour_threshold(80.0)
    below = rules.flow_rate(obj, geo.transform(geo.rot_x(threshold - 0.01)), cfg.pour)
    above = rules.flow_rate(obj, geo.transform(geo.rot_x(threshold + 0.01)), cfg.pour)
    full = rules.flow_rate(obj, geo.transform(geo.rot_x(threshold + np.radians(30))), cfg.pour)
    assert below == 0.0 and 0.0 < above < full == pytest.approx(cfg.pour.max_flow_ml_s)


def test_stream_lands_only_inside_the_opening(catalogue, cfg):
    cup = placed(catalogue, "measuring_cup", xyz=(0.6, 0.0, 0.0))
    objects = {"measuring_cup": cup}
    edge = cup.model.rim_inner_radius - cfg.pour.stream_radius
    inside = np.array([0.6 + edge - 0.001, 0.0, 0.2])
    outside = np.array([0.6 + edge + 0.001, 0.0, 0.2])
    assert rules.receiver(inside, "src", objects, cfg.pour) == "measuring_cup"
    assert rules.receiver(outside, "src", objects, cfg.pour) is None
    below_rim = np.array([0.6, 0.0, cup.model.height - 0.01])
    assert rules.receiver(below_rim, "src", objects, cfg.pour) is None


def test_spout_is_the_lowest_rim_point(catalogue):
    obj = placed(catalogue)
    T = geo.transform(geo.rot_x(1.0), (0.6, 0.0, 0.1))
    spout = rules.spout_point(obj, T)
    angles = np.linspace(0, 2 * np.pi, 73)
    rim = geo.apply(T, np.column_stack([obj.model.rim_inner_radius * np.cos(angles),
                                        obj.model.rim_inner_radius * np.sin(angles),
                                        np.full_like(angles, obj.model.height)]))
    assert spout[2] == pytest.approx(rim[:, 2].min(), abs=1e-9)
