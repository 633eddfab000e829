"""The colour words of a detection prompt, and how much of a proposal shows them (SIMULATION: the
part of an open-vocabulary detector's text-image matching that reads "red" in "red cup").

A prompt's colour words are those of its words that name a colour of ``config/liquids.yaml``
whose hue is saturated enough to be seen (:data:`MIN_CHROMA`: "clear" is not a hue). A pixel
shows a colour where its chromaticity (its RGB over their sum, less the grey point) is at least
:data:`MIN_CHROMA` from grey, within :data:`MAX_HUE_ANGLE` of the colour's own direction, and the
pixel is not too dark to tell (:data:`MIN_BRIGHTNESS`). Through a glass the colour is its liquid's
(the renderer colours what is seen through a liquid by absorption), on an opaque object its body's.
"""

from __future__ import annotations

import re

import numpy as np

#: A chromaticity this far from grey (units of r / (r + g + b)) has a hue; a glass's own faint tint
#: (0.03) and the textured grey supports (0.0) do not.
MIN_CHROMA = 0.05
#: A pixel's hue within this angle (degrees, in the chromaticity plane) of a colour's shows it.
MAX_HUE_ANGLE = 25.0
#: Pixels darker than this (sum of the 8-bit channels) carry no reliable hue.
MIN_BRIGHTNESS = 60


def _direction(rgb) -> np.ndarray | None:
    """The unit chromaticity direction of ``rgb`` (None when it is too near grey to have a hue)."""
    rgb = np.asarray(rgb, float)
    chroma = rgb / max(float(rgb.sum()), 1e-9) - 1.0 / 3.0
    norm = float(np.linalg.norm(chroma))
    return chroma / norm if norm >= MIN_CHROMA else None


def prompt_colours(prompt: str, colours: dict[str, tuple[float, float, float]]) -> list[np.ndarray]:
    """The hue directions of the colours that ``prompt``'s words name ("red_cup", "the red cup": red),
    from ``colours`` (name: RGB in [0, 1]); colours without a hue are left out."""
    out = []
    for word in re.split(r"[^a-z]+", prompt.lower()):
        if word in colours:
            direction = _direction(colours[word])
            if direction is not None:
                out.append(direction)
    return out


def _shows(pixels: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Which of ``pixels`` (N, 3, 8-bit) show the hue ``direction``."""
    pixels = pixels.astype(float)
    total = pixels.sum(axis=1)
    chroma = pixels / np.maximum(total, 1.0)[:, None] - 1.0 / 3.0
    norm = np.linalg.norm(chroma, axis=1)
    cos = chroma @ direction / np.maximum(norm, 1e-9)
    return (total >= MIN_BRIGHTNESS) & (norm >= MIN_CHROMA) & (cos >= np.cos(np.radians(MAX_HUE_ANGLE)))


def colour_pixels(rgb: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Which pixels (H, W) of the image ``rgb`` (H, W, 3 uint8) show the hue ``direction``."""
    return _shows(rgb.reshape(-1, 3), direction).reshape(rgb.shape[:2])


def body_pixels(rgb: np.ndarray, color) -> np.ndarray | None:
    """Which pixels (H, W) of the image ``rgb`` (H, W, 3 uint8) show an opaque body of ``color`` (RGB
    in [0, 1]): its hue (:data:`MAX_HUE_ANGLE`) at no less than half its chroma (shading changes a
    surface's brightness, not its chromaticity; a paler surface of the same hue, a wooden shelf
    behind an orange bottle, has less). None for a body without a hue (white, grey)."""
    direction = _direction(color)
    if direction is None:
        return None
    rgb_ = np.asarray(color, float)
    chroma = float(np.linalg.norm(rgb_ / max(float(rgb_.sum()), 1e-9) - 1.0 / 3.0))
    pixels = rgb.reshape(-1, 3).astype(float)
    norm = np.linalg.norm(pixels / np.maximum(pixels.sum(axis=1), 1.0)[:, None] - 1.0 / 3.0, axis=1)
    return (_shows(rgb.reshape(-1, 3), direction) & (norm >= 0.5 * chroma)).reshape(rgb.shape[:2])


def colour_share(rgb: np.ndarray, mask: np.ndarray, direction: np.ndarray) -> float:
    """The share of ``mask``'s pixels of the image ``rgb`` (H, W, 3 uint8) that show the hue
    ``direction`` (:func:`prompt_colours`); 0 for an empty mask."""
    if not mask.any():
        return 0.0
    return float(_shows(rgb[mask], direction).mean())


def prompt_pixels(rgb: np.ndarray, prompt: str, colours: dict[str, tuple[float, float, float]]
                  ) -> np.ndarray | None:
    """Which pixels (H, W) of the image ``rgb`` show every hue that ``prompt``'s colour words name
    (:func:`prompt_colours`); None when it names none."""
    directions = prompt_colours(prompt, colours)
    if not directions:
        return None
    return np.logical_and.reduce([colour_pixels(rgb, d) for d in directions])
