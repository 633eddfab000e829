import numpy as np
import pytest
from helpers import SCENES

from delta_bt import geometry as geo
from delta_bt.sim.cloud import object_cloud
from delta_bt.world.collision_map import behind_fixtures, build_map, near_object, remove_cylinder, seen_through
from delta_bt.world.scene import Fixture, load_scene


def test_a_filled_block_merges_into_one_box():
    g = np.arange(0.005, 0.1, 0.01)
    points = np.array(np.meshgrid(g, g[:5], g[:3], indexing="ij")).reshape(3, -1).T  # 10 x 5 x 3 cells of 1 cm
    cmap = build_map(points, voxel=0.01)
    assert len(cmap.boxes) == 1
    np.testing.assert_allclose(cmap.boxes[0].size, [0.1, 0.05, 0.03], atol=1e-9)
    np.testing.assert_allclose(cmap.boxes[0].center, [0.05, 0.025, 0.015], atol=1e-9)


def test_boxes_cover_every_point_and_voxel_size_is_configurable():
    scene = load_scene(SCENES / "chemical_lab.yaml")
    cloud = object_cloud(scene.objects)
    for voxel in (0.01, 0.02, 0.04):
        cmap = build_map(cloud, voxel=voxel)
        assert cmap.occupied(cloud).all()
        assert 0 < len(cmap.boxes) < len(np.unique(np.floor(cloud / voxel), axis=0))  # merged
        assert all(max(b.size) <= 0.5 for b in cmap.boxes)
    coarse, fine = build_map(cloud, voxel=0.04), build_map(cloud, voxel=0.01)
    assert len(coarse.boxes) < len(fine.boxes)


def test_removing_the_target_frees_its_space():
    scene = load_scene(SCENES / "chemical_lab.yaml")
    cloud = object_cloud(scene.objects)
    target = scene.objects["cylinder"]
    centre = target.T_world_object[:3, 3] + [0.0, 0.0, 0.1]
    assert build_map(cloud).occupied(centre[None] + [0.02, 0, 0]).any()
    kept = remove_cylinder(cloud, target.T_world_object[:2, 3], target.model.footprint_radius + 0.005, (-0.01, 0.3))
    cmap = build_map(kept)
    assert not cmap.occupied(np.array([centre + [0.019, 0.0, 0.0], centre - [0.019, 0.0, 0.0]])).any()
    assert cmap.occupied(object_cloud({"blue_beaker": scene.objects["blue_beaker"]})).all()


def test_bad_voxel_and_empty_cloud():
    with pytest.raises(ValueError):
        build_map(np.zeros((3, 3)), voxel=0.0)
    assert build_map(np.zeros((0, 3))).boxes == ()


def test_points_the_camera_could_only_see_through_a_known_box_are_behind_it():
    # a 2 cm board at x = 0.5 (0.49-0.51), the camera at the origin looking along x
    board = Fixture("board", "box", (0.02, 0.4, 0.4), geo.transform(t=[0.5, 0.0, 0.0]), (1, 1, 1, 1), False)
    points = np.array([[0.3, 0.0, 0.0],     # in front of it
                       [0.49, 0.0, 0.0],    # on its front face
                       [0.495, 0.0, 0.0],   # 5 mm into it: depth noise
                       [0.7, 0.0, 0.0],     # behind it
                       [0.7, 0.5, 0.0],     # beside it, its ray passes the board
                       [-0.7, 0.0, 0.0]])   # behind the camera
    behind = behind_fixtures(points, np.zeros(3), [board], margin=0.01)
    assert behind.tolist() == [False, False, False, True, False, False]
    # a point 5 cm behind the board seen through it at a slant is behind too; a depth error (margin)
    # larger than its distance from the board (6 cm along the ray) lets it be; so does a ray that
    # runs less than ``through`` inside the board (grazing its edge)
    slanted = np.array([[0.55, 0.1, 0.0]])
    assert behind_fixtures(slanted, np.zeros(3), [board], margin=0.01).tolist() == [True]
    assert behind_fixtures(slanted, np.zeros(3), [board], margin=0.07).tolist() == [False]
    assert behind_fixtures(slanted, np.zeros(3), [board], margin=0.01, through=0.03).tolist() == [False]


def test_a_glass_objects_points_are_found_along_the_rays_that_saw_it():
    # a camera at the origin, 0.4 m up, a glass of radius 4 cm standing at x = 0.5 on the table
    eye = np.array([0.0, 0.0, 0.4])
    centre, radius, heights = np.array([0.5, 0.0]), 0.04, (0.0, 0.12)
    target = np.array([0.5, 0.0, 0.06])  # the glass's axis at mid-height
    ray = (target - eye) / np.linalg.norm(target - eye)
    crossing = float(np.linalg.norm(target - eye))
    points = np.array([
        eye + ray * (crossing - 0.04 - 0.05),  # 5 cm in front of the glass, on a ray through it: its own
        eye + ray * (crossing - 0.04 - 0.08),  # 8 cm in front: beyond the 6 cm allowed
        eye + ray * (crossing + 0.04 + 0.02),  # 2 cm behind it: its own
        eye + ray * (crossing + 0.04 + 0.05),  # 5 cm behind: something seen through it
        [0.5, 0.09, 0.06],  # beside it, 9 cm from its axis: a neighbour's
    ])
    eyes = np.tile(eye, (len(points), 1))
    own = seen_through(points, eyes, centre, radius, heights, near=0.06, far=0.025)
    assert own.tolist() == [True, False, True, False, False]
    # a ray passing above the glass's top sees nothing of it
    above = eye + (np.array([0.5, 0.0, 0.2]) - eye) * 0.8
    assert not seen_through(above[None], eye[None], centre, radius, heights, near=0.06, far=0.025)[0]


def test_a_ray_over_a_glass_rim_that_crosses_its_far_wall_sees_through_it():
    # the same glass; a ray that passes 5 mm above its top over the axis (z = 0.125 there)
    # descends 0.275 m in 0.5 m: 4 cm on it meets the far wall 22 mm lower, below the rim
    eye = np.array([0.0, 0.0, 0.4])
    centre, radius, heights = np.array([0.5, 0.0]), 0.04, (0.0, 0.12)
    over_axis = np.array([0.5, 0.0, 0.125])
    ray = (over_axis - eye) / np.linalg.norm(over_axis - eye)
    # where the ray leaves the cylinder: horizontally 4 cm past the axis (the slope is 0.55)
    leave = float(np.linalg.norm(over_axis - eye)) + 0.04 / float(np.hypot(ray[0], ray[1]))
    points = np.array([eye + ray * (leave + 0.06), eye + ray * (leave + 0.09)])  # 6 and 9 cm beyond the wall
    own = seen_through(points, np.tile(eye, (2, 1)), centre, radius, heights, near=0.06, far=0.075)
    assert own.tolist() == [True, False]
    # a camera looking straight down the axis sees through the glass's whole height
    down = np.array([[0.5, 0.0, 0.4]])
    assert seen_through(np.array([[0.5, 0.0, 0.05]]), down, centre, radius, heights, near=0.06, far=0.0)[0]


def test_points_near_an_object_follow_its_frame_as_it_tilts():
    upright = geo.transform(t=(0.5, 0.0, 0.1))
    points = np.array([[0.5 + 0.033 + 0.025, 0.0, 0.2],   # 25 mm off the side of a 33 mm radius
                       [0.5 + 0.033 + 0.035, 0.0, 0.2],   # 35 mm off
                       [0.5, 0.0, 0.1 + 0.2 + 0.02],      # 20 mm over its top
                       [0.5, 0.0, 0.1 - 0.04]])           # 40 mm under its foot
    assert near_object(points, upright, 0.033, 0.2, 0.03).tolist() == [True, False, True, False]
    tipped = upright @ geo.transform(geo.rot_y(np.pi / 2))  # lying along +x: its top is at x = 0.7
    assert near_object(np.array([[0.72, 0.0, 0.1], [0.5, 0.0, 0.19]]), tipped, 0.033, 0.2, 0.03).tolist() == [
        True, False]


def test_a_stray_reading_seen_again_in_more_frames_is_not_a_surface():
    stray = np.array([[0.304, 0.333, 0.085]] * 4 + [[0.304, 0.338, 0.080], [0.302, 0.325, 0.095]])  # 3 cells
    assert build_map(stray, 0.02, min_points=4).boxes == ()
    # a patch of a surface, 1 cm square in 2.5 mm steps, in one voxel: 4 of its 5 mm cells
    u, v = np.meshgrid(np.arange(4) * 0.0025, np.arange(4) * 0.0025)
    patch = np.column_stack([0.401 + u.ravel(), 0.201 + v.ravel(), np.full(16, 0.051)])
    occupied = build_map(patch, 0.02, min_points=4)
    assert len(occupied.boxes) == 1 and occupied.occupied(np.array([[0.41, 0.21, 0.05]]))[0]
