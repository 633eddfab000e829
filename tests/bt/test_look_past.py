"""Looks whose view may not answer: an object a look misses is looked for again from the view
turned about the location; an object not seen where it was set down is looked for past
what may hide it, from the location's view turned about the spot, before the place is judged
failed; a glass hidden by the one in the hand stands where a free-handed view saw it; an object
seen off the location it was looked for on is not found there."""

import dataclasses
from types import SimpleNamespace

import numpy as np
from helpers import SCENES

from delta_bt import geometry as geo
from delta_bt.bt.perception_stack import PerceptionSpec, build_stack
from delta_bt.bt.robot_skills import RobotSkills
from delta_bt.eval.session import OpenedWorld
from delta_bt.world.scene import load_scene


def test_a_glass_not_seen_from_the_locations_view_is_seen_standing_from_a_view_turned_about_it():
    # the chemical lab at variation 9300: the red measuring cup, poured out, stands behind the blue
    # beaker as the lab's view sees it (in a whole run its look from there found nothing: the
    # first look here is made to miss it, as that one did)
    scene = load_scene(SCENES / "chemical_lab.yaml", 9300)
    world = OpenedWorld()
    opened = world(scene, 9300)
    cup = world.truth.sim.object("red_cup")
    cup.liquid.take(cup.liquid.volume_ml)
    skills = RobotSkills(opened, scene.environment(), build_stack(PerceptionSpec(), scene.environment()))
    assert skills._view("lab_area")[0]
    beaker = skills._locate("blue_beaker", "lab_area")
    assert beaker.found
    skills.memory.poses["blue_beaker"] = beaker.pose  # located: its pixels are not the cup's
    looks, locate = [], skills._locate

    def hidden_from_the_view(name, location, expect=None, add=True):
        looks.append((skills._eye().round(3), expect is not None))
        result = locate(name, location, expect, add)
        return dataclasses.replace(result, pose=None, reason="hidden") if len(looks) == 1 else result

    skills._locate = hidden_from_the_view
    ok, why = skills._verify_standing("red_cup", cup.T_world_object, "lab_area", "place red_cup back")
    assert ok, why
    first_eye, _ = looks[0]
    turned_eye, prompted = looks[1]
    assert prompted and np.linalg.norm(turned_eye - first_eye) > 0.1  # from elsewhere, where it was left
    assert np.linalg.norm(skills.memory.poses["red_cup"][:2, 3] - cup.T_world_object[:2, 3]) < 0.02
    assert not any(e.kind == "collision" for e in world.truth.sim.events)


def _lab(seed):
    scene = load_scene(SCENES / "chemical_lab.yaml", seed)
    world = OpenedWorld()
    opened = world(scene, seed)
    return scene, world, RobotSkills(opened, scene.environment(), build_stack(PerceptionSpec(), scene.environment()))


def test_a_glass_hidden_by_the_one_in_the_hand_stands_where_a_free_handed_view_saw_it():
    # a look for the cylinder past the glass the hand holds finds nothing (made so here; in a whole
    # run at variation 9600 a wine glass in the hand hid it): the glimpse of it stands
    _, world, skills = _lab(9600)
    glimpse = world.truth.sim.object("cylinder").T_world_object.copy()
    glimpse[:2, 3] += (0.004, -0.003)  # a free-handed view's estimate, a few millimetres off
    skills.memory.glimpses["cylinder"] = glimpse
    # held as a side grasp holds it: the tool's x axis points down, its z along the approach, and
    # the glass's foot 5 cm below the fingers
    upright = np.array([[0.0, 0.0, -1.0, 0.05], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    skills.memory.held, skills.memory.T_tool_held = "blue_beaker", upright
    locate = skills._locate
    skills._locate = lambda name, location, expect=None, add=True: dataclasses.replace(
        locate(name, location, expect, add), pose=None, reason="hidden by the held glass")
    ok, why = skills._lookfor(SimpleNamespace(args=("cylinder", "lab_area")), 0)
    assert ok, why
    assert np.allclose(skills.memory.poses["cylinder"], glimpse)
    # without a glimpse it is not found
    del skills.memory.poses["cylinder"], skills.memory.glimpses["cylinder"]
    ok, why = skills._lookfor(SimpleNamespace(args=("cylinder", "lab_area")), 0)
    assert not ok and "hidden by the held glass" in why and "cylinder" not in skills.memory.poses


def test_an_object_the_locations_view_misses_is_looked_for_from_that_view_turned_about_the_location():
    # the chemical lab at variation 4: from the lab's view the red cup stands behind the blue beaker
    # (in a whole run the look from there found nothing; here the view's looks are made to miss it)
    _, world, skills = _lab(4)
    assert skills._view("lab_area")[0]
    view_eye = skills._eye()
    eyes, locate = [], skills._locate

    def hidden_from_the_view(name, location, expect=None, add=True):
        eyes.append(skills._eye())
        result = locate(name, location, expect, add)
        if name == "red_cup" and np.linalg.norm(skills._eye() - view_eye) < 0.01:
            return dataclasses.replace(result, pose=None, reason="hidden")
        return result

    skills._locate = hidden_from_the_view
    ok, why = skills._lookfor(SimpleNamespace(args=("red_cup", "lab_area")), 0)
    assert ok, why
    assert np.linalg.norm(eyes[-1] - view_eye) > 0.1  # found from elsewhere
    truth = world.truth.sim.object("red_cup").T_world_object
    assert np.linalg.norm(skills.memory.poses["red_cup"][:2, 3] - truth[:2, 3]) < 0.02
    assert not any(e.kind == "collision" for e in world.truth.sim.events)
    # hidden from every view: the look fails with the first view's reason, the camera back at the view
    skills._locate = lambda name, location, expect=None, add=True: dataclasses.replace(
        locate(name, location, expect, add), pose=None, reason="hidden")
    del skills.memory.poses["red_cup"]
    assert skills._view("lab_area")[0]
    ok, why = skills._lookfor(SimpleNamespace(args=("red_cup", "lab_area")), 0)
    assert not ok and why == "lookfor red_cup: hidden"
    assert np.linalg.norm(skills._eye() - view_eye) < 0.01


def test_an_object_seen_off_the_location_it_was_looked_for_on_is_not_found_there():
    scene, _, skills = _lab(0)
    assert skills._view("lab_area")[0]
    seen = skills._locate("cylinder", "lab_area")
    assert seen.found and scene.locations["lab_area"].contains(seen.pose[:2, 3])
    # the same look, its object on the staging area: the cylinder stands 0.3 m and more off it
    missed = skills._locate("cylinder", "staging_area")
    assert not missed.found and "off 'staging_area'" in missed.reason


def test_a_move_that_starts_inside_an_objects_believed_hull_backs_the_hand_out_first():
    # after a failed grasp, or a look that placed it again, the map may have an object where the
    # hand stands: the move backs out the way the fingers came, that object left out, then plans
    _, world, skills = _lab(0)
    assert skills._view("lab_area")[0]
    tool = skills._tool_pose()
    skills.memory.poses["mug"] = geo.transform(t=(tool[0, 3], tool[1, 3], tool[2, 3] - 0.05))
    q = skills.arm.joint_positions()
    assert skills._touching(skills._checkers()[-1], q) == "mug"
    ok, why = skills._view("staging_area")
    assert ok, why
    assert skills._touching(skills._checkers()[-1], skills.arm.joint_positions()) is None
    assert not any(e.kind == "collision" for e in world.truth.sim.events)
