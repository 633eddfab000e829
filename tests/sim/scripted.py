"""Test helper: hand-scripted manipulation through the simulator (pick, place and pour with fixed
approach poses and straight-line tool motions, placo IK; no planner, no perception), to exercise
the simulator's rules. Object poses come from the simulator's ground truth: SIMULATION ONLY,
never a reference for the method's runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from delta_bt import geometry as geo
from delta_bt.errors import DeltaBTError
from delta_bt.motion.ik import ToolIK
from delta_bt.motion.paths import joint_line, tool_line
from delta_bt.sim.simulator import KinematicSimulator

#: Tool orientation of a side grasp: approach along world +x, fingers closing along world y, tool x down.
R_SIDE_GRASP = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


class ScriptError(DeltaBTError):
    """A scripted step did not complete (collision, refusal, failed grasp)."""


def side_grasp_pose(position: np.ndarray) -> np.ndarray:
    """``T_world_tool`` of a side grasp with the tool frame at ``position`` (m)."""
    return geo.transform(R_SIDE_GRASP, np.asarray(position, dtype=float))


@dataclass
class ScriptedRobot:
    """Scripted skills on a simulator. Every step raises :class:`ScriptError` unless it completes.

    Args:
        sim: the simulator to command.
        ik: IK solver for the simulator's robot.
        approach: distance (m) of the pre-grasp pose behind the grasp along the approach.
        clearance: height (m) of the transit poses above grasp and place poses.
    """

    sim: KinematicSimulator
    ik: ToolIK
    approach: float = 0.1
    clearance: float = 0.2

    def move(self, T_world_tool: np.ndarray, line: bool = False) -> None:
        """Move the tool to a pose: in a straight line, or by a joint-space line between IK solutions."""
        q = self.sim.joint_positions()
        if line:
            trajectory = tool_line(self.ik, q, T_world_tool)
        else:
            trajectory = joint_line(self.sim.robot, q, self.ik.solve(T_world_tool, q), samples=40)
        result = self.sim.execute(trajectory)
        if not result.completed:
            raise ScriptError(f"move stopped: {result.reason}")

    def pick(self, name: str) -> np.ndarray:
        """Side-grasp object ``name`` in the middle of its grasp band and lift it 3 cm.

        Returns:
            The grasp position (m, world).
        """
        obj = self.sim.object(name)
        lo, hi = obj.model.spec.grasp_band
        grasp = obj.T_world_object[:3, 3] + [0.0, 0.0, (lo + hi) / 2]
        width = min(self.sim.robot.config.gripper.max_width, 2 * obj.model.footprint_radius + 0.01)
        if self.sim.open_gripper(width).reason:
            raise ScriptError(f"cannot open the gripper before picking '{name}'")
        self.move(side_grasp_pose(grasp + [-self.approach, 0.0, self.clearance]))
        self.move(side_grasp_pose(grasp + [-self.approach, 0.0, 0.0]), line=True)
        self.move(side_grasp_pose(grasp), line=True)
        result = self.sim.close_gripper()
        if not result.object_detected or self.sim.held_object != name:
            raise ScriptError(f"grasp of '{name}' failed: {result.reason}")
        self.move(side_grasp_pose(grasp + [0.0, 0.0, 0.03]), line=True)
        self.move(side_grasp_pose(grasp + [0.0, 0.0, self.clearance]), line=True)
        return grasp

    def place(self, T_world_object: np.ndarray, release_height: float = 0.006) -> None:
        """Put the held object down at ``T_world_object`` (upright), released ``release_height`` (m) above it."""
        T_tool_object = self.sim.state.T_tool_held
        T_tool = T_world_object @ geo.invert(T_tool_object)
        T_tool[2, 3] += release_height
        self.move(geo.compose(geo.transform(t=[0.0, 0.0, self.clearance]), T_tool))
        self.move(T_tool, line=True)
        held = self.sim.held_object
        self.sim.open_gripper(min(self.sim.robot.config.gripper.max_width, self.sim.gripper_width() + 0.01))
        if not self.sim.object(held).upright:
            raise ScriptError(f"'{held}' toppled when released")
        self.move(geo.compose(T_tool, geo.transform(t=[0.0, 0.0, -self.approach])), line=True)
        self.move(geo.compose(geo.transform(t=[0.0, 0.0, self.clearance]), self.sim.tool_pose()), line=True)

    def pour_into(self, target: str, tilts_deg: tuple[float, ...] = (40, 70, 90, 105), drop: float | None = None,
                  side: float = 1.0, aim_offset: tuple[float, float] = (0.0, 0.0)) -> None:
        """Pour the held container into ``target``, tilting it about world x (its rim towards -y when
        ``side`` is +1, towards +y when -1) with its rim's lowest point held ``drop`` (m; default: the
        held object's height + 2 cm, so it clears the target upright) above the target's opening,
        shifted horizontally by ``aim_offset`` (m)."""
        held = self.sim.object(self.sim.held_object)
        receiver = self.sim.object(target)
        T_tool_object = self.sim.state.T_tool_held
        R_now = held.T_world_object[:3, :3]
        drop = held.model.height + 0.02 if drop is None else drop
        spout = receiver.T_world_object[:3, 3] + [*aim_offset, receiver.model.height + drop]
        towards = R_now.T @ np.array([0.0, -side, 0.0])  # the rim side that goes down, in the object frame
        towards[2] = 0.0
        spout_local = np.array([*(held.model.rim_inner_radius * towards[:2] / np.linalg.norm(towards[:2])),
                                held.model.height])

        def tool_pose(theta_deg: float, lift: float = 0.0) -> np.ndarray:
            R = geo.rot_x(side * np.radians(theta_deg)) @ R_now
            return geo.transform(R, spout - R @ spout_local + [0.0, 0.0, lift]) @ geo.invert(T_tool_object)

        self.move(tool_pose(0.0, lift=0.1))
        self.move(tool_pose(0.0), line=True)
        for theta in tilts_deg:
            self.move(tool_pose(theta), line=True)
        self.move(tool_pose(0.0), line=True)
        self.move(tool_pose(0.0, lift=0.1), line=True)
