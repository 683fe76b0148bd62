"""The red area of a fingertip frame, to sub-pixel accuracy, in three memory passes.

The quantity the paper thresholds (Sec. IV-B) is the red area the camera sees.
This detector measures it without an HSV conversion:

1. Redness x = R - G per pixel: 0 for grey and white at any illumination
   gain, negative for the bluish inside of the CAVS, large for red on either
   side of the hue wrap (orange-red, G > B, near hue 0; crimson, B > G, near
   hue 180). Blue is not used, so magenta and pink count as red too; the
   inside of a CAVS has neither.
2. Levels. The background level b and the red level r of x, and the
   background noise, are estimated for each frame from a histogram of x on
   evenly spaced rows holding about 5000 pixels (isodata split, then the mean of the red
   core). This makes the measure invariant to the illumination gain and
   tolerant of a gradient.
3. Soft membership. A pixel's red fraction is the ramp
   clip((x - t_lo) / (t_hi - t_lo), 0, 1) with t_lo = b + a (r - b) and
   t_hi = b + (1 - a)(r - b). An edge pixel that is a fraction alpha red has
   x = b + alpha (r - b), so the ramp is centred on alpha = 1/2: the error
   per edge pixel is odd about it, zero on average over edge positions and
   at most a. The margin a is 0.25, widened to keep t_lo ``noise_k``
   background sigmas above b.

The sum of the ramp is formed without writing it. With u = sat(R - G) and
t_lo >= 0, clip(u - t_lo, 0, D) = (|u - t_lo| - |u - t_hi| + D) / 2 for
D = t_hi - t_lo, so the area is (L(t_lo) - L(t_hi) + N D) / (2 D), where
L(t) is one ``cv2.norm(NORM_L1)`` of u against a constant array. u itself
is one ``cv2.subtract`` of two shifted views of the interleaved B, G, R bytes
(R of pixel i lines up with G of pixel i): no ``cv2.split`` copy. Only every
third byte of u is a pixel's redness; the constant arrays hold 0 at the other
two, whose terms then cancel between the two norms. Per frame that is one
write of 3N bytes and two reads of 6N: about three frame copies. The constant
arrays are cached per (size, threshold).

Specular highlights on a red face are white, so they read as not red: the
detector reports the red area *without* them, a known negative bias of about
the highlights' area (blend weight included); no hole filling is done, to
keep the pass count low. The tests and the benchmark measure the bias.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from typing import NamedTuple

import cv2
import numpy as np
import numpy.typing as npt

from cavs_tasks.errors import ConfigError
from cavs_tasks.perception.image import BgrImage, check_bgr_image

__all__ = ["DetectorConfig", "RedAreaDetector", "RedLevels"]

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class DetectorConfig:
    """Settings of :class:`RedAreaDetector`. Values of x = R - G are in DN.

    The paper gives no image-processing details; every value is an
    assumption, chosen on the frames of :mod:`cavs_tasks.perception.render`.

    Args:
        min_contrast_dn: Least red level above the background for the level
            rows to count as holding red. 40 DN is a quarter of the contrast of the
            default red paint at gain 1 (145 + 20 DN) and 2.5 sigma of
            8 DN noise on R - G at gain 0.5.
        edge_margin: The ramp margin a, as a fraction of the contrast. 0.25
            bounds the error per edge pixel to a quarter of a pixel.
        max_edge_margin: Upper bound on a (0.5 would be a hard threshold).
        noise_k: t_lo is at least this many background standard deviations
            above b: 3.5 leaves about 2e-4 of the background on the ramp.
        sample_px: About how many pixels the level rows hold (whole rows,
            evenly spaced). 5000 keeps their cost a fraction of one frame
            pass at 640 x 480.
        min_core_px: Least number of red-core pixels in the level rows for
            their levels to be used.
        core_fraction: Red-core pixels are above b + core_fraction (r1 - b),
            with r1 the mean above the split, so edge pixels barely bias r.
        isodata_iterations: Iterations of the two-class split t = (b + r1) / 2,
            started at the mean; 8 converges on the frames tested.
        fallback_background_dn: b used when the level rows hold no red (a
            frame without red, or red only between them): x of the default
            background, 115 - 135.
        fallback_red_dn: r used then: x of the default red paint, 185 - 40.
        chunk_px: Pixels processed per chunk. 65536 (192 kB of work buffer)
            keeps the buffer and the constant arrays in a 2 MB L2 cache
            between the subtraction and the two norms; measured 1.7x faster
            than one pass over a 640 x 480 frame.
        cache_size: Constant threshold arrays kept (each 3 bytes a pixel of
            a chunk).
    """

    min_contrast_dn: float = 40.0
    edge_margin: float = 0.1
    max_edge_margin: float = 0.45
    noise_k: float = 3.5
    sample_px: int = 5000
    min_core_px: int = 8
    core_fraction: float = 0.75
    isodata_iterations: int = 8
    fallback_background_dn: float = -20.0
    fallback_red_dn: float = 145.0
    chunk_px: int = 65536
    cache_size: int = 16

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_contrast_dn) and 1 <= self.min_contrast_dn <= 255):
            raise ConfigError(
                "detector.min_contrast_dn", "a number in [1, 255] DN", self.min_contrast_dn
            )
        if not 0 <= self.edge_margin <= self.max_edge_margin < 0.5:
            raise ConfigError(
                "detector.edge_margin",
                "0 <= edge_margin <= max_edge_margin < 0.5",
                (self.edge_margin, self.max_edge_margin),
            )
        if not (math.isfinite(self.noise_k) and self.noise_k >= 0):
            raise ConfigError("detector.noise_k", "a non-negative number", self.noise_k)
        if not 16 <= self.sample_px <= 10**7:
            raise ConfigError("detector.sample_px", "an integer in [16, 1e7]", self.sample_px)
        if not 1 <= self.isodata_iterations <= 100:
            raise ConfigError(
                "detector.isodata_iterations", "an integer in [1, 100]", self.isodata_iterations
            )
        if self.min_core_px < 1:
            raise ConfigError("detector.min_core_px", "a positive integer", self.min_core_px)
        if not 0 < self.core_fraction < 1:
            raise ConfigError("detector.core_fraction", "a fraction in (0, 1)", self.core_fraction)
        lo, hi = self.fallback_background_dn, self.fallback_red_dn
        if not (lo >= -255 and lo + self.min_contrast_dn <= hi <= 255):
            raise ConfigError(
                "detector.fallback_red_dn",
                "-255 <= fallback_background_dn < fallback_red_dn - min_contrast_dn, <= 255",
                (lo, hi),
            )
        if not 1 <= self.chunk_px <= 2**24:
            raise ConfigError("detector.chunk_px", "an integer in [1, 2**24]", self.chunk_px)
        if self.cache_size < 2:
            raise ConfigError("detector.cache_size", "an integer >= 2", self.cache_size)


class RedLevels(NamedTuple):
    """The levels of x = R - G in one frame, DN."""

    background: float
    """Mean x of the non-red pixels (b)."""
    red: float
    """Mean x of the red core (r)."""
    noise: float
    """Standard deviation of x over the non-red pixels."""


_BINS = np.arange(-255, 256, dtype=np.int64)
_BINS_SQ = _BINS.astype(np.float64) ** 2


class RedAreaDetector:
    """Measures the red area of BGR frames, with fractional edge pixels.

    Not thread-safe: it reuses one work buffer and a cache between calls.

    Args:
        config: Settings; the defaults suit the frames of
            :mod:`cavs_tasks.perception.render`.
    """

    def __init__(self, config: DetectorConfig | None = None) -> None:
        self.config = config or DetectorConfig()
        self._u: npt.NDArray[np.uint8] = np.zeros(0, np.uint8)
        self._consts: OrderedDict[tuple[int, int], npt.NDArray[np.uint8]] = OrderedDict()

    def red_area(self, frame: BgrImage) -> float:
        """The red area of ``frame``, px: the sum of per-pixel red fractions.

        Args:
            frame: H x W x 3 uint8 BGR image. A non-contiguous array is copied.

        Returns:
            The red area in pixels, as a Python float (0.0 when nothing is red).

        Raises:
            FrameError: If the frame is not a non-empty H x W x 3 uint8 array.
        """
        frame = np.ascontiguousarray(check_bgr_image(frame))
        t_lo, t_hi = self.thresholds(frame)
        n = frame.shape[0] * frame.shape[1]
        flat = frame.reshape(-1)
        size = 3 * n - 2  # byte 3i of R-view minus G-view is pixel i
        chunk = min(self.config.chunk_px * 3, size)
        u = self._u if self._u.size >= chunk else np.empty(chunk, np.uint8)
        self._u = u
        c_lo, c_hi = self._const(chunk, t_lo), self._const(chunk, t_hi)
        diff = 0.0
        # Chunks keep u and the constants in the L2 cache between the passes.
        for start in range(0, size, chunk):
            m = min(chunk, size - start)
            part = u[:m]
            cv2.subtract(flat[start + 2 : start + 2 + m], flat[start + 1 : start + 1 + m], dst=part)
            diff += cv2.norm(part, c_lo[:m], cv2.NORM_L1) - cv2.norm(part, c_hi[:m], cv2.NORM_L1)
        span = t_hi - t_lo
        return float((diff + n * span) / (2 * span))

    def _const(self, size: int, value: int) -> npt.NDArray[np.uint8]:
        """A cached array of ``size`` bytes holding ``value`` at every third byte, else 0."""
        key = (size, value)
        const = self._consts.get(key)
        if const is None:
            const = np.zeros(size, np.uint8)
            const[::3] = value
            self._consts[key] = const
            while len(self._consts) > self.config.cache_size:
                self._consts.popitem(last=False)
        else:
            self._consts.move_to_end(key)
        return const

    def thresholds(self, frame: BgrImage) -> tuple[int, int]:
        """The ramp (t_lo, t_hi) in x = R - G for ``frame``, DN; 1 <= t_lo < t_hi.

        Raises:
            FrameError: If the frame is not a non-empty H x W x 3 uint8 array.
        """
        cfg = self.config
        levels = self.levels(frame)
        if levels is None:
            levels = RedLevels(cfg.fallback_background_dn, cfg.fallback_red_dn, 0.0)
        contrast = levels.red - levels.background
        margin = max(cfg.edge_margin, cfg.noise_k * levels.noise / contrast)
        margin = min(margin, cfg.max_edge_margin)
        t_lo = max(round(levels.background + margin * contrast), 1)
        t_hi = max(round(levels.background + (1 - margin) * contrast), t_lo + 1)
        return t_lo, t_hi

    def levels(self, frame: BgrImage) -> RedLevels | None:
        """Background and red levels of x on evenly spaced rows, or None if they hold no red.

        Raises:
            FrameError: If the frame is not a non-empty H x W x 3 uint8 array.
        """
        frame = check_bgr_image(frame)
        h, w, _ = frame.shape
        # Whole rows: sequential reads stay fast when the frame is not cached.
        step = max(1, h // max(1, -(-self.config.sample_px // w)))
        rows = frame[step // 2 :: step]
        x = np.subtract(rows[..., 2], rows[..., 1], dtype=np.int16)
        hist = np.bincount(x.ravel() + 255, minlength=511)
        return self._levels(hist)

    def _levels(self, hist: IntArray) -> RedLevels | None:
        """Two-class levels from a histogram of x over -255..255 (isodata split)."""
        cfg = self.config
        n = np.cumsum(hist)
        s = np.cumsum(hist * _BINS)
        total_n, total_s = int(n[-1]), int(s[-1])

        def split(t: float) -> tuple[int, float, float]:
            """Last bin at or below t, and the means below and above it."""
            k = min(max(math.floor(t) + 255, 0), 509)
            nk, sk = int(n[k]), int(s[k])
            lo = sk / nk if nk else math.nan
            hi = (total_s - sk) / (total_n - nk) if nk < total_n else math.nan
            return k, lo, hi

        k, b, r1 = split(total_s / total_n)  # the mean lies between the two modes
        for _ in range(cfg.isodata_iterations):
            if math.isnan(b) or math.isnan(r1):
                return None
            k_next, b_next, r1_next = split((b + r1) / 2)
            if k_next == k:
                break
            k, b, r1 = k_next, b_next, r1_next
        if math.isnan(b) or math.isnan(r1) or r1 - b < cfg.min_contrast_dn:
            return None
        kc = min(math.floor(b + cfg.core_fraction * (r1 - b)) + 255, 510)
        n_core = total_n - int(n[kc])
        if n_core < cfg.min_core_px:
            return None
        red = (total_s - int(s[kc])) / n_core
        sq = float(np.dot(hist[: k + 1], _BINS_SQ[: k + 1]))
        var = max(sq / int(n[k]) - b * b, 0.0)
        return RedLevels(background=b, red=red, noise=math.sqrt(var))
