"""``delta-bt bench motion``: global planning, IK and last-inch tracking over seeded queries.

A query (per scene and seed): pick one of the scene's objects with a side-grasp demonstration.
The robot views the object from an oblique pose; the demonstration is retargeted from there
(symmetric objects face the robot); IK gives the trajectory's start. Reachable queries (IK
converges to a collision-free start) are planned from the home configuration with OMPL,
tracked with the QP IK, validated, and executed in the simulator, which reports any collision.
``approach_rejections`` counts the global planner's own paths that validation rejected: each of
its segments is certified collision-free whole (:mod:`delta_bt.motion.swept`), so none should be.
The collision map is the scene's ground-truth object cloud (SIMULATION) voxelised at 2 cm plus
the fixtures; the grasped object is checked as its mesh in the last inch.

Those raw figures take the demonstration as it is. The same reachable query is then planned as
the pick skill plans it, :class:`delta_bt.motion.last_inch.LastInchPlanner` with its grasp
policies (facing the base, the entry laid along the walls, the fingers centred in their
corridor, the perturbation and side retries), and executed in the simulator: ``executed_rate`` is
the share of reachable queries whose motion was planned, validated and executed without a
collision, ``skill_failures`` says why the others were not.
"""

from __future__ import annotations

import time

import numpy as np

from delta_bt import config
from delta_bt import geometry as geo
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.corridor import GraspCorridor
from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path
from delta_bt.motion.ik import IKError, ToolIK
from delta_bt.motion.last_inch import LastInchPlanner
from delta_bt.motion.timing import simplify_path, time_parameterize
from delta_bt.motion.tracking import Tracker
from delta_bt.motion.validate import validate
from delta_bt.sim.cloud import object_cloud
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.skills import grasping
from delta_bt.skills.retarget import retarget
from delta_bt.skills.shaping import PerturbationSchedule
from delta_bt.world.collision_map import build_map, remove_cylinder
from delta_bt.world.robot_config import Robot
from delta_bt.world.scene import PlacedObject, load_scene

SCENES = ("tight_shelf", "chemical_lab", "grocery_stocking")

#: Tool orientation of a side grasp: approach along world +x, fingers closing along world y, tool x down.
R_SIDE_GRASP = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def side_pick_demo(height: float, distance: float = 0.12, samples: int = 13) -> np.ndarray:
    """A side-grasp approach in the object frame: ``distance`` (m) along -x to the axis at ``height``."""
    T = np.repeat(np.eye(4)[None], samples, axis=0)
    T[:, :3, :3] = R_SIDE_GRASP
    T[:, :3, 3] = np.column_stack([-distance * np.linspace(1.0, 0.0, samples), np.zeros(samples),
                                   np.full(samples, height)])
    return T


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Tool pose at ``eye`` (m) with its z axis (the camera's view) towards ``target``, tool y horizontal."""
    z = target - eye
    z = z / np.linalg.norm(z)
    y = np.array([0.0, 1.0, 0.0]) - z * z[1]
    y /= np.linalg.norm(y)
    return geo.transform(np.column_stack([np.cross(y, z), y, z]), eye)


def _grasp_height(obj: PlacedObject) -> float:
    lo, hi = obj.model.spec.grasp_band
    return (lo + hi) / 2


def _percentile(values: list[float], q: float) -> float | None:
    return round(float(np.percentile(values, q)), 3) if values else None


def run(queries: int = 100, seed: int = 0, time_budget_s: float = 1.0) -> dict:
    """Run the benchmark; returns the JSON-ready figures."""
    robot = Robot(config.CONFIG_ROOT / "robots" / "kinova_gen3")
    ik = ToolIK(robot)
    ik_times = []
    home = robot.named("home")
    rng = np.random.default_rng(seed)
    for _ in range(300):  # one QP step of the IK, no collision constraint
        for name, value in zip(robot.config.arm_joints, home + rng.normal(0.0, 0.05, robot.dof)):
            ik.wrapper.set_joint(name, float(value))
        ik.task.T_world_frame = robot.tool_pose(home)
        ik.wrapper.update_kinematics()
        t0 = time.perf_counter()
        ik.wrapper.update_kinematics()
        ik.solver.solve(True)
        ik_times.append(time.perf_counter() - t0)
    result = {"ik_step_us_median": round(float(np.median(ik_times)) * 1e6, 2), "scenes": {}}
    planner_config = GlobalPlannerConfig(time_budget_s=time_budget_s, seed=seed)
    for scene_name in SCENES:
        plan_ms, pos_err, rot_err = [], [], []
        successes = executed = collided = reachable = track_failed = invalid = approach_rejected = 0
        skill_executed, skill_ms, skill_failures = 0, [], []
        for q in range(queries):
            scene = load_scene(config.CONFIG_ROOT / "scenes" / f"{scene_name}.yaml", seed + q)
            names = list(scene.objects)
            target = scene.objects[names[q % len(names)]]
            cloud = object_cloud(scene.objects, seed=seed + q)
            fixtures = tuple(scene.fixtures.values())
            cmap = build_map(cloud, 0.02, fixtures)
            width = min(robot.config.gripper.max_width, 2 * target.model.footprint_radius + 0.008)
            checker = MotionChecker(robot, cmap, width)
            grasp_point = target.T_world_object[:3, 3] + [0.0, 0.0, _grasp_height(target)]
            view = look_at(grasp_point + [-0.2, 0.0, 0.2], grasp_point)
            demo = side_pick_demo(_grasp_height(target))
            waypoints = retarget(target.T_world_object, demo, view, symmetric=target.model.rotationally_symmetric)
            try:
                q_view = ik.solve(view, home)
                q_start = ik.solve(waypoints[0], q_view)
            except IKError:
                continue
            if not checker.valid(q_start):
                continue
            reachable += 1
            follow_map = build_map(remove_cylinder(cloud, target.T_world_object[:2, 3],
                                                   target.model.footprint_radius + 0.01, (-1.0, 1.0)), 0.02, fixtures)
            done, seconds, why = _as_the_skill(scene, robot, home, target, follow_map, width, demo, planner_config)
            skill_executed += done
            skill_ms.append(seconds * 1e3)
            if not done:
                skill_failures.append(f"{scene.seed} {target.name}: {why}")
            path = plan_joint_path(checker, home, q_start, planner_config)
            plan_ms.append(path.seconds * 1e3)
            if not path.ok:
                continue
            successes += 1
            approach = time_parameterize(path.path, robot.velocity_limits)
            tracked = Tracker(robot, follow_map).track(waypoints, q_start, width)
            if not tracked.ok:
                track_failed += 1
                continue
            pos_err.append(float(tracked.position_errors[-1]) * 1e3)
            rot_err.append(float(np.degrees(tracked.orientation_errors[-1])))
            follow = time_parameterize(simplify_path(np.vstack([q_start, tracked.positions])),
                                       robot.velocity_limits, velocity_fraction=0.5)
            follow_checker = MotionChecker(robot, follow_map, width, target=(target.model, target.T_world_object))
            approach_problems = validate(approach, checker, home)
            if approach_problems or validate(follow, follow_checker, q_start):
                invalid += 1
                approach_rejected += bool(approach_problems)  # the global planner's own path: never, by construction
                continue  # never executed: validation stands between planning and the robot
            sim = KinematicSimulator(scene)
            sim.open_gripper(width)
            executed += 1
            first = sim.execute(approach)
            second = sim.execute(follow) if first.completed else None
            if not first.completed or not second.completed:
                collided += 1
        result["scenes"][scene_name] = {
            "queries": queries, "reachable": reachable,
            "success_rate": round(successes / reachable, 4) if reachable else None,
            "plan_ms_median": _percentile(plan_ms, 50), "plan_ms_p90": _percentile(plan_ms, 90),
            "plan_ms_p99": _percentile(plan_ms, 99),
            "final_pos_err_mm_median": _percentile(pos_err, 50), "final_rot_err_deg_median": _percentile(rot_err, 50),
            "tracking_failures": track_failed, "validation_rejections": invalid,
            "approach_rejections": approach_rejected,
            "executed": executed, "collision_fraction": round(collided / executed, 4) if executed else None,
            "executed_rate": round(skill_executed / reachable, 4) if reachable else None,
            "skill_plan_ms_median": _percentile(skill_ms, 50), "skill_failures": skill_failures,
        }
    return result


def _as_the_skill(scene, robot, home, target, follow_map, width, demo, planner_config) -> tuple[bool, float, str]:
    """(executed, planning time in s, why not) of the pick of ``target`` planned as the pick skill
    plans it and executed in the simulator (SIMULATION)."""
    planner = LastInchPlanner(robot, follow_map, width, target=(target.model, target.T_world_object),
                              global_config=planner_config)
    corridor = GraspCorridor(robot, follow_map, width, target.model.footprint_radius)
    started = time.perf_counter()
    plan = planner.plan(home, grasping.grasp(target.T_world_object, demo, robot.tool_pose(home),
                                             PerturbationSchedule(), corridor))
    seconds = time.perf_counter() - started  # IK, global planning, tracking and validation, every try
    if not plan.ok:
        return False, seconds, f"not planned: {plan.reason}"
    sim = KinematicSimulator(scene)
    sim.open_gripper(width)
    for part, trajectory in (("approach", plan.approach), ("last inch", plan.follow)):
        result = sim.execute(trajectory)
        if not result.completed:
            return False, seconds, f"{part} stopped: {result.reason}"
    return True, seconds, ""


def report(result: dict) -> str:
    """The figures as text, one line each."""
    lines: list[str] = []
    lines.append(f"QP IK step (placo, no collision constraint), median: {result['ik_step_us_median']:.1f} us")
    for scene, row in result["scenes"].items():
        rate = "n/a" if row["success_rate"] is None else f"{row['success_rate'] * 100:.1f} %"
        lines.append(f"{scene}: {row['reachable']}/{row['queries']} reachable queries, "
                     f"global planning success {rate}, time median {row['plan_ms_median']} ms, "
                     f"p90 {row['plan_ms_p90']} ms, p99 {row['plan_ms_p99']} ms; "
                     f"last-inch final error median {row['final_pos_err_mm_median']} mm, "
                     f"{row['final_rot_err_deg_median']} deg; tracking failures {row['tracking_failures']}, "
                     f"rejected by validation {row['validation_rejections']} (of them for the global "
                     f"planner's path {row['approach_rejections']}), executed {row['executed']}, "
                     f"fraction with a collision: {row['collision_fraction']}")
        rate = "n/a" if row["executed_rate"] is None else f"{row['executed_rate'] * 100:.1f} %"
        lines.append(f"  as the pick skill plans it: executed {rate} of the reachable queries, planning median "
                     f"{row['skill_plan_ms_median']} ms" + "".join(f"\n    {why}" for why in row["skill_failures"]))
    return "\n".join(lines) + "\n"
