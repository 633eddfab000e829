"""A trial's variation: swapped places, a drawn target and colour (delta_bt.world.variation)."""

import numpy as np
import pytest
from helpers import SCENES

from delta_bt.errors import SceneError
from delta_bt.world.liquids import Liquid, load_color_table
from delta_bt.world.objects import load_catalogue
from delta_bt.world.scene import PlacedObject, load_scene
from delta_bt.world.variation import makeable_colors, swapped

LAB = """\
name: t
robot: kinova_gen3
mount: table
task: {family: chemical_lab, instruction: "Make {color} in the {target}.", parameters: {color: green},
       choices: {color: [green, purple, orange]}}
boxes:
  - {name: table, size: [1.0, 1.0, 0.04], position: [0.4, 0.0, -0.02]}
locations:
  - {name: area, surface: table, center: [0.5, 0.0], size: [0.4, 0.4]}
objects:
  - {name: cylinder, type: graduated_cylinder, role: target, location: area, position: [0.0, 0.0]}
  - {name: mug, type: mug, role: target, location: area, position: [0.0, -0.15]}
  - {name: blue, type: beaker, location: area, position: [0.12, 0.1], liquid: {blue: 80}}
  - {name: yellow, type: beaker, location: area, position: [-0.12, 0.1], liquid: {yellow: 80}}
"""


def _placed(name, kind, liquid=None):
    model = load_catalogue()[kind]
    return PlacedObject(name, kind, model, np.eye(4), Liquid(dict(liquid or {})))


def test_swapped_permutes_each_group_among_its_own_places():
    places = ["a", "b", "c", "x", "y"]
    rng = np.random.default_rng(0)
    out = swapped(places, ["row", "row", "row", "", ""], rng)
    assert sorted(out[:3]) == ["a", "b", "c"] and out[3:] == ["x", "y"]
    seen = {tuple(swapped(places, ["row", "row", "row", "", ""], np.random.default_rng(s))[:3]) for s in range(40)}
    assert len(seen) == 6  # every order of three places is drawn


def test_makeable_colors_pour_whole_sources_within_capacity():
    table = load_color_table()
    blue, yellow, red = (_placed(c, "beaker", {c: 80}) for c in ("blue", "yellow", "red"))
    empty = _placed("target", "graduated_cylinder")
    made = makeable_colors(empty, [blue, yellow, red], table)
    assert {"blue", "yellow", "red", "green", "purple", "orange", "brown"} == made
    # a target that already holds blue keeps it: only mixtures with blue, never orange
    held = _placed("target", "mug", {"blue": 80})
    assert makeable_colors(held, [yellow, red], table) == {"green", "purple", "brown"}
    # a pour that would overflow the target makes nothing
    full = _placed("target", "beaker", {"blue": 80})
    more = _placed("yellow", "beaker", {"yellow": full.model.capacity_ml - 70.0})
    assert makeable_colors(full, [more], table) == set()
    assert makeable_colors(full, [more, red], table) == {"purple"}


def test_a_trial_draws_the_target_and_a_colour_its_liquids_make(write_scene):
    path = write_scene(LAB)
    nominal = load_scene(path)
    assert nominal.instruction() == "Make green in the cylinder." and nominal.parameters == {"color": "green"}
    assert [o.name for o in nominal.objects.values() if o.role == "target"] == ["cylinder"]
    drawn = {(load_scene(path, s).role("target").name, load_scene(path, s).parameters["color"]) for s in range(30)}
    # no red liquid in this scene: purple and orange cannot be made, and are never asked for
    assert drawn == {("cylinder", "green"), ("mug", "green")}
    for seed in range(5):
        scene = load_scene(path, seed)
        assert sum(o.role == "target" for o in scene.objects.values()) == 1
        assert scene.instruction() == f"Make green in the {scene.role('target').name}."


def test_a_colour_no_liquid_can_make_names_the_key(write_scene):
    path = write_scene(LAB.replace("choices: {color: [green, purple, orange]}", "choices: {color: [purple]}"))
    with pytest.raises(SceneError, match=r"key 'task.choices.color': none of purple can be made in 'cylinder'"):
        load_scene(path, 0)


WIDE = SCENES / "wide"


@pytest.mark.parametrize("name", ["tight_shelf", "chemical_lab", "grocery_stocking"])
def test_the_wide_scenes_load_every_seed_on_their_locations(name):
    for seed in [None, *range(20)]:
        scene = load_scene(WIDE / f"{name}.yaml", seed)
        for obj in scene.objects.values():
            assert scene.locations[obj.location].contains(obj.T_world_object[:2, 3]), (seed, obj.name)
        assert scene.instruction()


def test_the_wide_scenes_vary_what_the_paper_varied():
    lab = [load_scene(WIDE / "chemical_lab.yaml", s) for s in range(40)]
    assert {s.role("target").name for s in lab} == {"cylinder", "mug"}
    assert {s.parameters["color"] for s in lab} == {"green", "purple", "orange"}
    assert {s.objects["red_cup"].type for s in lab} == {"measuring_cup", "measuring_jug"}
    shelf = [load_scene(WIDE / "tight_shelf.yaml", s) for s in range(30)]
    lateral = {round(float(s.role("target").T_world_object[1, 3]), 1) for s in shelf}
    assert lateral == {-0.1, 0.0, 0.1}  # the target stands in each of the three compartments
    depth = [float(s.role("target").T_world_object[0, 3]) for s in shelf]
    assert max(depth) - min(depth) > 0.04  # offsets of +-3 cm
    grocery = [load_scene(WIDE / "grocery_stocking.yaml", s) for s in range(40)]
    assert {len(s.objects) for s in grocery} == {3, 4}
    assert {o.type for s in grocery for o in s.objects.values()} == {"cola_bottle", "juice_bottle", "glass_bottle"}
    handled = [m for m in load_catalogue().values() if not m.rotationally_symmetric]
    assert len(handled) >= 2


def test_a_tree_binds_a_wide_scene_as_drawn():
    # a tree compiled in a drawn grocery scene names its bottles; run at that seed it meets the same ones
    for seed in range(10):
        free = load_scene(WIDE / "grocery_stocking.yaml", seed)
        bound = load_scene(WIDE / "grocery_stocking.yaml", seed, objects=set(free.objects))
        assert {n: o.type for n, o in bound.objects.items()} == {n: o.type for n, o in free.objects.items()}
        for name, obj in bound.objects.items():
            np.testing.assert_array_equal(obj.T_world_object, free.objects[name].T_world_object)
