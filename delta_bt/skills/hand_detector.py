"""Hand keypoints for real videos: the adapter for WiLoR-class detectors.

A detector is any callable ``rgb -> (uv, xyz, score) | None`` giving the 21 MANO-order keypoints
as pixels (21, 2) and wrist-relative 3D positions of unknown scale (21, 3), the form WiLoR's
output takes. :func:`detect_hands` runs one over a recording's left images and writes
``hand_keypoints.json`` in the demonstration format, which the parser then reads.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from delta_bt.files import write_text_atomic
from delta_bt.perception.depth import PerceptionError
from delta_bt.world.demonstration import Demonstration

Detector = Callable[[np.ndarray], "tuple[np.ndarray, np.ndarray, float] | None"]


def detect_hands(directory: str | Path, detector: Detector | None) -> Path:
    """Detect the hand in every left image of the recording and write ``hand_keypoints.json``."""
    if detector is None:
        raise PerceptionError("no hand detector: give a WiLoR-class detector (a callable rgb -> (uv 21x2, "
                              "xyz 21x3, score)), or record hand_keypoints.json with one beforehand")
    demo = Demonstration(directory)
    frames = []
    for i in range(len(demo)):
        found = detector(demo.images(i)[0])
        if found is None:
            frames.append(None)
            continue
        uv, xyz, score = found
        uv, xyz = np.asarray(uv, dtype=float), np.asarray(xyz, dtype=float)
        if uv.shape != (21, 2) or xyz.shape != (21, 3):
            raise PerceptionError(f"the detector returned uv {uv.shape} and xyz {xyz.shape}; expected 21 x 2 and "
                                  "21 x 3 (MANO order)")
        frames.append({"uv": uv.tolist(), "xyz": xyz.tolist(), "score": float(score)})
    return write_text_atomic(Path(directory) / "hand_keypoints.json", json.dumps({"order": "MANO", "frames": frames}))


def wilor_from_weights(weights: str | Path | None) -> Detector:
    """A WiLoR detector from its checkpoint (not shipped: WiLoR's weights and package are external)."""
    if not weights or not Path(weights).is_file():
        raise PerceptionError("WiLoR weights not found: download the WiLoR checkpoint from its project and give "
                              "its path, or pass your own detector callable")
    raise PerceptionError("running WiLoR needs its package (wilor), which delta-bt does not install; wrap your "
                          "WiLoR model as a detector callable instead")
