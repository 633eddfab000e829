"""A pour's demonstrated motion carried over to another pair of containers.

The pour demonstration is the held object's poses in the target container's frame. For the
container the robot holds (its grasp ``T_obj_tool``), carried over as held
(:func:`delta_bt.skills.carrying.held_demonstration`), the heights do not transfer: what must is
where the liquid leaves, the spout, relative to the target's opening
(:func:`delta_bt.skills.retarget.transfer_pour`). A demonstration that ends tilted is followed by
turning the object back upright about its spout, over the opening
(:func:`delta_bt.skills.retarget.upright_over_spout`). The candidates are shaped by
:func:`delta_bt.skills.shaping.pour`: from the base's side of the container, then other sides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from delta_bt.skills.carrying import held_demonstration, tool_poses
from delta_bt.skills.retarget import transfer_pour, upright_over_spout


@dataclass(frozen=True)
class Vessel:
    """What a pour needs of a container: its height and its opening's inner radius (m)."""

    height: float
    rim: float


def pour_tool_poses(T_ref_obj: np.ndarray, T_ref_ee: np.ndarray, T_obj_tool: np.ndarray, symmetric: bool,
                    demonstrated: tuple[Vessel, Vessel], pair: tuple[Vessel, Vessel]) -> np.ndarray:
    """The tool poses (N, 4, 4, in the target container's frame) of a pour of the held container
    (the tool at ``T_obj_tool`` in its frame; ``symmetric`` about its axis) into the target, from
    the demonstrated object poses ``T_ref_obj`` and hand poses ``T_ref_ee``.

    Args:
        demonstrated: the demonstration's (poured, target) containers.
        pair: this pour's (held, target) containers.
    """
    demo, T_obj_tool, _ = held_demonstration(T_ref_obj, T_ref_ee, T_obj_tool, symmetric)
    (demo_obj, demo_ref), (obj, ref) = demonstrated, pair
    demo = transfer_pour(demo, demo_obj.height, demo_obj.rim, demo_ref.height, obj.height, obj.rim, ref.height)
    return tool_poses(upright_over_spout(demo, obj.rim, obj.height), T_obj_tool)
