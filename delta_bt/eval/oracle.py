"""Perception stages that read a simulated world's truth (SIMULATION ONLY, for debugging and
benchmarks), built from the truth handle that evaluation holds: ``delta-bt run --segmenter
oracle`` and the benchmarks pass them into the robot's perception stack, and the run log names them.
"""

from __future__ import annotations

import numpy as np

from delta_bt.perception.segmentation import Segmenter


class OracleSegmenter(Segmenter):
    """SIMULATION ONLY: the renderer's instance mask of the named object in the last capture."""

    name = "oracle"

    def __init__(self, truth) -> None:
        self.camera = truth.camera  # delta_bt.sim.world.SimulationTruth

    def mask(self, frame, depth, target, model, hidden=None, roi=None):  # truth: no prompt needed
        names = list(self.camera.sim.objects)
        truth = self.camera.last_left
        if truth is None or target not in names:
            return None
        mask = truth.instance == names.index(target)
        return mask if mask.any() else None


def oracles(truth) -> dict[str, object]:
    """Stage name -> the truth-reading stage of a simulated world (its truth handle, ``None`` for a
    real robot: none), for :func:`delta_bt.bt.perception_stack.build_stack`."""
    return {} if truth is None else {"segmenter": OracleSegmenter(truth)}


def instance_mask(truth, name: str) -> np.ndarray:
    """The true mask of object ``name`` in the last capture (benchmark errors)."""
    return truth.camera.last_left.instance == list(truth.sim.objects).index(name)
