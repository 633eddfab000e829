"""Cancellation through the layers: the token, the guarded arm, the simulated arm's stop, the planner."""

import threading
import time

import numpy as np
import pytest
from helpers import OPEN_TABLE

from delta_bt.cancel import CancelToken, StopRequest, check
from delta_bt.errors import CancelledError
from delta_bt.sim.simulator import KinematicSimulator
from delta_bt.types import JointTrajectory
from delta_bt.world.guarded_arm import GuardedArm
from delta_bt.world.scene import load_scene


@pytest.fixture
def sim(tmp_path):
    path = tmp_path / "open_table.yaml"
    path.write_text(OPEN_TABLE)
    return KinematicSimulator(load_scene(path))


def swing(sim, seconds: float = 2.0) -> JointTrajectory:
    """A joint-space move of the first joint by 0.8 rad over ``seconds`` (within its speed limit)."""
    q0 = sim.joint_positions()
    q1 = q0.copy()
    q1[0] += 0.8
    s = np.linspace(0.0, 1.0, 21)
    return JointTrajectory(s * seconds, q0 + s[:, None] * (q1 - q0))


def test_a_token_runs_its_callbacks_once_and_at_once_when_already_cancelled():
    token, calls = CancelToken(), []
    forget = token.on_cancel(lambda: calls.append("a"))
    token.on_cancel(lambda: calls.append("b"))
    forget()
    token.set()
    token.set()
    assert calls == ["b"] and token.is_set()
    token.on_cancel(lambda: calls.append("late"))
    assert calls == ["b", "late"]
    with pytest.raises(CancelledError, match="tracking: cancelled"):
        check(token, "tracking")
    check(None, "nothing to cancel")


def test_a_stop_request_names_its_signal_and_the_shell_exit_status():
    stop = StopRequest()
    stop.request("SIGTERM")
    stop.request("SIGINT")  # the first request counts
    assert stop.signal == "SIGTERM" and stop.exit_code == 143 and stop.at is not None
    other = StopRequest()
    other.request("SIGINT")
    assert other.exit_code == 130
    asked = StopRequest()
    asked.request()
    assert asked.exit_code == 1


def test_a_paced_execution_stops_mid_trajectory_when_the_token_is_cancelled(sim):
    sim.pace = 1.0  # real time: the 2 s trajectory takes 2 s
    arm, token = GuardedArm(sim), CancelToken()
    unbind = arm.bind(token)
    trajectory = swing(sim)
    timer = threading.Timer(0.5, token.set)
    timer.start()
    started = time.perf_counter()
    result = arm.execute(trajectory)
    took = time.perf_counter() - started
    assert not result.completed and result.reason == "stopped"
    assert 0.4 < took < 1.0 and 0.4 < result.stopped_at_s < 0.7
    stopped = sim.joint_positions()
    assert 0.1 < stopped[0] - trajectory.positions[0][0] < 0.4  # mid-way, not at the end (+0.8)
    assert arm.motion_ended is not None and np.allclose(arm.commanded_end, trajectory.positions[-1])
    # Every later command of that work is refused, and the arm does not move.
    again = arm.execute(JointTrajectory([0.0, 1.0], [stopped, stopped + 0.01]))
    assert not again.completed and again.reason.startswith("halted")
    assert arm.close_gripper().reason.startswith("halted") and np.allclose(sim.joint_positions(), stopped)
    unbind()
    assert arm.execute(JointTrajectory([0.0, 0.5], [stopped, stopped + 0.01])).completed  # new work moves again


def test_a_stop_asked_while_the_arm_is_still_does_not_end_the_next_motion(sim):
    arm = GuardedArm(sim)
    arm.stop()  # nothing runs: nothing to stop
    assert arm.execute(swing(sim, 1.0)).completed


def test_a_frozen_arm_refuses_everything_and_records_whether_it_moved(sim):
    arm = GuardedArm(sim)
    arm.freeze()
    assert arm.frozen_moving is False and arm.halted
    assert not arm.execute(swing(sim)).completed and arm.open_gripper().reason.startswith("halted")


class Islands:
    """A checker for which only the start's and the goal's neighbourhoods are free: OMPL searches
    until its budget ends, as for a goal walled in."""

    def __init__(self, robot, q0, q1) -> None:
        self.robot, self.checks, self.ends = robot, 0, (np.asarray(q0), np.asarray(q1))

    def valid(self, q) -> bool:
        self.checks += 1
        return min(float(np.abs(np.asarray(q) - end).max()) for end in self.ends) < 0.05

    def contacts(self, q):
        return []

    def first_invalid(self, Q):
        return next((i for i, q in enumerate(Q) if not self.valid(q)), None)

    def segment_free(self, a, b):
        return self.first_invalid(np.linspace(a, b, 20)) is None


def test_global_planning_stops_mid_solve_when_cancelled(robot):
    from delta_bt.motion.global_planner import GlobalPlannerConfig, plan_joint_path

    q0 = robot.named("home")
    q1 = q0.copy()
    q1[0] += 1.0
    token = CancelToken()
    threading.Timer(0.3, token.set).start()
    started = time.perf_counter()
    with pytest.raises(CancelledError, match="global planning: cancelled"):
        plan_joint_path(Islands(robot, q0, q1), q0, q1, GlobalPlannerConfig(time_budget_s=30.0), cancel=token)
    assert 0.25 < time.perf_counter() - started < 3.0  # the 30 s solve ended at the cancel
