"""What the robot keeps between skills (:class:`Memory`): the poses it has seen, the point cloud,
its grasp, where objects were picked up and let go, the glasses glimpsed and the neighbours parked
out of a grasp's way."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Memory:
    """What the robot has seen: saved object poses, the accumulated point cloud, its grasp."""

    poses: dict[str, np.ndarray] = field(default_factory=dict)
    cloud: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    #: The camera position each of ``cloud``'s points was seen from (N, 3; base frame, m).
    eyes: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    held: str | None = None
    T_tool_held: np.ndarray | None = None
    picked_from: dict[str, np.ndarray] = field(default_factory=dict)
    #: Where (location name) each object was last picked up, and last let go.
    picked_at: dict[str, str] = field(default_factory=dict)
    released_at: dict[str, str] = field(default_factory=dict)
    #: Glasses seen, but not looked for, from a view with nothing in the gripper (name -> pose):
    #: a later look past what the robot holds is checked against them (``RobotView._glimpse``).
    glimpses: dict[str, np.ndarray] = field(default_factory=dict)
    #: Objects let go where they were to stand and not seen there since: their saved pose is
    #: where the hand meant to leave them, off by the error of their pose in the hand.
    unseen_since_release: set[str] = field(default_factory=set)
    #: Neighbours parked off their location to make room for a grasp: name -> (its pose before,
    #: its location, the transient location it stands on; :mod:`delta_bt.bt.making_room`).
    parked: dict[str, tuple[np.ndarray, str, str]] = field(default_factory=dict)
