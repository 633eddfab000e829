import numpy as np
import pytest
from helpers import SCENE_NAMES, SCENES, horizontal_grasp_pose

from delta_bt import geometry as geo
from delta_bt.motion.ik import ToolIK
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.world.collision import CONTACT_MARGIN
from delta_bt.world.scene import load_scene


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_start_configuration_is_collision_free(name):
    for seed in (None, 0, 1):
        sim = KinematicSimulator(load_scene(SCENES / f"{name}.yaml", seed))
        assert sim.contacts(first_only=False) == []


@pytest.fixture(scope="module")
def shelf_sim():
    return KinematicSimulator(load_scene(SCENES / "tight_shelf.yaml"))


@pytest.fixture(scope="module")
def ik(robot):
    return ToolIK(robot)


def test_tool_pushed_into_the_table_collides(shelf_sim, ik):
    down = np.column_stack([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])  # tool z pointing down
    T = geo.transform(down, [0.5, -0.35, 0.03])
    q_free = ik.solve(T, shelf_sim.joint_positions())
    assert shelf_sim.contacts(q_free, 0.08) == []
    T[2, 3] = 0.005  # fingertips 15 mm past the tool frame: 10 mm into the table
    q_hit = ik.solve(T, q_free)
    contacts = shelf_sim.contacts(q_hit, 0.08, first_only=False)
    assert {c.body_b for c in contacts} == {"table"}
    assert {c.body_a for c in contacts} <= {"finger_left_link", "finger_right_link"}


def test_grasp_pose_inside_the_tight_compartment_is_free_but_a_wider_opening_hits_a_divider(shelf_sim, ik):
    target = shelf_sim.scene.role("target")
    T = horizontal_grasp_pose(target.T_world_object[:3, 3] + [0.0, 0.0, 0.05])
    q = ik.solve(T, shelf_sim.joint_positions())
    assert shelf_sim.contacts(q, 0.076) == []
    hits = {c.body_b for c in shelf_sim.contacts(q, 0.1, first_only=False)}
    assert hits & {"shelf/divider_1", "shelf/divider_2"}


def test_self_collision_is_detected(robot, shelf_sim):
    # Fold the elbow fully and turn the wrist back onto the upper arm.
    q = np.array([0.0, 0.0, 0.0, 2.6, 0.0, 2.2, 0.0])
    contacts = shelf_sim.contacts(q, 0.05, first_only=False)
    pairs = {frozenset((c.body_a, c.body_b)) for c in contacts}
    assert pairs & {frozenset(p) for p in robot.config.collision_pairs}


def test_resting_objects_touch_nothing_but_sinking_into_the_support_does(shelf_sim):
    target = shelf_sim.scene.role("target")
    T = target.T_world_object.copy()
    assert shelf_sim.collision.object_contacts(target.name, T) == []
    T[2, 3] -= CONTACT_MARGIN * 0.5
    assert shelf_sim.collision.object_contacts(target.name, T) == []
    T[2, 3] -= CONTACT_MARGIN * 1.5
    assert [c.body_b for c in shelf_sim.collision.object_contacts(target.name, T)] == ["shelf/bottom"]


def test_objects_interpenetrating_each_other_are_found(shelf_sim):
    target = shelf_sim.scene.role("target")
    juice = shelf_sim.object("juice_bottle").T_world_object
    T = geo.transform(np.eye(3), juice[:3, 3] + [0.0, -0.05, 0.0])
    assert "juice_bottle" in {c.body_b for c in shelf_sim.collision.object_contacts(target.name, T)}
