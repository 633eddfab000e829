"""The pick: the pick demonstration shaped by the grasp policy (:mod:`delta_bt.skills.grasping`),
planned by the last-inch planner, the grasp closed and checked, the object lifted and backed out
with. A mixin of :class:`delta_bt.bt.robot_skills.RobotSkills` (its map, motion runner and
perturbation schedule); a grasp blocked by a neighbour makes room (:mod:`delta_bt.bt.making_room`).
"""

from __future__ import annotations

from delta_bt import geometry as geo
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.corridor import GraspCorridor
from delta_bt.motion.last_inch import LastInchPlanner
from delta_bt.skill_config import POLICIES
from delta_bt.skills import grasping

#: m, how near the object's width at its grasp band the fingers must stop (``config/skills.yaml``:
#: grasp.width_tolerance).
GRASP_WIDTH_TOLERANCE = POLICIES.grasp.width_tolerance
#: Straight tool motions tried in turn, (back along the tool axis, up) in m, the first free one is
#: made (:meth:`RobotSkills._move_away`): the lift after a grasp, then back out of a compartment
#: (``config/skills.yaml``: retreat).
LIFTS = POLICIES.retreat.lifts
PICK_RETREATS = POLICIES.retreat.pick


class PickSkill:
    """``pick(o, l)`` (see the module docstring); mixed into ``RobotSkills``."""

    def _pick(self, action, attempt):
        name = action.args[0]
        model, T_obj = self.models[name], self.memory.poses[name]
        widths = grasping.openings(2 * model.footprint_radius, self.robot.config.gripper.max_width, model.transparent)
        ok, why = self._open_clear(widths[-1], name)
        if not ok:
            return False, f"pick {name}: {why}"
        demo = grasping.at_grasp_band(self.db.get("pick").T_ref_ee, model.spec.grasp_band,
                                      model.rotationally_symmetric)
        cmap, q = self._map(without=name), self.arm.joint_positions()
        for width in widths:  # the widest whose motion is free (and whose fingers open here)
            planner = LastInchPlanner(self.robot, cmap, width, target=(model, T_obj), cancel=self.cancel)
            corridor = GraspCorridor(self.robot, cmap, width, model.footprint_radius)
            plan = planner.plan(q, grasping.grasp(T_obj, demo, self.robot.tool_pose(q), self._schedule(attempt),
                                                  corridor))
            if plan.ok and (width == widths[-1] or not self.arm.open_gripper(width).reason):
                break
        self.last_waypoints = (T_obj @ demo, plan.waypoints)
        self._note_contact(plan.collisions)
        if not plan.ok:  # a neighbour in the way is moved aside (:mod:`delta_bt.bt.making_room`)
            return self._blocked(action, attempt, f"pick {name}: {plan.reason}")
        if self.arm.gripper_width() > width + 1e-4:  # a wider try opened the fingers, then failed
            self.arm.open_gripper(width)
        for trajectory, checker_map, what in ((plan.approach, self._map(without=name), "approach"),
                                              (plan.follow, self._map(without=name), "last inch")):
            checker = MotionChecker(self.robot, checker_map, width, target=(model, T_obj))
            ok, why = self._run(trajectory, checker, f"pick {name}: {what}")
            if not ok:
                return False, why
        grasp = self.arm.close_gripper()
        expected = 2 * model.outer_radius_at((model.spec.grasp_band[0] + model.spec.grasp_band[1]) / 2)
        if not grasp.object_detected:
            return False, f"pick {name}: grasp failed: {grasp.reason or 'the fingers hold nothing'}"
        if abs(grasp.width - expected) > GRASP_WIDTH_TOLERANCE:
            return False, (f"pick {name}: grasp failed: the fingers stopped at {grasp.width * 1000:.0f} mm, not about "
                           f"{expected * 1000:.0f} mm ('{name}' at its grasp band)")
        self.memory.held = name
        self.memory.glimpses.pop(name, None)  # it moves now
        self.memory.T_tool_held = geo.invert(self._tool_pose()) @ T_obj
        self.memory.picked_from[name] = T_obj.copy()
        self.memory.picked_at[name] = action.args[1]
        checker = MotionChecker(self.robot, self._map(without=name), self.arm.gripper_width(), self._held(),
                                carry_tilt=self._carry_tilt())
        ok, why = self._move_away(LIFTS, checker, f"pick {name}: lift")
        if ok:  # out the way the fingers came in, when the space behind allows (a shelf compartment)
            self._move_away(PICK_RETREATS, checker, f"pick {name}: retreat")
        # The object has left its place: forget its points in the map.
        self._forget(T_obj, model)
        return ok, why

    def _open_clear(self, width: float, target: str) -> tuple[bool, str]:
        """Open the gripper to ``width`` (m); when something blocks the fingers (after a grasp of
        ``target`` that closed on nothing, among other objects), back out the way they came in, or
        up (the target, which the fingers were around, is no obstacle then), and open there."""
        opened = self.arm.open_gripper(width)
        if not opened.reason:
            return True, ""
        ok, why = self._back_off(target, "back out to open the gripper")
        if not ok:
            return False, f"cannot open the gripper ({opened.reason}); {why}"
        opened = self.arm.open_gripper(width)
        return (True, "") if not opened.reason else (False, f"cannot open the gripper: {opened.reason}")
