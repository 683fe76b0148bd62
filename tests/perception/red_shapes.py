"""Test frames drawn without render.py: polygons of known area, in reds across the hue wrap.

A polygon is drawn with cv2.fillPoly on a grid ``SUPER`` times finer and
averaged down over SUPER x SUPER blocks, which gives every pixel its covered fraction; the
frame blends background and red by it, so the true red area is the sum of
the coverage, exactly.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

SUPER = 8
BACKGROUND = (150, 135, 115)


def red_bgr(hue: int, saturation: int = 200, value: int = 190) -> tuple[int, int, int]:
    """The BGR colour of an OpenCV HSV colour (hue 0-180)."""
    hsv = np.array([[[hue, saturation, value]]], np.uint8)
    b, g, r = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0, 0]
    return int(b), int(g), int(r)


def coverage(
    shape: tuple[int, int], polygons: list[npt.NDArray[np.float64]], hard: bool = False
) -> npt.NDArray[np.float64]:
    """Fraction of each pixel inside the polygons (vertices in px, x then y)."""
    h, w = shape
    k = 1 if hard else SUPER
    big = np.zeros((h * k, w * k), np.uint8)
    pts = [np.round(np.asarray(p) * k).astype(np.int32) for p in polygons]
    cv2.fillPoly(big, pts, 255)
    if hard:
        return big.astype(np.float64) / 255
    out: npt.NDArray[np.float64] = big.reshape(h, k, w, k).mean(axis=(1, 3)) / 255
    return out


def frame(
    cover: npt.NDArray[np.float64],
    red: tuple[int, int, int],
    *,
    gain: float = 1.0,
    gradient: tuple[float, float] = (0.0, 0.0),
    noise: float = 0.0,
    highlights: list[tuple[int, int, int]] | None = None,
    seed: int = 0,
) -> npt.NDArray[np.uint8]:
    """A BGR frame: background and ``red`` blended by ``cover``, lit and noisy.

    Args:
        cover: Coverage fractions, H x W.
        red: Red colour, BGR.
        gain: Global illumination gain.
        gradient: Relative gain change across the width and the height.
        noise: Gaussian noise sigma, DN.
        highlights: White discs (x, y, radius px) drawn on top, fully white.
        seed: Noise seed.
    """
    h, w = cover.shape
    s = (np.arange(w) + 0.5) / w - 0.5
    t = (np.arange(h) + 0.5) / h - 0.5
    light = gain * (1 + gradient[0] * s[None, :] + gradient[1] * t[:, None])
    bg = np.asarray(BACKGROUND, np.float64)
    img = bg + cover[..., None] * (np.asarray(red, np.float64) - bg)
    img = img * light[..., None]
    if highlights:
        mask = np.zeros((h, w), np.uint8)
        for x, y, radius in highlights:
            cv2.circle(mask, (x, y), radius, 255, -1)
        img[mask > 0] = 245.0 * light[mask > 0][:, None]
    if noise:
        img = img + np.random.default_rng(seed).normal(0.0, noise, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def star(cx: float, cy: float, r_out: float, r_in: float, n: int = 5) -> npt.NDArray[np.float64]:
    """A star polygon with non-integer vertices."""
    angles = np.arange(2 * n) * np.pi / n + 0.3
    radii = np.where(np.arange(2 * n) % 2 == 0, r_out, r_in)
    return np.stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)], axis=1)


def band(x0: float, x1: float, h: int) -> npt.NDArray[np.float64]:
    """A full-height vertical band from column x0 to x1 (px edge coordinates)."""
    return np.array([[x0, 0.0], [x1, 0.0], [x1, float(h)], [x0, float(h)]])
