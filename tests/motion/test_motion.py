import itertools

import numpy as np
import pytest
from helpers import OPEN_TABLE, SCENE_NAMES, SCENES

from delta_bt import geometry as geo
from delta_bt.eval.bench_motion import look_at, side_pick_demo
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.ik import ToolIK
from delta_bt.motion.last_inch import LastInchPlanner
from delta_bt.motion.timing import DEFAULT_ACCELERATION, simplify_path, time_parameterize
from delta_bt.motion.validate import validate
from delta_bt.sim.cloud import object_cloud
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.skills import shaping
from delta_bt.skills.retarget import retarget
from delta_bt.skills.shaping import PerturbationSchedule
from delta_bt.types import JointTrajectory
from delta_bt.world.collision_map import Box, CollisionMap, build_map
from delta_bt.world.scene import load_scene


@pytest.fixture(scope="module")
def ik(robot):
    return ToolIK(robot)


def test_ik_converges_and_keeps_joint_limits_at_every_step(robot, ik):
    target = robot.tool_pose(np.array([0.3, 0.5, 3.0, -2.0, 0.2, 1.0, 1.2]))
    for name, value in zip(robot.config.arm_joints, robot.named("home")):
        ik.wrapper.set_joint(name, float(value))
    ik.task.T_world_frame = target
    for _ in range(300):
        ik.wrapper.update_kinematics()
        ik.solver.solve(True)
        q = np.array([ik.wrapper.get_joint(n) for n in robot.config.arm_joints])
        assert robot.within_limits(q, tol=1e-9)
    err_t, err_r = geo.pose_distance(robot.tool_pose(q), target)
    assert err_t < 1e-4 and err_r < 1e-3


def test_ik_prefers_the_solution_nearest_the_seed(robot, ik):
    q_known = np.array([0.1, 0.6, 3.1, -1.9, 0.1, 1.1, 1.5])
    q = ik.solve(robot.tool_pose(q_known), q_known + 0.05)
    np.testing.assert_allclose(q, q_known, atol=1e-2)


def _query(scene, robot, ik, name):
    target = scene.objects[name]
    lo, hi = target.model.spec.grasp_band
    point = target.T_world_object[:3, 3] + [0.0, 0.0, (lo + hi) / 2]
    view = look_at(point + [-0.2, 0.0, 0.2], point)
    waypoints = retarget(target.T_world_object, side_pick_demo((lo + hi) / 2), view, symmetric=True)
    q_view = ik.solve(view, robot.named("home"))
    return target, view, q_view, ik.solve(waypoints[0], q_view)


def _swept_contacts(sim, trajectory, step=0.005):
    """Independent check: the simulator's exact meshes, every state at most 5 mm apart for any link."""
    P = trajectory.positions
    found = []
    for a, b in itertools.pairwise(P):
        poses_a, poses_b = sim.robot.link_poses(a, sim.gripper_width()), sim.robot.link_poses(b, sim.gripper_width())
        move = max(np.linalg.norm(poses_a[k][:3, 3] - poses_b[k][:3, 3]) for k in poses_a)
        n = max(1, int(np.ceil(move / step)) * 2)  # link origins; shapes reach ~2x further from them
        for s in np.linspace(0.0, 1.0, n + 1)[1:]:
            found += sim.contacts(a + s * (b - a))
    return found


@pytest.mark.parametrize("scene_name", SCENE_NAMES)
def test_planned_paths_are_collision_free_by_an_independent_check(robot, ik, scene_name):
    scene = load_scene(SCENES / f"{scene_name}.yaml", 3)
    cmap = build_map(object_cloud(scene.objects), 0.02, tuple(scene.fixtures.values()))
    name = next(iter(scene.objects))
    target, _, _, q_goal = _query(scene, robot, ik, name)
    width = 2 * target.model.footprint_radius + 0.008
    checker = MotionChecker(robot, cmap, width)
    result = plan_joint_path(checker, robot.named("home"), q_goal, GlobalPlannerConfig(time_budget_s=5.0))
    assert result.ok, result.reason
    trajectory = time_parameterize(result.path, robot.velocity_limits)
    assert validate(trajectory, checker, robot.named("home")) == []
    sim = KinematicSimulator(scene)
    sim.open_gripper(width)
    assert _swept_contacts(sim, trajectory) == []
    assert sim.execute(trajectory).completed


def test_timing_respects_velocity_and_acceleration_limits(robot):
    path = np.array([robot.named("home"), robot.named("home") + 0.8, robot.named("home") - 0.3])
    trajectory = time_parameterize(path, robot.velocity_limits)
    v = np.diff(trajectory.positions, axis=0) / np.diff(trajectory.times)[:, None]
    assert np.all(np.abs(v) <= robot.velocity_limits * 0.9 + 1e-9)
    a = np.diff(v, axis=0) / np.diff(trajectory.times)[1:, None]
    assert np.abs(a).max() <= DEFAULT_ACCELERATION * 1.05
    np.testing.assert_allclose(trajectory.positions[[0, -1]], path[[0, -1]], atol=1e-12)


def test_simplify_keeps_corners_and_drops_collinear_points():
    line = np.linspace(0.0, 1.0, 11)[:, None] * np.ones((1, 3))
    assert len(simplify_path(line)) == 2
    corner = np.vstack([line, line[-1] + np.linspace(0.0, 1.0, 6)[1:, None] * [1.0, -1.0, 0.0]])
    kept = simplify_path(corner)
    assert len(kept) == 3 and np.allclose(kept[1], line[-1])


@pytest.fixture(scope="module")
def wall_checker(robot):
    box = Box((0.6, 0.0, 0.3), (0.05, 0.6, 0.6))
    return MotionChecker(robot, CollisionMap((box,)), 0.05), robot.named("retract")


class TestValidation:
    def test_a_good_trajectory_passes(self, robot, wall_checker):
        checker, q0 = wall_checker
        traj = time_parameterize(np.array([q0, q0 + [0.3, 0, 0, 0, 0, 0, 0]]), robot.velocity_limits)
        assert validate(traj, checker, q0) == []

    @pytest.mark.parametrize("kind", ["start", "position", "velocity", "acceleration", "collision"])
    def test_each_kind_of_bad_trajectory_is_rejected(self, robot, wall_checker, kind):
        checker, q0 = wall_checker
        q1 = q0 + [0.3, 0, 0, 0, 0, 0, 0]
        if kind == "start":
            traj, current = time_parameterize(np.array([q0, q1]), robot.velocity_limits), q0 + 0.02
        elif kind == "position":
            q_out = q0.copy()
            q_out[1] = 2.5
            traj, current = JointTrajectory([0.0, 20.0], [q0, q_out]), q0
        elif kind == "velocity":
            traj, current = JointTrajectory([0.0, 0.1], [q0, q1]), q0
        elif kind == "acceleration":
            t = np.array([0.0, 0.02, 0.04, 1.0])  # 0 to 0.75 rad/s within 20 ms: 37 rad/s^2
            traj, current = JointTrajectory(t, [q0, q0, q0 + [0.015, 0, 0, 0, 0, 0, 0], q1]), q0
        else:
            home = robot.named("home")
            traj = time_parameterize(np.array([q0, home]), robot.velocity_limits)
            current = q0
        kinds = {v.kind for v in validate(traj, checker, current)}
        assert kind in kinds


def test_a_carried_container_tilted_past_its_carry_tilt_is_rejected(robot, catalogue):
    q0 = robot.named("retract")
    T_tool = robot.tool_pose(q0)
    T_tool_object = geo.invert(T_tool) @ geo.transform(t=T_tool[:3, 3] - [0.0, 0.0, 0.2])  # held upright
    held = (catalogue["beaker"], T_tool_object)
    carried = MotionChecker(robot, CollisionMap(()), 0.07, held=held, carry_tilt=np.radians(20.0))
    free = MotionChecker(robot, CollisionMap(()), 0.07, held=held)
    q1 = q0 + [0, 0, 0, 0, 0, 0.6, 0]  # the wrist bends: the container tips 34 degrees
    assert np.degrees(carried.held_tilt(q1)) == pytest.approx(34.4, abs=1.0)
    assert carried.valid(q0) and not carried.valid(q1) and free.valid(q1)
    traj = time_parameterize(np.array([q0, q1]), robot.velocity_limits)
    problems = validate(traj, carried, q0)
    assert [p.kind for p in problems] == ["tilt"]
    assert 0.0 < problems[0].index < traj.times[-1]  # where it passes 20 degrees, on the way
    assert validate(traj, free, q0) == []


def test_perturbation_retry_succeeds_where_the_estimated_pose_is_infeasible(robot, ik, tmp_path):
    path = tmp_path / "open_table.yaml"
    path.write_text(OPEN_TABLE)
    scene = load_scene(path)
    target = scene.objects["beaker"]
    lo, hi = target.model.spec.grasp_band
    h = (lo + hi) / 2
    width = 2 * target.model.footprint_radius + 0.03
    centre = target.T_world_object[:3, 3]
    # A block where the bottom of the left finger ends up for the estimated pose (the pads span
    # +-10 mm about the grasp height; the approach comes from above): grasping 10 mm higher clears it.
    post = Box((centre[0], centre[1] + width / 2 + 0.005, h - 0.0175), (0.03, 0.014, 0.025))
    cmap = CollisionMap((post,), tuple(scene.fixtures.values()))
    point = centre + [0.0, 0.0, h]
    view = look_at(point + [-0.2, 0.0, 0.2], point)
    q_view = ik.solve(view, robot.named("home"))
    planner = LastInchPlanner(robot, cmap, width, target=(target.model, target.T_world_object))

    def shaped(schedule):
        return shaping.aligned(target.T_world_object, side_pick_demo(h), robot.tool_pose(q_view), schedule,
                               symmetric=target.model.rotationally_symmetric)

    plan = planner.plan(q_view, shaped(PerturbationSchedule()))
    assert plan.ok
    assert plan.attempts[0].offset == (0.0, 0.0, 0.0, 0.0) and plan.attempts[0].stage != "ok"
    assert all(a.reason for a in plan.attempts[:-1]) and plan.attempts[-1].stage == "ok"
    assert plan.attempts[-1].offset != (0.0, 0.0, 0.0, 0.0)
    assert plan.tracking.position_errors[-1] <= 0.001
    # Unperturbed only: it fails, with the reason of the single attempt.
    failed = planner.plan(q_view, shaped(PerturbationSchedule(translations=(), rotations=())))
    assert not failed.ok and len(failed.attempts) == 1 and failed.reason


def test_bench_motion_json(capsys):
    import json

    from delta_bt.cli import main

    assert main(["bench", "motion", "--queries", "2", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["ik_step_us_median"] > 0
    for row in result["scenes"].values():
        assert {"success_rate", "plan_ms_median", "plan_ms_p90", "plan_ms_p99", "final_pos_err_mm_median",
                "final_rot_err_deg_median", "collision_fraction", "approach_rejections"} <= set(row)
        assert row["collision_fraction"] in (0.0, None)
        assert row["approach_rejections"] == 0  # planned paths pass validation
        assert row["executed_rate"] is None or 0.0 <= row["executed_rate"] <= 1.0
        assert isinstance(row["skill_failures"], list) and "skill_plan_ms_median" in row


def test_held_object_is_carried_by_the_checker(robot, catalogue):
    q = robot.named("home")
    tool = robot.tool_pose(q)
    below = tool[:3, 3] - [0.0, 0.0, 0.12]  # under the tool: where a held bottle hangs, not the gripper
    box = Box(tuple(below), (0.1, 0.1, 0.03))  # wider than the bottle: it cuts the bottle's wall
    empty = MotionChecker(robot, CollisionMap((box,)), 0.07)
    assert empty.valid(q)
    T_tool_object = geo.invert(tool) @ geo.transform(t=tool[:3, 3] - [0.0, 0.0, 0.2])  # bottle held upright
    holding = MotionChecker(robot, CollisionMap((box,)), 0.07, held=(catalogue["glass_bottle"], T_tool_object))
    assert not holding.valid(q)
    assert holding.contacts(q)[0].body_a == "held"
