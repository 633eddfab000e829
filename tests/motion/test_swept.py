"""Certified straight motions (motion/swept.py and MotionChecker.segment_free): the bounds by hand
on a two-link arm, then against a dense check in the shipped scenes."""

import numpy as np
import pytest
from helpers import SCENES

from delta_bt import geometry as geo
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.swept import motion_bounds, pair_masks, pair_steps, probes, reach_bounds, travel_step
from delta_bt.sim.cloud import object_cloud
from delta_bt.world.collision_map import CollisionMap, build_map
from delta_bt.world.robot_model import RobotModel
from delta_bt.world.scene import Fixture, load_scene

#: Two links turning about z: the elbow 0.3 m out along x, a sphere of 5 cm radius 0.2 m beyond it.
TWO_LINKS = """<robot name="two">
  <link name="base"/>
  <link name="upper">
    <collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry></collision></link>
  <link name="lower"><collision><origin xyz="0.2 0 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
</robot>"""


@pytest.fixture()
def two_links(tmp_path):
    path = tmp_path / "two.urdf"
    path.write_text(TWO_LINKS)
    model = RobotModel(path)
    bodies = [(s.link, s.T_link_shape, r) for s, r in zip(model.shapes, (np.linalg.norm([0.15, 0.02, 0.02]), 0.05))]
    return model, bodies


def test_reach_is_the_chain_of_offsets_from_each_joint_to_the_body(two_links):
    model, bodies = two_links
    reach = reach_bounds(model, ["shoulder", "elbow"], bodies)
    upper_radius = np.linalg.norm([0.15, 0.02, 0.02])
    # the box: 0.15 m to its centre plus its radius, moved by the shoulder only
    assert reach[0] == pytest.approx([0.15 + upper_radius, 0.0])
    # the sphere: 0.2 + 0.05 from the elbow, and the 0.3 m upper link on top from the shoulder
    assert reach[1] == pytest.approx([0.55, 0.25])


def test_motion_bounds_by_hand_on_the_stretched_arm(two_links):
    model, bodies = two_links
    reach = reach_bounds(model, ["shoulder", "elbow"], bodies)
    centres = np.array([[0.15, 0.0, 0.0], [0.5, 0.0, 0.0]])  # both joints at 0
    origins, axes = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.0]] * 2)
    W, V = motion_bounds(centres, np.array([reach[0, 0] - 0.15, 0.05]), origins, axes, reach, np.array([0.1, 0.2]))
    # the sphere: 0.55 m from the shoulder's axis turning 0.1, 0.25 m from the elbow's turning 0.2
    assert W[1] == pytest.approx([0.055, 0.05])
    # as the elbow turns, the sphere's distance from the shoulder's axis grows at most 0.25 * 0.2
    assert V[1] == pytest.approx([0.1 * 0.25 * 0.2, 0.0])
    assert W[0, 1] == 0.0 and V[0, 1] == 0.0  # the elbow does not move the upper link


def test_travel_step_solves_the_bound_for_the_clearance():
    # linear only: 0.1 m of room at 0.1 m per unit: the whole segment
    assert travel_step(np.array([0.1]), np.array([0.1]), np.array([0.0]))[0] == pytest.approx(1.0)
    # 0.1 t + 0.2 t^2 / 2 = 0.02  ->  t = 0.1298...
    t = travel_step(np.array([0.02]), np.array([0.1]), np.array([0.2]))[0]
    assert 0.1 * t + 0.1 * t * t == pytest.approx(0.02)
    assert travel_step(np.array([0.02]), np.array([0.0]), np.array([0.0]))[0] == np.inf  # nothing moves
    assert travel_step(np.array([0.0]), np.array([0.1]), np.array([0.0]))[0] == 0.0  # touching


def test_a_pair_moves_only_by_the_joints_between_its_bodies(two_links):
    model, bodies = two_links
    reach = reach_bounds(model, ["shoulder", "elbow"], bodies)
    first, second = pair_masks(reach, np.array([[0, 1], [1, -1]]))
    # the box and the sphere: both on the shoulder, only the elbow moves the sphere relative to the box
    assert first[0].tolist() == [False, False] and second[0].tolist() == [False, True]
    # the sphere against the static base: both joints
    assert first[1].tolist() == [True, True] and second[1].tolist() == [False, False]
    W = np.array([[0.03, 0.0], [0.055, 0.05]])
    V = np.zeros_like(W)
    # 2 cm between box and sphere, closing at 0.05 m per unit at most: 0.4 of the segment; 1 m from
    # the base, the sphere moving 0.105 m per unit
    steps = pair_steps(np.array([0.02, 1.0]), W, V, np.array([[0, 1], [1, -1]]), (first, second))
    assert steps == pytest.approx([0.4, 1.0 / 0.105])


def test_probes_take_the_middle_first_then_the_halves():
    assert probes(0.2, 0.25) == []
    assert probes(1.0, 0.25) == [0.4, 0.2, 0.6, 0.8]
    assert sorted(probes(2.0, 0.25)) == pytest.approx(np.arange(1, 9) / 9)


def test_a_wall_thinner_than_the_discrete_steps_blocks_the_segment(robot):
    q0 = robot.named("home")
    q1 = q0 + [0.4, 0, 0, 0, 0, 0, 0]
    coarse = q0 + np.linspace(0.0, 1.0, 10)[:, None] * (q1 - q0)  # 0.044 rad apart: 2.6 cm of the tool's travel
    # a 1 mm wall across the tool's way, where the gripper passes between two coarse states
    middle = (coarse[4] + coarse[5]) / 2
    T = robot.tool_pose(middle)
    way = np.cross([0.0, 0.0, 1.0], T[:3, 3])  # the tool's direction as the base turns
    way /= np.linalg.norm(way)
    R = np.column_stack([way, np.cross([0.0, 0.0, 1.0], way), [0.0, 0.0, 1.0]])
    wall = Fixture("wall", "box", (0.001, 0.06, 0.06), geo.transform(R, T[:3, 3]), (1, 1, 1, 1), False)
    checker = MotionChecker(robot, CollisionMap((), (wall,)), 0.05)
    assert checker.first_invalid(coarse) is None  # every coarse state is clear of it
    assert not checker.segment_free(q0, q1)
    assert not _dense_free(checker, q0, q1)
    result = plan_joint_path(checker, q0, q1, GlobalPlannerConfig(time_budget_s=0.5))
    assert not result.ok or len(result.path) > 2  # never the straight way through


def _dense_free(checker, a, b, step=0.001 / 1.2):
    count = max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1)
    return checker.first_invalid(a + np.linspace(0.0, 1.0, count)[:, None] * (b - a)) is None


@pytest.mark.parametrize(("scene_name", "holding"), [("tight_shelf", False), ("grocery_stocking", False),
                                                     ("grocery_stocking", True)])
def test_certified_segments_agree_with_a_dense_check(robot, catalogue, scene_name, holding):
    scene = load_scene(SCENES / f"{scene_name}.yaml", 3)
    cmap = build_map(object_cloud(scene.objects, seed=3), 0.02, tuple(scene.fixtures.values()))
    tool = robot.tool_pose(robot.named("home"))
    T_tool_object = geo.invert(tool) @ geo.transform(t=tool[:3, 3] - [0.0, 0.0, 0.2])  # a bottle held upright
    # holding a mesh: its distances start from its box (a cheap lower bound), the mesh's only where the box touches
    checker = MotionChecker(robot, cmap, 0.08, held=(catalogue["glass_bottle"], T_tool_object) if holding else None,
                            target=(catalogue["cola_bottle"], scene.objects[next(iter(scene.objects))].T_world_object)
                            if holding else None)
    rng = np.random.default_rng(7)
    home, tried, blocked = robot.named("home"), 0, 0
    while tried < 12:
        a = np.clip(home + rng.normal(0.0, 0.4, 7), robot.lower, robot.upper)
        b = np.clip(a + rng.normal(0.0, 0.6, 7), robot.lower, robot.upper)
        if not checker.valid(a):
            continue
        tried += 1
        free = checker.segment_free(a, b)
        assert free == _dense_free(checker, a, b), (a.tolist(), b.tolist())
        blocked += not free
    assert 0 < blocked < tried  # both kinds were seen


def test_a_planned_path_passes_a_dense_check_between_its_states(robot):
    scene = load_scene(SCENES / "tight_shelf.yaml", 3)
    checker = MotionChecker(robot, build_map(object_cloud(scene.objects, seed=3), 0.02, tuple(scene.fixtures.values())),
                            0.08)
    target = scene.objects[next(iter(scene.objects))].T_world_object[:3, 3]
    from delta_bt.motion.ik import ToolIK

    R = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    q_goal = ToolIK(robot).solve(geo.transform(R, target + [-0.15, 0.0, 0.08]), robot.named("home"))
    result = plan_joint_path(checker, robot.named("home"), q_goal, GlobalPlannerConfig(seed=3))
    assert result.ok
    assert all(_dense_free(checker, a, b) for a, b in zip(result.path[:-1], result.path[1:]))
