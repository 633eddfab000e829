"""Which robot skill carries out each action of the domain (``domains/delta.pddl``).

The table is explicit so that a tree naming an action the robot cannot do is refused when it is
loaded (:mod:`delta_bt.bt.yaml_io`), not when its leaf is reached, and a test checks it against the
domain: every action has exactly one skill, every skill one action.
"""

from __future__ import annotations

#: domain action -> the :class:`delta_bt.bt.robot_skills.RobotSkills` method that does it, and what it does.
SKILLS: dict[str, tuple[str, str]] = {
    "initpose": ("_initpose", "back to the home configuration (a held container kept upright)"),
    "face": ("_face", "move the eye-in-hand camera to a view of the location"),
    "lookforat": ("_lookforat", "add the view's point cloud to the collision map"),
    "lookfor": ("_lookfor", "stereo depth, segmentation and 6D pose of the object; save its pose"),
    "pick": ("_pick", "the pick demonstration retargeted to the estimated pose; grasp and lift"),
    "pour": ("_pour", "the pour demonstration's object motion about the target container"),
    "placeback": ("_placeback", "set the held object down where it was picked from"),
    "place": ("_place", "set the held object down on the location (a shelf from the back)"),
    "placeinfront": ("_placeinfront", "set the held object down in front of another"),
    "placebetween": ("_placebetween", "set the held object down on the line between two others"),
}


def unskilled(actions) -> list[str]:
    """The names among ``actions`` that no robot skill carries out, sorted."""
    return sorted(set(actions) - set(SKILLS))
