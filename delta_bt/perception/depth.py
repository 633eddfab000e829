"""Depth estimators (a registry; the configuration picks one by name). Each takes a stereo frame
(the rectified images, intrinsics and baseline) and nothing else, so a real network's adapter and a
simulated stand-in are interchangeable.

* ``raw``: the stereo sensor's own depth (fails on glass: it reads the background or nothing).
* ``sgbm``: OpenCV semi-global block matching on the rectified pair.
* ``completion``: depth completion: the raw depth's holes filled from around them (the ClearGrasp
  baseline's role, without its learned transparency mask and normals).
* ``learned_stereo``: adapter for a FoundationStereo-class network (TorchScript, torch.export or ONNX).
* ``sim_learned_stereo``: SIMULATION: the stand-in for a learned stereo network, from the images:
  dense matching (:mod:`delta_bt.perception.image_stereo`) refined on glass by a small network
  trained on the simulator's renders (:mod:`delta_bt.perception.stereo_net`), with the calibrated
  errors of :mod:`delta_bt.perception.stereo_error` (``config/perception.yaml``).
* ``image_stereo``: the dense matching alone (SGBM both ways with a left-right check).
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
    #: The widest disparity (px) it searches, None where it sets no limit of its own.
    max_disparity: float | None = None

    @abstractmethod
    def estimate(self, frame: StereoFrame) -> np.ndarray:
        """Depth (H, W) of ``frame``'s left image."""

    def nearest(self, fx: float, baseline: float) -> float:
        """The nearest depth (m) it can return for a camera of focal length ``fx`` (px) and stereo
        ``baseline`` (m): nearer surfaces match beyond its disparity range and have no depth (0: no
        limit of its own; the camera's still holds)."""
        return 0.0 if self.max_disparity is None else fx * baseline / self.max_disparity


def disparity_to_depth(disparity: np.ndarray, fx: float, baseline: float) -> np.ndarray:
    """Depth (m) from disparity (px); non-positive and unknown disparities are unknown."""
    depth = np.full(disparity.shape, np.nan)
    good = np.isfinite(disparity) & (disparity > 0.5)
    depth[good] = fx * baseline / disparity[good]
    return depth


class RawDepth(DepthEstimator):
    """The sensor's depth map as it is."""

    name = "raw"

    def __init__(self, seed: int = 0) -> None:
        pass

    def estimate(self, frame):
        if frame.depth is None:
            raise PerceptionError("the camera gives no depth map of its own; choose another depth estimator")
        return frame.depth.astype(float)


class SGBMDepth(DepthEstimator):
    """Semi-global matching (OpenCV) on the rectified pair."""

    name = "sgbm"

    def __init__(self, num_disparities: int = 128, block_size: int = 5, seed: int = 0) -> None:
        self.max_disparity = num_disparities
        self.matcher = cv2.StereoSGBM_create(minDisparity=0, numDisparities=num_disparities, blockSize=block_size,
                                             P1=8 * 3 * block_size**2, P2=32 * 3 * block_size**2,
                                             uniquenessRatio=10, speckleWindowSize=100, speckleRange=2,
                                             mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY)

    def estimate(self, frame):
        left = cv2.cvtColor(frame.left, cv2.COLOR_RGB2GRAY)
        right = cv2.cvtColor(frame.right, cv2.COLOR_RGB2GRAY)
        disparity = self.matcher.compute(left, right).astype(np.float32) / 16.0
        return disparity_to_depth(disparity, float(frame.K[0, 0]), frame.baseline)


class CompletionDepth(DepthEstimator):
    """Depth completion: the base estimator's holes (no reading) filled from the depth around them."""

    name = "completion"

    def __init__(self, base: DepthEstimator | None = None, seed: int = 0) -> None:
        self.base = base if base is not None else RawDepth()

    def nearest(self, fx: float, baseline: float) -> float:
        return self.base.nearest(fx, baseline)

    def estimate(self, frame):
        depth = self.base.estimate(frame)
        holes = ~np.isfinite(depth)
        if not holes.any() or holes.all():
            return depth
        scale = float(np.nanmax(depth))
        known = np.where(holes, 0.0, depth / scale)
        filled = cv2.inpaint((known * 65535).astype(np.uint16), holes.astype(np.uint8), 7,
                             cv2.INPAINT_TELEA).astype(float) / 65535 * scale
        return np.where(holes, filled, depth)


class SimLearnedStereo(DepthEstimator):
    """SIMULATION: the stand-in for a learned stereo network (FoundationStereo), from the images
    alone: the dense matcher's disparity (:class:`delta_bt.perception.image_stereo.ImageStereo`),
    where the small refinement network trained on the simulator's renders
    (:mod:`delta_bt.perception.stereo_net`) finds a transparent surface its disparity instead, then
    the calibrated error model of ``config/perception.yaml`` (:mod:`delta_bt.perception.stereo_error`).

    Args:
        scale: multiplies the error model's magnitudes (0: the reconstruction alone).
        seed: the error model's seed.
        model: the error model (default: ``config/perception.yaml``'s ``learned_stereo``).
        weights: the refinement network's weights (default: the shipped ones).
    """

    name = "sim_learned_stereo"
    #: A pixel whose transparency probability passes this takes the network's disparity.
    GLASS_PROBABILITY = 0.5

    def __init__(self, scale: float = 1.0, seed: int = 0, model=None, weights=None) -> None:
        from delta_bt.perception.calibration import load_perception_config
        from delta_bt.perception.image_stereo import ImageStereo
        from delta_bt.perception.stereo_net import WEIGHTS, shared_refiner

        self.model = (model or load_perception_config().learned_stereo).scaled(scale)
        self.matcher = ImageStereo()
        self.max_disparity = self.matcher.num_disparities  # the network refines the matcher's disparity
        self.refiner = shared_refiner(weights or WEIGHTS)
        self.rng = np.random.default_rng(seed)

    def disparity(self, frame) -> tuple[np.ndarray, np.ndarray]:
        """(disparity (px, 0 unknown) before the error model, the pixels taken for glass)."""
        grey = [cv2.cvtColor(im, cv2.COLOR_RGB2GRAY) for im in (frame.left, frame.right)]
        matched = self.matcher.disparity(*grey)
        refined, glass_probability = self.refiner.refine(frame.left, matched)
        glass = glass_probability > self.GLASS_PROBABILITY
        return np.where(glass, refined, matched), glass

    def estimate(self, frame):
        from delta_bt.perception.stereo_error import degrade

        disparity, glass = self.disparity(frame)
        disparity = np.where(disparity > 0, disparity, np.nan)
        return disparity_to_depth(degrade(disparity, glass, self.model, self.rng), float(frame.K[0, 0]),
                                  frame.baseline)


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

    def __init__(self, model: str | Path | object, pad: int = 32, device: str | None = None, seed: int = 0) -> None:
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

    def estimate(self, frame):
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
def _image_stereo(seed: int = 0):
    from delta_bt.perception.image_stereo import ImageStereo

    return ImageStereo()


ESTIMATORS = {"raw": RawDepth, "sgbm": SGBMDepth, "completion": CompletionDepth, "image_stereo": _image_stereo,
              "sim_learned_stereo": SimLearnedStereo, "learned_stereo": LearnedStereo}


def make_depth_estimator(name: str, **options: object) -> DepthEstimator:
    """The estimator called ``name``."""
    if name not in ESTIMATORS:
        raise UnknownNameError("depth estimator", name, list(ESTIMATORS))
    return ESTIMATORS[name](**options)
