"""Where the eye-in-hand camera looks from: a location's view, a view backed off along the camera's
axis (pure functions of the robot model and the poses; the skills move there)."""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.world.robot_config import Robot
from delta_bt.world.scene import Location

#: Views: the camera looks at a location from this far back (m, horizontally towards the robot) and up.
VIEW_BACK, VIEW_UP = 0.3, 0.3
#: ... at a point this high (m) over the location's surface; with an object in the gripper (eye in
#: hand: it fills the image's lower part, with the 20 px its own-pixel mask adds for glass) at the
#: surface itself, which raises the scene about 40 px in the image, so that what stands at the
#: location shows its foot above what the robot holds.
VIEW_AIM, VIEW_AIM_HOLDING = 0.08, 0.0
#: A look that is tried again looks from this much (m) farther back along the camera's axis each
#: time: the location shrinks towards the image's centre, so that an object whose top was out of
#: the image, or whose foot the held object hid at the image's bottom, may show whole.
LOOK_RETRY_BACK = 0.1
#: An object a look does not find is looked for again from the view turned this much (rad) about
#: the location's centre, each way: at 0.3 m back, the camera moves 13 cm aside, and what stood
#: behind another object (a cup behind a beaker) shows beside it.
LOOK_AROUND_TURN = np.radians(25.0)
#: A view that must show an object keeps it this much (m) beyond the nearest depth the stereo depth
#: returns: the object may stand a couple of centimetres from where it was expected (a place's
#: tolerance), and matches just inside the disparity range are the least certain.
NEAR_MARGIN = 0.03
#: A glass seen past what the robot holds (its foot hidden) is seen again from a view turned this
#: much (rad) about it: the two views' bearings cross at 35 degrees, so a 1-2 mm lateral error in
#: each stays 2-3 mm in the plane (1 / sin 35 degrees).
SECOND_VIEW_TURN = np.radians(35.0)


def tool_camera(robot: Robot) -> np.ndarray:
    """``T_tool_cam``: the left camera's optical frame in the tool frame (eye in hand: fixed)."""
    return geo.invert(robot.tool_pose(np.zeros(robot.dof))) @ robot.link_poses(
        np.zeros(robot.dof))[robot.camera.left_frame]


def view_pose(robot: Robot, loc: Location, aim: float = VIEW_AIM) -> np.ndarray:
    """The tool pose (base frame) whose camera looks at ``loc`` from :data:`VIEW_BACK` back (towards
    the robot) and :data:`VIEW_UP` up from a point 8 cm above its surface, at the point ``aim`` (m)
    above its surface (:data:`VIEW_AIM_HOLDING` with an object in the gripper)."""
    target = np.array([loc.center[0], loc.center[1], loc.surface_z + VIEW_AIM])
    toward = target[:2] / max(np.linalg.norm(target[:2]), 1e-9)
    eye = target - np.array([*toward * VIEW_BACK, -VIEW_UP])
    R = geo.look_at(eye, np.array([loc.center[0], loc.center[1], loc.surface_z + aim]))[:3, :3]
    return geo.transform(R, eye) @ geo.invert(tool_camera(robot))


def backed_off(T_tool: np.ndarray, T_tool_cam: np.ndarray, points: np.ndarray, nearest: float) -> np.ndarray:
    """``T_tool`` moved back along its camera's optical axis until all ``points`` (base frame, m) lie at
    least ``nearest`` (m) in front of the camera, as their depth along the axis; unchanged when they do.
    Moving along the axis keeps in the image what was in it: each point moves towards the image's
    centre."""
    T_cam = T_tool @ T_tool_cam
    axis = T_cam[:3, 2]
    back = max(0.0, nearest - float(((points - T_cam[:3, 3]) @ axis).min()))
    return geo.transform(t=-back * axis) @ T_tool
