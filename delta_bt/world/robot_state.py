"""The robot state the task planner reasons over (the paper's state s).

(1) the camera's facing direction, (2) the object held, (3) the saved objects with their poses,
(4) the joint configuration and whether it suits perception and manipulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from delta_bt.types import Pose

#: The location the camera faces in the initial pose.
HOME = "home"


@dataclass(frozen=True)
class RobotState:
    """Planner-level robot state.

    Attributes:
        facing: the location the eye-in-hand camera faces.
        held: the object in the gripper, if any.
        picked_from: where the held object was picked up (for PlaceBack).
        saved: object name -> its last estimated pose (base frame).
        joints: the arm's joint configuration (rad), if known.
        arm_ready: whether that configuration suits perception and manipulation (False after a pour).
    """

    facing: str = HOME
    held: str | None = None
    picked_from: str | None = None
    saved: dict[str, Pose] = field(default_factory=dict)
    joints: tuple[float, ...] = ()
    arm_ready: bool = True

    def with_saved(self, name: str, pose: Pose) -> RobotState:
        """A copy with ``name``'s pose saved."""
        return replace(self, saved={**self.saved, name: pose})
