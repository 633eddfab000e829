import numpy as np
import pytest
from helpers import OPEN_TABLE, SCENES
from scripted import ScriptedRobot, side_grasp_pose

from delta_bt import geometry as geo
from delta_bt.errors import SimulationError
from delta_bt.motion.ik import ToolIK
from delta_bt.motion.paths import tool_line
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.types import JointTrajectory
from delta_bt.world.scene import load_scene


@pytest.fixture(scope="module")
def ik(robot):
    return ToolIK(robot)


@pytest.fixture
def table_sim(tmp_path):
    path = tmp_path / "open_table.yaml"
    path.write_text(OPEN_TABLE)
    return KinematicSimulator(load_scene(path))


def script(sim, ik) -> ScriptedRobot:
    return ScriptedRobot(sim, ik)


def test_refuses_trajectories_off_the_start_or_past_limits(table_sim):
    sim = table_sim
    q0 = sim.joint_positions()
    tol = sim.config.execution.start_tolerance
    near = JointTrajectory([0.0, 1.0], [q0 + tol * 0.9, q0])
    far = JointTrajectory([0.0, 1.0], [q0 + tol * 1.1, q0])
    assert sim.execute(near).completed
    result = sim.execute(far)
    assert not result.completed and "from the current joint state" in result.reason

    q_out = q0.copy()
    q_out[1] = 2.45  # joint_2 limit is 2.41
    result = sim.execute(JointTrajectory([0.0, 10.0], [q0, q_out]))
    assert not result.completed and "joint_2 = 2.4500 rad is outside" in result.reason

    limit = sim.robot.velocity_limits[0]
    ok, fast = q0.copy(), q0.copy()
    ok[0] += limit * 0.2 * 1.005
    fast[0] += limit * 0.2 * 1.02
    assert sim.execute(JointTrajectory([0.0, 0.2], [q0, ok])).completed
    result = sim.execute(JointTrajectory([0.0, 0.2], [sim.joint_positions(), sim.joint_positions() + fast - q0]))
    assert not result.completed and "above its 0.8727 rad/s limit" in result.reason
    with pytest.raises(SimulationError, match="6 joints"):
        sim.execute(JointTrajectory([0.0, 1.0], np.zeros((2, 6))))


def test_collision_stops_the_arm_and_knocks_the_object_over(table_sim, ik):
    sim = table_sim
    beaker = sim.object("beaker")
    centre = beaker.T_world_object[:3, 3] + [0.0, 0.0, 0.05]
    start, through = side_grasp_pose(centre + [0.0, 0.15, 0.0]), side_grasp_pose(centre + [0.0, -0.1, 0.0])
    script(sim, ik).move(geo.compose(geo.transform(t=[0.0, 0.0, 0.2]), start))
    script(sim, ik).move(start, line=True)
    q_before = sim.joint_positions()
    trajectory = tool_line(ik, q_before, through)
    q_through = trajectory.positions[-1]
    result = sim.execute(trajectory)
    assert not result.completed and result.contact.body_b == "beaker"
    assert result.stopped_at_s > 0.0
    assert sim.contacts() == [] and not np.allclose(sim.joint_positions(), q_through)
    assert not np.allclose(sim.joint_positions(), q_before)
    assert not beaker.upright and np.degrees(geo.tilt_angle(beaker.T_world_object[:3, :3])) == pytest.approx(90.0)
    assert beaker.liquid.volume_ml == 0.0 and sim.state.spilled_ml == pytest.approx(60.0)
    kinds = [e.kind for e in sim.events]
    assert kinds[-3:] == ["collision", "knocked_over", "spill"]
    # The result says only that the arm stopped: what was spilled is the simulator's to know.
    assert not hasattr(result, "spilled_ml") and result.contact is not None


def test_pick_and_place_on_the_coaster(table_sim, ik):
    sim, bot = table_sim, script(table_sim, ik)
    bot.pick("beaker")
    coaster = sim.scene.fixtures["coaster"]
    bot.place(geo.transform(t=(*coaster.T_world_fixture[:2, 3], coaster.top_z)))
    beaker = sim.object("beaker")
    assert beaker.upright and beaker.location == "coaster"
    assert beaker.T_world_object[2, 3] == pytest.approx(coaster.top_z)
    assert [e.kind for e in sim.events].count("placed") == 1
    assert beaker.liquid.volume_ml == pytest.approx(60.0) and sim.state.spilled_ml == 0.0


def test_pouring_blue_into_yellow_makes_green(table_sim, ik):
    sim, bot = table_sim, script(table_sim, ik)
    bot.pick("beaker")
    bot.pour_into("cup")
    cup, beaker = sim.object("cup"), sim.object("beaker")
    assert sim.liquid_color("cup") == "green"
    assert cup.liquid.volume_ml + beaker.liquid.volume_ml == pytest.approx(120.0)
    assert beaker.liquid.volume_ml < 30.0 and sim.state.spilled_ml == pytest.approx(0.0)
    assert any(e.kind == "pour" and "'cup'" in e.detail for e in sim.events)


def test_pouring_beside_the_opening_spills(table_sim, ik):
    sim, bot = table_sim, script(table_sim, ik)
    bot.pick("beaker")
    cup = sim.object("cup")
    bot.pour_into("cup", aim_offset=(cup.model.rim_outer_radius + 0.01, 0.0))
    assert cup.liquid.volume_ml == pytest.approx(60.0) and sim.liquid_color("cup") == "yellow"
    assert sim.state.spilled_ml > 30.0
    assert any(e.kind == "spill" and "outside any opening" in e.detail for e in sim.events)


def test_overflow_spills_the_excess(table_sim, ik):
    sim, bot = table_sim, script(table_sim, ik)
    cup = sim.object("cup")
    cup.liquid.add({"yellow": cup.model.capacity_ml - 60.0 - 10.0})  # 10 mL of room left
    bot.pick("beaker")
    bot.pour_into("cup")
    assert cup.liquid.volume_ml == pytest.approx(cup.model.capacity_ml)
    assert sim.state.spilled_ml > 0.0 and any("overflowed" in e.detail for e in sim.events)


def test_release_in_the_air_topples_and_spills(table_sim, ik):
    sim, bot = table_sim, script(table_sim, ik)
    bot.pick("beaker")
    assert sim.tool_pose()[2, 3] > 0.2  # lifted to the transit height
    sim.open_gripper(0.08)
    beaker = sim.object("beaker")
    assert not beaker.upright and beaker.liquid.volume_ml == 0.0
    assert any(e.kind == "toppled" and "released" in e.detail for e in sim.events)


def test_opening_in_the_tight_shelf_is_blocked_by_the_dividers(ik):
    sim = KinematicSimulator(load_scene(SCENES / "tight_shelf.yaml"))
    target = sim.scene.role("target")
    q = ik.solve(side_grasp_pose(target.T_world_object[:3, 3] + [0.0, 0.0, 0.05]), sim.joint_positions())
    sim.state.q = q  # teleport for a static check
    sim.state.width = 0.074
    result = sim.open_gripper()
    assert "blocked by 'shelf/divider" in result.reason
    assert 0.074 < result.width < sim.robot.config.gripper.max_width


def test_same_commands_give_the_same_state_and_restore_rewinds(tmp_path, ik):
    path = tmp_path / "open_table.yaml"
    path.write_text(OPEN_TABLE)
    runs = []
    for _ in range(2):
        sim = KinematicSimulator(load_scene(path))
        script(sim, ik).pick("beaker")
        runs.append(sim)
    a, b = runs
    np.testing.assert_array_equal(a.joint_positions(), b.joint_positions())
    for name in a.objects:
        np.testing.assert_array_equal(a.object(name).T_world_object, b.object(name).T_world_object)
    assert a.events == b.events

    snapshot = a.snapshot()
    q_then = a.joint_positions()
    script(a, ik).move(side_grasp_pose(a.tool_pose()[:3, 3] + [0.0, 0.0, 0.05]), line=True)
    a.open_gripper(0.08)  # drops the beaker: it topples
    assert not a.object("beaker").upright
    a.restore(snapshot)
    np.testing.assert_array_equal(a.joint_positions(), q_then)
    assert a.held_object == "beaker" and a.object("beaker").upright
    assert a.events == b.events
    # The restored simulator behaves like the untouched one.
    T = side_grasp_pose(a.tool_pose()[:3, 3] + [0.0, 0.0, 0.02])
    script(a, ik).move(T, line=True)
    script(b, ik).move(T, line=True)
    np.testing.assert_array_equal(a.object("beaker").T_world_object, b.object("beaker").T_world_object)
