import numpy as np
import pytest
from helpers import SCENE_NAMES, SCENES

from delta_bt.errors import ConfigError, SceneError
from delta_bt.world.scene import Location, load_scene


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_shipped_scenes_load_nominal_and_seeded(name):
    nominal = load_scene(SCENES / f"{name}.yaml")
    assert nominal.objects and nominal.locations and nominal.spec.task.family == name
    for seed in range(10):
        scene = load_scene(SCENES / f"{name}.yaml", seed)
        for obj in scene.objects.values():
            loc = scene.locations[obj.location]
            assert loc.contains(obj.T_world_object[:2, 3]), (seed, obj.name)
            assert obj.T_world_object[2, 3] == pytest.approx(loc.surface_z)


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_variations_are_deterministic_per_seed(name):
    a = load_scene(SCENES / f"{name}.yaml", 3)
    b = load_scene(SCENES / f"{name}.yaml", 3)
    c = load_scene(SCENES / f"{name}.yaml", 4)
    assert a.to_dict()["objects"] == b.to_dict()["objects"]
    assert a.to_dict()["objects"] != c.to_dict()["objects"]


def test_named_locations_of_the_paper_tasks():
    assert {"shelf", "coaster"} <= set(load_scene(SCENES / "tight_shelf.yaml").locations)
    assert {"lab_area"} <= set(load_scene(SCENES / "chemical_lab.yaml").locations)
    assert {"shelf", "staging_area"} <= set(load_scene(SCENES / "grocery_stocking.yaml").locations)


def test_tight_shelf_clearance_is_at_most_2cm_each_side(catalogue):
    seen = set()
    for seed in [None, *range(30)]:
        scene = load_scene(SCENES / "tight_shelf.yaml", seed)
        target = scene.role("target")
        seen.add(target.type)
        y = target.T_world_object[1, 3]
        # The side panels or dividers either side of the target's compartment (drawn per trial).
        walls = [f for f in scene.fixtures if f.startswith(("shelf/divider", "shelf/side"))]
        faces = [scene.fixtures[w].T_world_fixture[1, 3] for w in walls]
        half_board = scene.fixtures[walls[0]].dims[1] / 2
        left = min(f for f in faces if f > y) - half_board
        right = max(f for f in faces if f < y) + half_board
        r = target.model.footprint_radius
        clear_left, clear_right = left - (y + r), (y - r) - right
        assert 0.005 < clear_left <= 0.02 and 0.005 < clear_right <= 0.02, (seed, target.type, clear_left, clear_right)
    assert seen == {"wine_glass", "beaker", "glass_bottle"}


def test_instructions_name_the_drawn_target():
    scene = load_scene(SCENES / "tight_shelf.yaml", 1)
    name = scene.role("target").type.replace("_", " ")
    assert scene.instruction() == f"Place the {name} from the shelf onto the coaster."
    assert load_scene(SCENES / "chemical_lab.yaml").instruction() == "Can you make green liquid in the cylinder?"


def test_chemical_lab_has_coloured_liquids_and_an_empty_target():
    scene = load_scene(SCENES / "chemical_lab.yaml")
    colors = {o.liquid.color(scene.colors) for o in scene.objects.values()}
    assert {"blue", "yellow"} <= colors
    assert scene.objects["cylinder"].liquid.volume_ml == 0.0


def test_grocery_has_three_or_four_bottles():
    counts = {len(load_scene(SCENES / "grocery_stocking.yaml", s).objects) for s in range(12)}
    assert counts == {3, 4}


@pytest.mark.parametrize(("name", "objects"), [
    ("tight_shelf", {"beaker", "cola_bottle", "juice_bottle"}),
    ("grocery_stocking", {"cola_bottle", "juice_bottle", "glass_bottle", "cola_bottle_2"}),
    ("grocery_stocking", {"cola_bottle", "juice_bottle", "glass_bottle"}),
])
def test_a_trees_objects_bind_every_variation(name, objects):
    # The seed still draws every pose; the tree's names pick each choice and each optional object.
    for seed in range(10):
        free = load_scene(SCENES / f"{name}.yaml", seed)
        bound = load_scene(SCENES / f"{name}.yaml", seed, objects=objects)
        assert set(bound.objects) == objects and bound.bound == tuple(sorted(objects)), seed
        for obj in bound.objects.values():
            assert obj.type == ("cola_bottle" if obj.name == "cola_bottle_2" else obj.name)
            drawn = free.objects.get(obj.name) or (free.role("target") if obj.role == "target" else None)
            if drawn is not None:  # the same entry of the scene: the same pose
                np.testing.assert_array_equal(obj.T_world_object, drawn.T_world_object)
    assert load_scene(SCENES / f"{name}.yaml", 0).bound is None


def test_a_named_entry_keeps_the_seeds_choice_when_bound():
    names = set(load_scene(SCENES / "chemical_lab.yaml").objects)
    types = {seed: {n: o.type for n, o in load_scene(SCENES / "chemical_lab.yaml", seed, objects=names).objects.items()}
             for seed in range(10)}
    assert types == {seed: {n: o.type for n, o in load_scene(SCENES / "chemical_lab.yaml", seed).objects.items()}
                     for seed in range(10)}
    assert len({t["blue_beaker"] for t in types.values()}) > 1


def test_json_form_has_the_documented_keys():
    data = load_scene(SCENES / "chemical_lab.yaml", 1).to_dict()
    assert {"objects", "locations", "fixtures"} <= set(data)
    assert {"name", "category", "material", "location", "pose", "liquid"} <= set(data["objects"][0])


BASE = """\
name: t
robot: kinova_gen3
mount: table
boxes:
  - {name: table, size: [1.0, 1.0, 0.04], position: [0.4, 0.0, -0.02]}
locations:
  - {name: area, surface: table, center: [0.5, 0.0], size: [0.3, 0.3]}
objects:
  - {type: beaker, location: area, position: [0.0, 0.0]}
"""


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("  - {type: beaker,", "  - {colour: red, type: beaker,", r"scene.yaml:9: key 'objects\[0\].colour': unknown key"),
    ("position: [0.0, 0.0]}", "position: [0.0, zero]}", r"key 'objects\[0\].position\[1\]': expected a number"),
    ("{type: beaker,", "{type: teapot,", r"no mesh for object type 'teapot' in the catalogue; known: beaker"),
    ("location: area,", "location: kitchen,", r"unknown location 'kitchen'; known: area"),
    ("surface: table,", "surface: desk,", r"scene.yaml:7: key 'locations\[0\].surface': unknown fixture 'desk'"),
    ("mount: table", "mount: floor", r"key 'mount': unknown fixture 'floor'"),
    ("robot: kinova_gen3", "robot: ur5", r"unknown robot 'ur5'; known: kinova_gen3"),
    ("position: [0.0, 0.0]}", "position: [0.0, 0.0], liquid: {teal: 10}}", r"unknown liquid colour 'teal'"),
    ("position: [0.0, 0.0]}", "position: [0.0, 0.0], liquid: {blue: 900}}", r"exceeds the capacity of 'beaker'"),
    ("name: t\n", "", r"key 'name': missing required key"),
])
def test_bad_scene_files_name_the_key(write_scene, old, new, expected):
    path = write_scene(BASE.replace(old, new))
    with pytest.raises(SceneError, match=expected):
        load_scene(path)


def test_overlapping_objects_are_reported(write_scene):
    path = write_scene(BASE + "  - {type: mug, location: area, position: [0.02, 0.0]}\n")
    with pytest.raises(SceneError, match="objects overlap"):
        load_scene(path)


def test_yaml_syntax_and_missing_file(write_scene, tmp_path):
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_scene(write_scene(BASE + "  - {type: [\n"))
    with pytest.raises(ConfigError, match="file not found"):
        load_scene(tmp_path / "none.yaml")


def test_duplicate_types_get_numbered_names(write_scene):
    scene = load_scene(write_scene(BASE + "  - {type: beaker, location: area, position: [0.1, 0.1]}\n"))
    assert list(scene.objects) == ["beaker", "beaker_2"]
    np.testing.assert_allclose(scene.objects["beaker_2"].T_world_object[:2, 3], [0.6, 0.1])


def test_a_fixtures_bounding_box_corners():
    import numpy as np

    from delta_bt import geometry as geo
    from delta_bt.world.scene import Fixture

    cylinder = Fixture("c", "cylinder", (0.05, 0.2), geo.transform(geo.rot_z(0.3), (0.5, 0.0, 0.1)), (1, 1, 1, 1), True)
    assert cylinder.box_size == (0.1, 0.1, 0.2)
    corners = cylinder.corners()
    assert corners.shape == (8, 3)
    np.testing.assert_allclose(corners.mean(axis=0), [0.5, 0.0, 0.1], atol=1e-12)
    np.testing.assert_allclose([corners[:, 2].min(), corners[:, 2].max()], [0.0, 0.2], atol=1e-12)


def test_a_location_contains_a_point_within_its_rectangle_grown_by_a_margin():
    turned = Location("area", "table", (0.6, 0.0), (0.36, 0.2), np.pi / 2, 0.0)  # 0.2 m along x now
    assert turned.contains(np.array([0.69, 0.17])) and not turned.contains(np.array([0.71, 0.0]))
    assert turned.contains(np.array([0.71, 0.0]), margin=0.02) and not turned.contains(np.array([0.73, 0.0]), 0.02)
