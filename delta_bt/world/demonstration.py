"""The demonstration format on disk: one folder per recorded skill.

```
DIR/
  demo.yaml           skill, object (mesh name), target_object (pour only), source, timestamps (s),
                      T_table_camera (optional: 4x4 pose of the left camera in a gravity-aligned frame
                      whose z is up, e.g. on the table; without it the parser fits the table plane)
  camera.yaml         rectified left camera intrinsics (px) and stereo baseline (m):
                      width, height, fx, fy, cx, cy, baseline
  left/000000.png     rectified left images, one per timestamp
  right/000000.png    rectified right images
  depth/000000.png    optional: the stereo camera's own depth for the left image (as a ZED records
                      it), 16-bit PNG in millimetres, 0 where missing
  hand_keypoints.json optional, from a hand detector (WiLoR-class): {"order": "MANO", "frames": [
                      null | {"uv": 21 x [u, v] (px), "xyz": 21 x [x, y, z] wrist-relative, in camera
                      axes, scale unknown), "score": 0..1}]}
  truth.json          simulated recordings only: the scripted object poses and hand frames
                      (SIMULATION ground truth, for measuring the parser; never read by it)
```
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml

from delta_bt import config
from delta_bt.errors import ConfigError
from delta_bt.files import write_text_atomic

SKILLS = ("pick", "place", "pour")


@dataclass(frozen=True)
class DemoCamera:
    """``camera.yaml``."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    baseline: float

    @property
    def K(self) -> np.ndarray:
        """3x3 intrinsics (px)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class DemoMeta:
    """``demo.yaml``."""

    skill: str
    object: str
    timestamps: tuple[float, ...]
    source: str = ""
    target_object: str | None = None
    T_table_camera: tuple[tuple[float, float, float, float], ...] | None = None

    def __post_init__(self) -> None:
        if self.skill not in SKILLS:
            raise ValueError(f"skill must be one of {', '.join(SKILLS)}, got '{self.skill}'")
        if self.skill == "pour" and not self.target_object:
            raise ValueError("a pour demonstration names its target_object (the container poured into)")


@dataclass(frozen=True, eq=False)
class HandObservation:
    """One frame's detected hand: pixel keypoints (21, 2), wrist-relative 3D (21, 3; unknown scale)."""

    uv: np.ndarray
    xyz: np.ndarray
    score: float


class Demonstration:
    """A demonstration folder, read lazily frame by frame."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.meta = config.load(DemoMeta, self.directory / "demo.yaml")
        self.camera = config.load(DemoCamera, self.directory / "camera.yaml")
        self.hands = self._hands()
        n = len(self.meta.timestamps)
        for side in ("left", "right"):
            missing = [i for i in range(n) if not self.image_path(side, i).is_file()]
            if missing:
                raise ConfigError(f"{len(missing)} of {n} {side} images are missing (first: "
                                  f"{self.image_path(side, missing[0]).name})", source=str(self.directory))

    def __len__(self) -> int:
        return len(self.meta.timestamps)

    def image_path(self, side: str, index: int) -> Path:
        """Path of a frame's image."""
        return self.directory / side / f"{index:06d}.png"

    @property
    def has_depth(self) -> bool:
        """Whether the recording carries the camera's own depth maps."""
        return (self.directory / "depth" / "000000.png").is_file()

    def depth(self, index: int) -> np.ndarray | None:
        """The camera's depth (m, NaN where missing) for frame ``index``, if recorded."""
        path = self.directory / "depth" / f"{index:06d}.png"
        if not path.is_file():
            return None
        raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if raw is None or raw.dtype != np.uint16:
            raise ConfigError("expected a 16-bit PNG depth map in millimetres", source=str(path))
        depth = raw.astype(float) / 1000.0
        depth[raw == 0] = np.nan
        return depth

    def images(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) RGB uint8 images of frame ``index``."""
        out = []
        for side in ("left", "right"):
            image = cv2.imread(str(self.image_path(side, index)), cv2.IMREAD_COLOR)
            if image is None:
                raise ConfigError("unreadable image", source=str(self.image_path(side, index)))
            out.append(cv2.cvtColor(image, cv2.COLOR_BGR2RGB))
        return out[0], out[1]

    @property
    def T_table_camera(self) -> np.ndarray | None:
        """The camera's pose in the gravity-aligned frame, if recorded."""
        return None if self.meta.T_table_camera is None else np.array(self.meta.T_table_camera, dtype=float)

    def _hands(self) -> list[HandObservation | None]:
        path = self.directory / "hand_keypoints.json"
        if not path.is_file():
            return [None] * len(self.meta.timestamps)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ConfigError(f"not JSON: {exc.msg}", source=str(path), line=exc.lineno) from None
        frames = data.get("frames") if isinstance(data, dict) else None
        if not isinstance(frames, list) or len(frames) != len(self.meta.timestamps):
            raise ConfigError(f"expected 'frames' with one entry per timestamp ({len(self.meta.timestamps)})",
                              source=str(path), key="frames")
        out = []
        for i, frame in enumerate(frames):
            if frame is None:
                out.append(None)
                continue
            try:
                uv, xyz = np.array(frame["uv"], dtype=float), np.array(frame["xyz"], dtype=float)
            except (KeyError, TypeError, ValueError):
                raise ConfigError("each frame needs 'uv' (21 x 2) and 'xyz' (21 x 3)", source=str(path),
                                  key=f"frames[{i}]") from None
            if uv.shape != (21, 2) or xyz.shape != (21, 3):
                raise ConfigError(f"expected uv 21 x 2 and xyz 21 x 3, got {uv.shape} and {xyz.shape}",
                                  source=str(path), key=f"frames[{i}]")
            out.append(HandObservation(uv, xyz, float(frame.get("score", 1.0))))
        return out


def write_demonstration(directory: str | Path, meta: dict, camera: dict, lefts: list[np.ndarray],
                        rights: list[np.ndarray], hands: list[dict | None] | None = None,
                        truth: dict | None = None, depths: list[np.ndarray] | None = None) -> Path:
    """Write a demonstration folder in the format above."""
    directory = Path(directory)
    if depths is not None:
        (directory / "depth").mkdir(parents=True, exist_ok=True)
        for i, depth in enumerate(depths):
            mm = np.where(np.isfinite(depth), np.clip(np.round(depth * 1000.0), 0, 65535), 0).astype(np.uint16)
            cv2.imwrite(str(directory / "depth" / f"{i:06d}.png"), mm)
    for side, images in (("left", lefts), ("right", rights)):
        (directory / side).mkdir(parents=True, exist_ok=True)
        for i, image in enumerate(images):
            cv2.imwrite(str(directory / side / f"{i:06d}.png"), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    write_text_atomic(directory / "camera.yaml", yaml.safe_dump(camera, sort_keys=False))
    if hands is not None:
        write_text_atomic(directory / "hand_keypoints.json", json.dumps({"order": "MANO", "frames": hands}))
    if truth is not None:
        write_text_atomic(directory / "truth.json", json.dumps(truth))
    write_text_atomic(directory / "demo.yaml", yaml.safe_dump(meta, sort_keys=False))
    return directory
