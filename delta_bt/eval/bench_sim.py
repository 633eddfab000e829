"""``delta-bt bench sim``: how fast the kinematic simulator checks collisions and executes motion."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from delta_bt import config
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.types import JointTrajectory
from delta_bt.world.scene import load_scene

DEFAULT_SCENE = config.CONFIG_ROOT / "scenes" / "chemical_lab.yaml"


def _free_configurations(sim: KinematicSimulator, count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Collision-free arm configurations near home (rad)."""
    home = sim.joint_positions()
    found: list[np.ndarray] = []
    while len(found) < count:
        q = np.clip(home + rng.uniform(-0.6, 0.6, home.shape), sim.robot.lower, sim.robot.upper)
        if not sim.contacts(q):
            found.append(q)
    return found


def two_second_trajectory(sim: KinematicSimulator, rng: np.random.Generator) -> JointTrajectory:
    """A collision-free 2 s joint trajectory from the current state, within the velocity limits."""
    start = sim.joint_positions()
    while True:
        goal = _free_configurations(sim, 1, rng)[0]
        # Keep within 80 % of the limits over 2 s.
        step = np.clip(goal - start, -0.8 * sim.robot.velocity_limits * 2.0, 0.8 * sim.robot.velocity_limits * 2.0)
        s = np.linspace(0.0, 1.0, 21)[:, None]
        trajectory = JointTrajectory(np.linspace(0.0, 2.0, 21), start + s * step)
        snapshot = sim.snapshot()
        done = sim.execute(trajectory).completed
        sim.restore(snapshot)
        if done:
            return trajectory


def run(scene_path: str | Path = DEFAULT_SCENE, checks: int = 2000, executions: int = 15, seed: int = 0) -> dict:
    """Measure and return the medians (and the setup) as a dict."""
    rng = np.random.default_rng(seed)
    sim = KinematicSimulator(load_scene(scene_path, seed))
    configurations = _free_configurations(sim, 50, rng)
    poses = [sim.robot.link_poses(q, sim.gripper_width()) for q in configurations]
    check_times = []
    for i in range(checks):
        link_poses = poses[i % len(poses)]
        t0 = time.perf_counter()
        sim.collision.robot_contacts(link_poses)
        check_times.append(time.perf_counter() - t0)
    trajectory = two_second_trajectory(sim, rng)
    snapshot = sim.snapshot()
    exec_times, states = [], 0
    for _ in range(executions):
        sim.restore(snapshot)
        t0 = time.perf_counter()
        result = sim.execute(trajectory)
        exec_times.append(time.perf_counter() - t0)
        assert result.completed, result.reason
    limits = sim.config.execution
    states = int(np.ceil(np.abs(np.diff(trajectory.positions, axis=0)).max(axis=1) / limits.max_step_rad).sum())
    return {
        "collision_check_us_median": round(float(np.median(check_times)) * 1e6, 2),
        "execute_2s_ms_median": round(float(np.median(exec_times)) * 1e3, 3),
        "checked_states_per_2s_trajectory": states,
        "scene": Path(scene_path).stem,
        "checks": checks,
        "executions": executions,
    }


def report(result: dict) -> str:
    """The figures as text, one line each."""
    return (f"collision check (robot vs {result['scene']} world + self), median: "
            f"{result['collision_check_us_median']:.1f} us over {result['checks']} checks\n"
            f"execute a 2 s trajectory ({result['checked_states_per_2s_trajectory']} checked states), median: "
            f"{result['execute_2s_ms_median']:.2f} ms over {result['executions']} runs\n")
