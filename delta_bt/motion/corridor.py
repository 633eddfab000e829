"""Where the open fingers fit: a grasp's sideways shift that centres them between obstacles.

Between the dividers of a tight shelf, or between two bottles in a row, the open fingers have a
few millimetres on each side. The demonstrated grasp closes about the object's axis, and the
object seldom stands in the middle of its gap. This shifts the grasp along the closing axis (the
tool's y) so that the outer faces of the fingers are equally far from the nearest obstacle on
each side of the corridor they sweep on a straight entry, never so far that an inner face would
touch the object.
"""

from __future__ import annotations

import numpy as np

from delta_bt import geometry as geo
from delta_bt.world.scene import Fixture

#: Obstacles farther than this (m) beyond a finger's outer face do not constrain it.
REACH = 0.02
#: An obstacle on one side only: keep at least this (m) between it and the finger.
ONE_SIDED_CLEARANCE = 0.003


def lateral_shift(T_base_grasp: np.ndarray, obstacles: dict[str, Fixture], opening: float, thickness: float,
                  pad_half_width: float, z_range: tuple[float, float], limit: float) -> float:
    """The shift (m, along the grasp's tool y) that centres the open fingers in their corridor.

    Args:
        T_base_grasp: the tool pose at the grasp.
        obstacles: everything the fingers may touch (the target object excluded).
        opening: the distance between the inner finger faces (m).
        thickness: a finger's thickness along the closing axis (m).
        pad_half_width: half the finger's extent along the tool x (m).
        z_range: the tool-z interval the fingers sweep, in the grasp's tool frame (m).
        limit: the largest shift allowed (the inner faces' clearance to the object).
    """
    T_tool_world = geo.invert(T_base_grasp)
    outer = opening / 2 + thickness
    low, high = -np.inf, np.inf  # nearest obstacle faces below and above the corridor (tool y)
    for fixture in obstacles.values():
        local = geo.apply(T_tool_world, fixture.corners())  # its bounding box in the tool frame
        lo, hi = local.min(axis=0), local.max(axis=0)
        if hi[0] < -pad_half_width or lo[0] > pad_half_width or hi[2] < z_range[0] or lo[2] > z_range[1]:
            continue
        if lo[1] > 0 and lo[1] < outer + REACH:
            high = min(high, lo[1])
        elif hi[1] < 0 and hi[1] > -outer - REACH:
            low = max(low, hi[1])
    if np.isfinite(low) and np.isfinite(high):
        shift = (low + high) / 2
    elif np.isfinite(high):
        shift = min(0.0, high - ONE_SIDED_CLEARANCE - outer)
    elif np.isfinite(low):
        shift = max(0.0, low + ONE_SIDED_CLEARANCE + outer)
    else:
        shift = 0.0
    return float(np.clip(shift, -limit, limit))
