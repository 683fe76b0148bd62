"""The red area of a fingertip frame, to sub-pixel accuracy, in about three frame passes.

The quantity the paper thresholds (Sec. IV-B) is the red area the camera sees.
This detector measures it without an HSV conversion:

1. Redness x = R - G per pixel: 0 for grey and white at any illumination
   gain, negative for the bluish inside of the CAVS, large for red on either
   side of the hue wrap (orange-red, G > B, near hue 0; crimson, B > G, near
   hue 180). Blue is not used, so magenta and pink count as red too; the
   inside of a CAVS has neither. x is lower for reds toward orange than for
   crimson of the same saturation (hue 6: 119 DN, hue 174: 149 DN at
   S = 200, V = 190), so in a frame mixing such reds the orange ones may
   count only partly.
2. Levels. The background level b and the red level r of x, and the
   background noise, are estimated for each frame from a histogram of x on
   two rows, or if they hold no red on evenly spaced rows holding about
   5000 pixels (isodata split, then the mean of the red core). This makes
   the measure invariant to the illumination gain and tolerant of a
   gradient. Without red in those rows, r is b plus a nominal contrast.
3. Soft membership. A pixel's red fraction is the ramp
   clip((x - t_lo) / (t_hi - t_lo), 0, 1) with t_lo = b + a (r - b) and
   t_hi = b + (1 - a)(r - b). An edge pixel that is a fraction alpha red has
   x = b + alpha (r - b), so the ramp is centred on alpha = 1/2: the error
   per edge pixel is odd about it, zero on average over edge positions and
   at most a. The margin a is 0.1, widened to keep t_lo ``noise_k``
   background sigmas above b (to about 0.25 with 8 DN noise at gain 1).
   Interior pixels saturate at 1, so an error in r hardly matters.

The sum of the ramp is formed without writing it. With u = sat(R - G) and
t_lo >= 0, clip(u - t_lo, 0, D) = (|u - t_lo| - |u - t_hi| + D) / 2 for
D = t_hi - t_lo, so the area is (L(t_lo) - L(t_hi) + N D) / (2 D), where
L(t) is one ``cv2.norm(NORM_L1)`` of u against a constant array. u itself
is one ``cv2.subtract`` of two shifted views of the interleaved B, G, R bytes
(R of pixel i lines up with G of pixel i): no ``cv2.split`` copy. Only every
third byte of u is a pixel's redness; the constant arrays hold 0 at the other
two, whose terms then cancel between the two norms. Per frame that is one
write of 3N bytes and two reads of 6N, done in chunks that stay in the L2
cache; the constant arrays are cached per (size, threshold). Measured by
``benchmarks/bench_red_area.py``.

Specular highlights on a red face are white, so they read as not red: the
detector reports the red area *without* them, a known negative bias of about
the highlights' area (blend weight included); no hole filling is done, to
keep the pass count low. The tests and the benchmark measure the bias.
"""

from __future__ import annotations

import itertools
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
            rows to count as holding red. 40 DN is a quarter of the
            contrast of the default red paint at gain 1 (145 + 20 DN),
            half of it at gain 0.5, and 3.5 sigma of 8 DN sensor noise on
            R - G (11.3 DN).
        edge_margin: The least ramp margin a, as a fraction of the contrast.
            0.1 bounds the error per edge pixel to a tenth of a pixel on
            clean frames; noise widens a (``noise_k``).
        max_edge_margin: Upper bound on a (0.5 would be a hard threshold).
        noise_k: t_lo is at least this many background standard deviations
            above b: 3.5 leaves about 2e-4 of the background on the ramp.
        quick_rows: Rows tried first for the levels; if they hold no red
            core, rows holding ``sample_px`` pixels are used. 2 rows cost a
            third of the full sample and suffice for faces spanning the image.
        sample_px: About how many pixels the level rows hold (whole rows,
            evenly spaced). 5000 keeps their cost a fraction of one frame
            pass at 640 x 480.
        min_core_px: Least number of red-core pixels in the level rows for
            their levels to be used.
        core_fraction: Red-core pixels are above b + core_fraction (r1 - b),
            with r1 the mean above the split, so edge pixels barely bias r.
        isodata_iterations: Most iterations of the two-class split
            t = (b + r1) / 2, started at the mean; it stops when t no longer
            changes bin (2 to 4 iterations on the frames tested). A split
            that has not converged counts as no red.
        fallback_contrast_dn: When the level rows hold no red (a frame
            without red, or red only between them), r is taken as b plus
            this; b and the noise are still measured. 165 DN is the contrast
            of the default paint on the default background at gain 1
            ((185 - 40) - (115 - 135)).
        threshold_step_dn: The ramp ends are multiples of this (t_lo rounded
            up, to stay above the noise), so that frames share a few cached
            constant arrays. 4 DN moves the ramp centre by at most 2 DN,
            0.012 px per edge pixel at the default contrast of 165 DN.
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
    quick_rows: int = 2
    sample_px: int = 5000
    min_core_px: int = 8
    core_fraction: float = 0.75
    isodata_iterations: int = 8
    fallback_contrast_dn: float = 165.0
    threshold_step_dn: int = 4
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
        if not 0 <= self.quick_rows <= 4096:
            raise ConfigError("detector.quick_rows", "an integer in [0, 4096]", self.quick_rows)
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
        if not (
            math.isfinite(self.fallback_contrast_dn)
            and self.min_contrast_dn <= self.fallback_contrast_dn <= 510
        ):
            raise ConfigError(
                "detector.fallback_contrast_dn",
                "a number in [min_contrast_dn, 510] DN",
                self.fallback_contrast_dn,
            )
        if not 1 <= self.threshold_step_dn <= 64:
            raise ConfigError(
                "detector.threshold_step_dn", "an integer in [1, 64]", self.threshold_step_dn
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


#: Frames with fewer pixels are measured with numpy (and no chunk is shorter).
_MIN_PASS_PX = 64

_BINS = np.arange(-255, 256, dtype=np.int64)
_BINS_SQ = _BINS**2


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
        t_lo, t_hi = self._ramp(self._levels_of(frame))
        span = t_hi - t_lo
        n = frame.shape[0] * frame.shape[1]
        if n < _MIN_PASS_PX:
            # OpenCV's bindings read arrays this short as scalars: use numpy.
            x = frame[..., 2].astype(np.int64) - frame[..., 1]
            return float(np.clip(x - t_lo, 0, span).sum() / span)
        flat = frame.reshape(-1)
        size = 3 * n - 2  # byte 3i of R-view minus G-view is pixel i
        chunk = min(self.config.chunk_px * 3, size)
        bounds = [*range(0, size, chunk), size]
        if len(bounds) > 2 and bounds[-1] - bounds[-2] < 3 * _MIN_PASS_PX:
            del bounds[-2]  # no tiny last chunk: it joins the one before
        longest = max(b - a for a, b in itertools.pairwise(bounds))
        if self._u.size < longest:
            self._u = np.empty(longest, np.uint8)
        u = self._u
        c_lo, c_hi = self._const(longest, t_lo), self._const(longest, t_hi)
        diff = 0.0
        # Chunks keep u and the constants in the L2 cache between the passes.
        for start, end in itertools.pairwise(bounds):
            m = end - start
            part = u[:m]
            cv2.subtract(flat[start + 2 : end + 2], flat[start + 1 : end + 1], dst=part)
            diff += cv2.norm(part, c_lo[:m], cv2.NORM_L1) - cv2.norm(part, c_hi[:m], cv2.NORM_L1)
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

        Both are multiples of ``threshold_step_dn`` within [1, 255].

        Raises:
            FrameError: If the frame is not a non-empty H x W x 3 uint8 array.
        """
        return self._ramp(self._levels_of(check_bgr_image(frame)))

    def levels(self, frame: BgrImage) -> RedLevels | None:
        """Background and red levels of x on evenly spaced rows, or None if they hold no red.

        Raises:
            FrameError: If the frame is not a non-empty H x W x 3 uint8 array.
        """
        found = self._levels_of(check_bgr_image(frame))
        return None if math.isnan(found.red) else found

    def _ramp(self, levels: RedLevels) -> tuple[int, int]:
        """Integer ramp ends from the levels; a NaN red level means b + fallback contrast."""
        cfg = self.config
        if math.isnan(levels.red):
            contrast = cfg.fallback_contrast_dn
        else:
            contrast = levels.red - levels.background
        margin = max(cfg.edge_margin, cfg.noise_k * levels.noise / contrast)
        margin = min(margin, cfg.max_edge_margin)
        q = cfg.threshold_step_dn
        t_lo = min(max(q * math.ceil((levels.background + margin * contrast) / q), 1), 254)
        t_hi = min(max(q * round((levels.background + (1 - margin) * contrast) / q), t_lo + 1), 255)
        return t_lo, t_hi

    def _levels_of(self, frame: BgrImage) -> RedLevels:
        """Levels without the input check; red is NaN when no red was found.

        Tries ``quick_rows`` rows first (enough for red that spans the
        height, as the CAVS faces do), then rows holding ``sample_px`` pixels.
        """
        h, w, _ = frame.shape
        quick = self.config.quick_rows
        full = max(1, -(-self.config.sample_px // w))
        found = RedLevels(0.0, math.nan, 0.0)
        for count in (quick, full) if 0 < quick < full else (full,):
            # Whole rows: sequential reads stay fast when the frame is not cached.
            step = max(1, h // count)
            rows = frame[step // 2 :: step]
            x = np.subtract(rows[..., 2], rows[..., 1], dtype=np.int16)
            x += 255
            found = self._split(np.bincount(x.ravel(), minlength=511))
            if not math.isnan(found.red):
                break
        return found

    def _split(self, hist: IntArray) -> RedLevels:
        """Two-class levels from a histogram of x over -255..255 (isodata split).

        Without a red class, the background is the whole histogram and red is NaN.
        """
        cfg = self.config
        acc = np.add.accumulate  # the ufunc method: less call overhead than np.cumsum
        n = acc(hist)
        s = acc(hist * _BINS)
        q = acc(hist * _BINS_SQ)
        total_n, total_s = int(n[510]), int(s[510])
        k = min(max(math.floor(total_s / total_n) + 255, 0), 510)  # between the modes
        red = math.nan
        for _ in range(cfg.isodata_iterations + 1):
            nk = int(n[k])
            if nk in (0, total_n):
                break
            b = int(s[k]) / nk
            r1 = (total_s - int(s[k])) / (total_n - nk)
            k_next = min(max(math.floor((b + r1) / 2) + 255, 0), 510)
            if k_next == k:
                if r1 - b >= cfg.min_contrast_dn:
                    kc = min(math.floor(b + cfg.core_fraction * (r1 - b)) + 255, 510)
                    n_core = total_n - int(n[kc])
                    if n_core >= cfg.min_core_px:
                        red = (total_s - int(s[kc])) / n_core
                break
            k = k_next
        if math.isnan(red):
            k = 510  # no red: the whole histogram is background
        nk = int(n[k])
        mean = int(s[k]) / nk
        var = max(float(q[k]) / nk - mean * mean, 0.0)
        return RedLevels(background=mean, red=red, noise=math.sqrt(var))
