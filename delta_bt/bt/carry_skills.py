"""The skills with an object in the gripper: place, place back, place in front, place between, pour.

A mixin of :class:`delta_bt.bt.robot_skills.RobotSkills` (its map, held object, motion runner and
perturbation schedule). Each place chooses where the object is to stand (the spot rules of
:mod:`delta_bt.skills.placing`), then sets it down there (:meth:`CarrySkills._set_down`: the place
policy of :mod:`delta_bt.skills.placing`, released, looked at again); a pour follows the pour
policy of :mod:`delta_bt.skills.pouring` and keeps the container. Both plan the shaped candidates
(:mod:`delta_bt.skills.shaping`) with the last-inch planner and run them (:meth:`CarrySkills._carry`).
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.motion.checker import MotionChecker
from delta_bt.motion.global_planner import GlobalPlannerConfig
from delta_bt.motion.last_inch import LastInchPlanner
from delta_bt.motion.tracking import TrackingConfig
from delta_bt.skill_config import POLICIES
from delta_bt.skills import placing, pouring, shaping
from delta_bt.world.objects import ObjectModel, load_catalogue

#: Each number with its unit and reason in ``config/skills.yaml``: the retreats after a release
#: ((back along the tool axis, up) in m, in turn), where and how upright a placed object must be
#: seen again (m, deg), how far a held object keeps from everything in transit (m), the global
#: planner's time for a place or pour (s, more on each retry), and what a place in front keeps
#: between the two objects (m).
RELEASE_RETREATS = POLICIES.retreat.release
PLACE_TOLERANCE = (POLICIES.place.tolerance, POLICIES.place.tolerance_deg)
TRANSIT_MARGIN = POLICIES.carry.transit_margin
PLANNING_S = POLICIES.carry.planning_s
FRONT_KEEP = POLICIES.place.front_keep
#: A pour follows its whole path closely: the spout, 10 cm from the tool, must stay over an opening
#: of a few centimetres (3 mm and 1 degree at every waypoint keep it within about 5 mm).
POUR_TRACKING = TrackingConfig(loose_position=0.003, loose_orientation=np.radians(1.0), every_waypoint=True,
                               iterations_per_waypoint=80)


class CarrySkills:
    """Place and pour (see the module docstring); mixed into ``RobotSkills``."""

    def _holding(self, what: str) -> tuple[str | None, str]:
        """(the held object's name, '') or (None, why not): a replan from a believed state in which
        the gripper still holds it, after it let it go."""
        if self.memory.held is None:
            return None, f"{what}: the gripper holds nothing (it let the object go already)"
        return self.memory.held, ""

    def _set_down(self, T_spot: np.ndarray, attempt: int, what: str, location: str) -> tuple[bool, str]:
        """Set the held object down to stand at ``T_spot`` on ``location``, let go, back away, and
        look again to see that it stands there. The place demonstration is carried over to it
        (:func:`delta_bt.skills.placing.place_frames`), kept under a board above the spot
        (:func:`delta_bt.skills.placing.under_board`), and used as demonstrated about the spot,
        whose yaw was chosen for the arm (:meth:`_surface_pose`), not aligned to come from the
        camera's side: the view of a place near the robot would start the motion folded against
        the arm's own base, and from straight above the direction to align with is undefined."""
        held, why = self._holding(what)
        if held is None:
            return False, why
        entry, obj = self.db.get("place"), self.models[held]
        T_base_ref, T_ref_tool = placing.place_frames(entry.T_ref_obj, entry.T_ref_ee,
                                                      geo.invert(self.memory.T_tool_held), T_spot,
                                                      obj.rotationally_symmetric)
        W = np.einsum("ij,njk->nik", T_base_ref, T_ref_tool)
        under, why = placing.under_board(W, T_spot, obj.height, obj.footprint_radius, self.env.fixtures, f"'{held}'")
        if under is None:
            return False, f"{what}: {why}"
        if under is not W:  # lowered under a board: perturbed about the spot as before
            T_ref_tool = np.einsum("ij,njk->nik", geo.invert(T_base_ref), under)
        turns = shaping.TURNS if obj.rotationally_symmetric else ()  # where its yaw is free, other sides
        candidates = shaping.as_demonstrated(T_base_ref, T_ref_tool, self._schedule(attempt), turns)
        ok, why = self._carry(candidates, T_base_ref @ T_ref_tool, attempt, what, TrackingConfig(), None, self._map())
        if not ok:
            return False, why
        q, cmap = self.arm.joint_positions(), self._map(without=held)
        self.arm.open_gripper(placing.release_width(self.arm.gripper_width(), self.robot.config.gripper.max_width,
                                                    lambda width: MotionChecker(self.robot, cmap, width).valid(q)))
        self.memory.held, self.memory.T_tool_held = None, None
        self.memory.poses[held] = T_spot
        self.memory.released_at[held] = location
        self.memory.unseen_since_release.add(held)
        return self._after_release(held, location, what)

    def _carry(self, candidates, demonstrated: np.ndarray, attempt: int, what: str, tracking: TrackingConfig,
               target: tuple[ObjectModel, np.ndarray] | None, cmap) -> tuple[bool, str]:
        """Plan the first of the shaped ``candidates`` the held object can be moved along (the
        ``demonstrated`` tool poses, N x 4 x 4, for the viewers) and run it: on the way the held
        container stays within its carry tilt; the last inch tilts it as shaped. ``target``: the
        reference object's model and pose, checked as its mesh (a pour passes its rim by a couple
        of centimetres; 2 cm voxels would be too coarse), left out of ``cmap``."""
        planner = LastInchPlanner(self.robot, cmap, self.arm.gripper_width(), held=self._held(),
                                  transit_held=self._held(TRANSIT_MARGIN), target=target, tracking_config=tracking,
                                  carry_tilt=self._carry_tilt(), cancel=self.cancel,
                                  global_config=GlobalPlannerConfig(time_budget_s=PLANNING_S * (attempt + 1)))
        plan = planner.plan(self.arm.joint_positions(), candidates)
        self.last_waypoints = (demonstrated, plan.waypoints)
        self._note_contact(plan.collisions)
        if not plan.ok:
            return False, f"{what}: {plan.reason}"
        checkers = (MotionChecker(self.robot, cmap, self.arm.gripper_width(), self._held(), target=target,
                                  carry_tilt=self._carry_tilt()),
                    MotionChecker(self.robot, cmap, self.arm.gripper_width(), self._held(), target=target))
        for trajectory, checker, part in zip((plan.approach, plan.follow), checkers, ("approach", "last inch")):
            ok, why = self._run(trajectory, checker, f"{what}: {part}")
            if not ok:
                return False, why
        return True, ""

    def _after_release(self, name: str, location: str, what: str) -> tuple[bool, str]:
        """Back away from ``name``, just released, and see that it stands where it was left (a retry
        of a place whose release happened already starts here)."""
        checker = MotionChecker(self.robot, self._map(without=name), self.arm.gripper_width())
        ok, why = self._move_away(RELEASE_RETREATS, checker, f"{what}: retreat")
        if not ok:
            return False, why
        ok, why = self._verify_standing(name, self.memory.poses[name], location, what)
        if ok and self.memory.parked:  # the hand is free: what was moved out of a grasp's way goes back
            return self._put_back_parked(what)
        return ok, why

    def _verify_standing(self, name: str, T_expected: np.ndarray, location: str, what: str) -> tuple[bool, str]:
        """Look again: ``name`` must be seen standing upright where it was left (within
        :data:`PLACE_TOLERANCE`); its new estimate is saved (a glass's from two views:
        :meth:`_second_view`). The camera first returns to its view of
        ``location`` (eye in hand: the skill moved it), backed off where the object would stand nearer
        than the stereo depth's range."""
        hull = geo.apply(T_expected, np.asarray(self.models[name].mesh.vertices))
        ok, why = self._view(location, see=hull)
        if not ok:
            return False, f"{what}: cannot look again: {why}"
        result = self._locate(name, location)
        if not result.found:  # hidden behind a neighbour, say: a person leans to look past it
            result = self._look_past(name, location, T_expected) or result
        if not result.found:
            return False, f"{what}: '{name}' is not seen standing there any more ({result.reason})"
        T = result.pose
        if self.models[name].transparent:  # a glass's range (what is set in front of it needs it)
            T = self._second_view(name, location, result)
        tilt = np.degrees(geo.tilt_angle(T[:3, :3]))
        off = float(np.linalg.norm(T[:3, 3] - T_expected[:3, 3]))
        self.memory.poses[name] = T
        self.memory.unseen_since_release.discard(name)
        if tilt > PLACE_TOLERANCE[1]:
            return False, f"{what}: '{name}' is seen tilted {tilt:.0f} degrees: it toppled"
        if off > PLACE_TOLERANCE[0]:
            return False, f"{what}: '{name}' is seen {off * 1000:.0f} mm from where it was left"
        return True, ""

    def _look_past(self, name: str, location: str, T_expected: np.ndarray):
        """``name`` looked for from the view of ``location`` turned about where it was left, one
        way, then the other, prompted with that spot within the place's tolerance
        (:meth:`_turned_looks`): a glass set down behind another, its foot hidden and its liquid
        poured out, shows whole from the side. The first look that finds it, else None; the
        camera returns to its view of ``location``."""
        found = next(self._turned_looks(name, location, T_expected, PLACE_TOLERANCE[0], [self._view_pose(location)]),
                     None)
        self._view(location)
        return found

    def _surface_pose(self, xy: np.ndarray, location: str) -> np.ndarray:
        """Where the held object stands at ``xy`` on ``location``. A symmetric object's yaw is free:
        the one that has the tool point away from the robot's base there (the way the arm reaches
        most easily); otherwise the object keeps the yaw it has now."""
        yaw = geo.yaw_of((self._tool_pose() @ self.memory.T_tool_held)[:3, :3])
        z_obj_tool = geo.invert(self.memory.T_tool_held)[:3, 2]  # the tool's axis in the object's frame
        if self.models[self.memory.held].rotationally_symmetric and np.hypot(*z_obj_tool[:2]) > 1e-6:
            yaw = np.arctan2(xy[1], xy[0]) - np.arctan2(z_obj_tool[1], z_obj_tool[0])
        return geo.transform(geo.rot_z(yaw), (xy[0], xy[1], self.env.locations[location].surface_z))

    def _released(self, name: str) -> bool:
        """Whether ``name`` was let go already (an earlier attempt of this place released it)."""
        return self.memory.held is None and name in self.memory.poses

    def _place(self, action, attempt):
        name, location = action.args[0], action.args[1]
        if self._released(name):
            return self._after_release(name, location, f"place {name} on {location}")
        loc, model = self.env.locations[location], self.models[name]
        spot = np.array(loc.center)
        if np.isfinite(placing.headroom(spot, loc.surface_z, model.height, model.footprint_radius, self.env.fixtures)):
            spot = placing.back_spot(loc, model.footprint_radius)  # under a board: a shelf, filled from the back
        return self._set_down(self._surface_pose(spot, location), attempt, f"place {name} on {location}", location)

    def _placeback(self, action, attempt):
        name = action.args[0]
        if self._released(name):
            return self._after_release(name, action.args[1], f"place {name} back")
        return self._set_down(self.memory.picked_from[name], attempt, f"place {name} back", action.args[1])

    def _placeinfront(self, action, attempt):
        name, ref, location = action.args[0], action.args[1], action.args[2]
        if self._released(name):
            return self._after_release(name, location, f"place {name} in front of {ref}")
        T_ref, loc, model = self.memory.poses[ref], self.env.locations[location], self.models[name]
        gap = self.models[ref].footprint_radius + model.footprint_radius + FRONT_KEEP
        if np.isfinite(placing.headroom(T_ref[:2, 3], loc.surface_z, model.height, model.footprint_radius,
                                        self.env.fixtures)):
            toward = -placing.depth_axis(loc)  # on a shelf: towards its open front
        else:
            toward = -T_ref[:2, 3] / np.linalg.norm(T_ref[:2, 3])  # towards the robot
        xy = T_ref[:2, 3] + toward * gap
        return self._set_down(self._surface_pose(xy, location), attempt, f"place {name} in front of {ref}", location)

    def _placebetween(self, action, attempt):
        name, a, b, location = action.args[0], action.args[1], action.args[2], action.args[3]
        what = f"place {name} between {a} and {b}"
        if self._released(name):
            return self._after_release(name, location, what)
        xy, why = placing.between_spot(self.memory.poses[a][:2, 3], self.models[a].footprint_radius,
                                       self.memory.poses[b][:2, 3], self.models[b].footprint_radius,
                                       self.models[name].footprint_radius)
        if xy is None:
            return False, f"{what}: no room for '{name}' between them: {why}"
        if not self.env.locations[location].contains(xy):
            return False, f"{what}: the spot between them ({xy[0]:.3f}, {xy[1]:.3f}) m is off {location}"
        others = {other: (T[:2, 3], self.models[other].footprint_radius)
                  for other, T in self._located().items() if other not in (name, a, b)}
        blocking = placing.taken_by(xy, self.models[name].footprint_radius, others)
        if blocking is not None:
            return False, f"{what}: '{blocking}' stands where it would go, between them"
        return self._set_down(self._surface_pose(xy, location), attempt, what, location)

    def _pour(self, action, attempt):
        """The pour demonstration carried over to this pair (:mod:`delta_bt.skills.pouring`), from
        the base's side of the container or another side of it; the held container is not let go
        (its liquid cannot be seen through its glass here)."""
        source, target = action.args[0], action.args[1]
        what = f"pour {source} into {target}"
        held, why = self._holding(what)
        if held is None:
            return False, why
        entry, obj, container = self.db.get("pour"), self.models[held], self.models[target]
        catalogue = load_catalogue()  # the demonstration's pair, as the catalogue knows them
        demo_ref = catalogue.get(entry.parameters.get("reference_object", ""), container)
        demo_obj = catalogue.get(entry.object, obj)
        vessels = [pouring.Vessel(m.height, m.rim_inner_radius) for m in (demo_obj, demo_ref, obj, container)]
        T_ref_tool = pouring.pour_tool_poses(entry.T_ref_obj, entry.T_ref_ee, geo.invert(self.memory.T_tool_held),
                                             obj.rotationally_symmetric, tuple(vessels[:2]), tuple(vessels[2:]))
        T_base_ref = self.memory.poses[target]
        candidates = shaping.pour(T_base_ref, T_ref_tool, self._schedule(attempt))
        return self._carry(candidates, T_base_ref @ T_ref_tool, attempt, what, POUR_TRACKING, (container, T_base_ref),
                           self._map(without=target))
