"""An instruction's goal judged against the world's state, atom by atom, on hand-made worlds."""

from types import SimpleNamespace

import numpy as np
import pytest

from delta_bt import geometry as geo
from delta_bt.eval.goal_check import unmet
from delta_bt.world.scene import Location

SHELF = Location("shelf", "shelf", (0.6, 0.0), (0.3, 0.6), 0.0, 0.40)  # its depth axis is +x, away from the robot
COASTER = Location("coaster", "table", (0.3, -0.3), (0.1, 0.1), 0.0, 0.02)


def _object(name, xy, location, z, upright=True, liquid=None, kind=None):
    return SimpleNamespace(name=name, type=kind or name, T_world_object=geo.transform(t=(*xy, z)), location=location,
                           upright=upright, liquid=SimpleNamespace(volumes=dict(liquid or {})))


def _world(objects, held=None, spilled=0.0, colors=None):
    table = {o.name: o for o in objects}
    return SimpleNamespace(scene=SimpleNamespace(locations={"shelf": SHELF, "coaster": COASTER}),
                           object=table.__getitem__, held_object=held, state=SimpleNamespace(spilled_ml=spilled),
                           liquid_color=lambda name: (colors or {}).get(name, ""))


def _start(objects):
    return SimpleNamespace(objects={o.name: o for o in objects})


def test_at_means_standing_upright_inside_the_location():
    world = _world([_object("beaker", (0.31, -0.29), "coaster", 0.02),
                    _object("cup", (0.62, 0.0), "shelf", 0.40, upright=False)])
    assert unmet({("at", "beaker", "coaster"), ("handempty",)}, world, None) == []
    assert unmet({("at", "cup", "shelf")}, world, None) == [(("at", "cup", "shelf"), "'cup' is not upright at shelf")]


def test_what_the_gripper_holds():
    world = _world([_object("beaker", (0.3, -0.3), None, 0.3)], held="beaker")
    assert unmet({("holding", "beaker")}, world, None) == []
    assert unmet({("handempty",), ("holding", "cup")}, world, None) == [
        (("handempty",), "the gripper holds 'beaker'"), (("holding", "cup"), "the gripper holds 'beaker'")]


def test_a_pour_is_judged_by_the_liquid_the_target_holds_and_the_spill():
    flask = _object("flask", (0.5, 0.2), "shelf", 0.40, liquid={"yellow": 40.0})
    before = [flask, _object("cylinder", (0.5, 0.0), "shelf", 0.40, liquid={"blue": 30.0})]
    goal = {("poured", "flask", "cylinder")}
    mixed = _object("cylinder", (0.5, 0.0), "shelf", 0.40, liquid={"blue": 30.0, "yellow": 35.0})
    assert unmet(goal, _world([flask, mixed], spilled=4.0), _start(before)) == []
    missed = unmet(goal, _world([flask, mixed], spilled=12.5), _start(before))
    assert missed == [(("poured", "flask", "cylinder"), "12.5 mL spilled (at most 10)")]
    dry = _object("cylinder", (0.5, 0.0), "shelf", 0.40, liquid={"blue": 30.0})
    assert unmet(goal, _world([flask, dry], colors={"cylinder": "blue"}), _start(before)) == [
        (("poured", "flask", "cylinder"), "'cylinder' holds blue, without flask's yellow")]


def test_a_liquid_colour_is_judged_by_the_colour_the_container_shows():
    cylinder = _object("cylinder", (0.5, 0.0), "shelf", 0.40, liquid={"blue": 30.0, "yellow": 2.0})
    goal = {("liquid-color", "cylinder", "green")}
    assert unmet(goal, _world([cylinder], colors={"cylinder": "green"}), None) == []
    # a trickle of yellow is a pour of it, but the liquid still shows blue by the mixing rules
    assert unmet(goal, _world([cylinder], colors={"cylinder": "blue"}), None) == [
        (("liquid-color", "cylinder", "green"), "'cylinder' holds blue (wanted green)")]
    assert unmet(goal, _world([cylinder]), None)[0][1] == "'cylinder' holds nothing (wanted green)"


def test_in_front_of_is_measured_against_the_locations_depth_axis():
    back = _object("cola", (0.65, 0.00), "shelf", 0.40)
    goal = {("in-front-of", "juice", "cola")}
    # 90 mm nearer the shelf's open front (-x) and 5 mm aside: in front
    assert unmet(goal, _world([back, _object("juice", (0.56, 0.005), "shelf", 0.40)]), None) == []
    behind = unmet(goal, _world([back, _object("juice", (0.74, 0.0), "shelf", 0.40)]), None)
    assert behind[0][1] == ("'juice' is -90 mm in front of 'cola' and 0 mm aside (wanted 60-150 mm in front, "
                            "at most 20 mm aside)")
    aside = unmet(goal, _world([back, _object("juice", (0.56, 0.05), "shelf", 0.40)]), None)
    assert "50 mm aside" in aside[0][1]
    elsewhere = unmet(goal, _world([back, _object("juice", (0.3, -0.3), "coaster", 0.02)]), None)
    assert elsewhere[0][1].endswith("not on one location")


@pytest.mark.parametrize("xy, ok", [((0.6, 0.0), True), ((0.6, 0.03), False), ((0.8, 0.0), False)])
def test_between_is_on_the_segment_between_the_two_centres(xy, ok):
    world = _world([_object("a", (0.5, 0.0), "shelf", 0.40), _object("b", (0.7, 0.0), "shelf", 0.40),
                    _object("o", xy, "shelf", 0.40)])
    assert (unmet({("between", "o", "a", "b")}, world, None) == []) is ok


def test_the_robots_bookkeeping_is_not_judged():
    world = _world([_object("beaker", (0.3, -0.3), "coaster", 0.02)])
    assert unmet({("saved", "beaker"), ("facing", "home"), ("mapped", "shelf")}, world, None) == []
    assert np.isclose(world.object("beaker").T_world_object[2, 3], 0.02)


def test_objects_nothing_tells_apart_are_interchangeable_in_the_goal():
    # two cola bottles side by side at the start: "the second cola bottle" moved means either moved
    def bottle(name, xy, location, z, kind="cola_bottle"):
        return _object(name, xy, location, z, kind=kind)

    start = _start([bottle("cola", (0.3, -0.3), "coaster", 0.02), bottle("cola_2", (0.32, -0.3), "coaster", 0.02),
                    bottle("juice", (0.28, -0.3), "coaster", 0.02, "juice_bottle")])
    world = _world([bottle("cola", (0.62, 0.0), "shelf", 0.40), bottle("cola_2", (0.3, -0.3), "coaster", 0.02),
                    bottle("juice", (0.28, -0.3), "coaster", 0.02, "juice_bottle")])
    assert unmet({("at", "cola_2", "shelf")}, world, start) == []
    assert unmet({("at", "cola", "shelf"), ("at", "cola_2", "shelf")}, world, start) == [
        (("at", "cola_2", "shelf"), "'cola_2' is upright at coaster")]  # both were asked for
    assert unmet({("at", "juice", "shelf")}, world, start) == [  # a juice bottle is not a cola bottle
        (("at", "juice", "shelf"), "'juice' is upright at coaster")]
