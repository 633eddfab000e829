"""Depth estimators (a registry; the configuration picks one by name).

* ``raw``: the stereo sensor's own depth (fails on glass: it reads the background or nothing).
* ``sgbm``: OpenCV semi-global block matching on the rectified pair.
* ``completion``: ClearGrasp-style: the depth inside the transparent-object mask is discarded and
  filled from the surrounding depth (the paper's baseline).
* ``learned_stereo``: adapter for a FoundationStereo-class network (TorchScript file) through torch.
* ``sim_learned_stereo``: SIMULATION ONLY: the stand-in for a learned stereo model: the true
  surface depth from the renderer with disparity noise of a configurable end-point error.
"""

from __future__ import annotations

import contextlib
from abc import ABC, abstractmethod
from pathlib import Path

import cv2
import numpy as np

from delta_bt.errors import DeltaBTError, UnknownNameError
from delta_bt.world.interfaces import StereoFrame


class PerceptionError(DeltaBTError):
    """A perception stage cannot run (missing model file, missing input)."""


class DepthEstimator(ABC):
    """Turns a stereo frame into metric depth of the left image (m, NaN where unknown)."""

    name = ""

    @abstractmethod
    def estimate(self, frame: StereoFrame, transparent_mask: np.ndarray | None = None,
                 truth: object | None = None) -> np.ndarray:
        """Depth (H, W). ``transparent_mask`` marks transparent objects (for ``completion``);
        ``truth`` is the simulator's render (for ``sim_learned_stereo`` only)."""


def disparity_to_depth(disparity: np.ndarray, fx: float, baseline: float) -> np.ndarray:
    """Depth (m) from disparity (px); non-positive disparities are unknown."""
    depth = np.full(disparity.shape, np.nan)
    good = disparity > 0.5
    depth[good] = fx * baseline / disparity[good]
    return depth


class RawDepth(DepthEstimator):
    """The sensor's depth map as it is."""

    name = "raw"

    def estimate(self, frame, transparent_mask=None, truth=None):
        if frame.depth is None:
            raise PerceptionError("the camera gives no depth map of its own; choose another depth estimator")
        return frame.depth.astype(float)


class SGBMDepth(DepthEstimator):
    """Semi-global matching (OpenCV) on the rectified pair."""

    name = "sgbm"

    def __init__(self, num_disparities: int = 128, block_size: int = 5) -> None:
        self.matcher = cv2.StereoSGBM_create(minDisparity=0, numDisparities=num_disparities, blockSize=block_size,
                                             P1=8 * 3 * block_size**2, P2=32 * 3 * block_size**2,
                                             uniquenessRatio=10, speckleWindowSize=100, speckleRange=2,
                                             mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY)

    def estimate(self, frame, transparent_mask=None, truth=None):
        left = cv2.cvtColor(frame.left, cv2.COLOR_RGB2GRAY)
        right = cv2.cvtColor(frame.right, cv2.COLOR_RGB2GRAY)
        disparity = self.matcher.compute(left, right).astype(np.float32) / 16.0
        return disparity_to_depth(disparity, float(frame.K[0, 0]), frame.baseline)


class CompletionDepth(DepthEstimator):
    """ClearGrasp-style completion: drop the depth on transparent objects, fill it from around."""

    name = "completion"

    def __init__(self, base: DepthEstimator | None = None) -> None:
        self.base = base if base is not None else RawDepth()

    def estimate(self, frame, transparent_mask=None, truth=None):
        depth = self.base.estimate(frame, transparent_mask, truth)
        if transparent_mask is None or not transparent_mask.any():
            return depth
        holes = transparent_mask | ~np.isfinite(depth)
        known = np.where(holes, 0.0, depth).astype(np.float32)
        scale = float(np.nanmax(np.where(holes, np.nan, depth))) if (~holes).any() else 1.0
        filled = cv2.inpaint((known / scale * 65535).astype(np.uint16), holes.astype(np.uint8), 7,
                             cv2.INPAINT_TELEA).astype(float) / 65535 * scale
        out = depth.copy()
        out[transparent_mask] = filled[transparent_mask]
        return out


class SimLearnedStereo(DepthEstimator):
    """SIMULATION ONLY: true surface depth with the disparity error of a learned stereo model.

    Args:
        epe_px: the model's end-point error (px): each pixel's disparity gets Gaussian noise of this
            standard deviation (FoundationStereo-class models are below 1 px on real data).
        seed: noise seed.
    """

    name = "sim_learned_stereo"

    def __init__(self, epe_px: float = 0.3, seed: int = 0) -> None:
        self.epe_px = epe_px
        self.rng = np.random.default_rng(seed)

    def estimate(self, frame, transparent_mask=None, truth=None):
        if truth is None:
            raise PerceptionError("sim_learned_stereo is a simulation stand-in: it needs the simulator's render")
        fb = float(frame.K[0, 0]) * frame.baseline
        disparity = fb / truth.true_depth + self.rng.normal(0.0, self.epe_px, truth.true_depth.shape)
        return disparity_to_depth(np.nan_to_num(disparity, nan=0.0), float(frame.K[0, 0]), frame.baseline)


class LearnedStereo(DepthEstimator):
    """Adapter for a learned stereo network (FoundationStereo-class): a ``torch.export`` file
    (``.pt2``), a TorchScript file (other suffixes), an ONNX file (``.onnx``, through onnxruntime,
    installed separately), or a loaded ``torch.nn.Module``.

    The network takes the left and right images as (1, 3, H, W) float tensors in [0, 255] padded
    to a multiple of ``pad`` px and returns disparity (1, 1, H, W) or (1, H, W) in px; it runs on the
    GPU when one is present.

    Args:
        model: the model file's path, or a loaded ``torch.nn.Module``.
        pad: the network's input size multiple (px).
    """

    name = "learned_stereo"

    def __init__(self, model: str | Path | object, pad: int = 32, device: str | None = None) -> None:
        import torch

        self.torch = torch
        self.device = device or ("cuda" if torch.cuda.is_available() else "cpu")
        self.pad = pad
        self.onnx = None
        if isinstance(model, (str, Path)):
            if not Path(model).is_file():
                raise PerceptionError(f"learned stereo model file '{model}' not found; export a FoundationStereo-class "
                                      "network to TorchScript or ONNX and give its path (depth.model in the config)")
            if str(model).endswith(".onnx"):
                try:
                    import onnxruntime
                except ImportError:
                    raise PerceptionError("ONNX models need onnxruntime: pip install onnxruntime "
                                          "(or onnxruntime-gpu)") from None
                providers = [p for p in ("CUDAExecutionProvider", "CPUExecutionProvider")
                             if p in onnxruntime.get_available_providers()]
                self.onnx = onnxruntime.InferenceSession(str(model), providers=providers)
                return
            if str(model).endswith(".pt2"):  # torch.export
                model = torch.export.load(str(model)).module()
            else:
                model = torch.jit.load(str(model), map_location=self.device)
        self.model = model.to(self.device)
        with contextlib.suppress(NotImplementedError, RuntimeError):  # exported programs have no eval mode
            self.model.eval()

    def _tensor(self, image: np.ndarray):
        h, w = image.shape[:2]
        ph, pw = (-h) % self.pad, (-w) % self.pad
        padded = np.pad(image.astype(np.float32), ((0, ph), (0, pw), (0, 0)), mode="edge")
        return self.torch.from_numpy(padded).permute(2, 0, 1)[None].to(self.device)

    def estimate(self, frame, transparent_mask=None, truth=None):
        h, w = frame.left.shape[:2]
        left, right = self._tensor(frame.left), self._tensor(frame.right)
        if self.onnx is not None:
            names = [i.name for i in self.onnx.get_inputs()]
            out = self.onnx.run(None, {names[0]: left.cpu().numpy(), names[1]: right.cpu().numpy()})[0]
            disparity = np.asarray(out, dtype=np.float32).reshape(out.shape[-2], out.shape[-1])[:h, :w]
            return disparity_to_depth(disparity, float(frame.K[0, 0]), frame.baseline)
        with self.torch.no_grad():
            out = self.model(left, right)
        disparity = out.reshape(out.shape[-2], out.shape[-1])[:h, :w].float().cpu().numpy()
        return disparity_to_depth(disparity, float(frame.K[0, 0]), frame.baseline)


#: name -> factory(**options).
ESTIMATORS = {"raw": RawDepth, "sgbm": SGBMDepth, "completion": CompletionDepth,
              "sim_learned_stereo": SimLearnedStereo, "learned_stereo": LearnedStereo}


def make_depth_estimator(name: str, **options: object) -> DepthEstimator:
    """The estimator called ``name``."""
    if name not in ESTIMATORS:
        raise UnknownNameError("depth estimator", name, list(ESTIMATORS))
    return ESTIMATORS[name](**options)
