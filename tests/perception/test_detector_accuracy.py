"""RedAreaDetector accuracy on frames drawn independently of render.py (see red_shapes.py).

Tolerance of the area ratio: 0.01 absolute, one percentage point of r_img.
The paper states r_img in percent and its controller dead band (eq. (12),
eps = 0.5) in percentage points, so "within 1 %" is read as 0.01 on the
fraction; the measured errors are several times smaller.
"""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest
import red_shapes as rs

from cavs_tasks.perception import RedAreaDetector, hsv_red_area

RATIO_TOL = 0.01
SIZES = [(240, 320), (480, 640), (249, 333)]
HUES = [0, 5, 175, 179]  # OpenCV hue: both sides of the wrap


def _bands(h: int, w: int, fraction: float) -> list[np.ndarray]:
    """A centred full-height band covering ``fraction`` of the width (non-integer edges)."""
    half = fraction * w / 2
    return [rs.band(w / 2 - half + 0.37, w / 2 + half + 0.37, h)]


@pytest.mark.parametrize("hue", HUES)
def test_hard_edged_polygon_is_counted_exactly(hue: int) -> None:
    cover = rs.coverage((240, 320), [rs.star(150.3, 121.7, 90, 40)], hard=True)
    frame = rs.frame(cover, rs.red_bgr(hue))
    assert RedAreaDetector().red_area(frame) == pytest.approx(cover.sum(), abs=1e-6)


@pytest.mark.parametrize("hue", HUES)
def test_subpixel_edges_within_ramp_margin(hue: int) -> None:
    cover = rs.coverage((240, 320), [rs.star(160.4, 118.9, 100, 45), rs.band(10.3, 30.8, 240)])
    frame = rs.frame(cover, rs.red_bgr(hue))
    det = RedAreaDetector()
    area = det.red_area(frame)
    edge_px = np.count_nonzero((cover > 0) & (cover < 1))
    # Without noise each edge pixel is off by at most the ramp margin (0.1)
    # plus the threshold rounding; the errors of opposite sign mostly cancel.
    assert abs(area - cover.sum()) <= 0.15 * edge_px
    # And clearly better than whole-pixel counting.
    assert abs(area - cover.sum()) < abs(hsv_red_area(frame) - cover.sum())


CASES = list(
    itertools.product(
        SIZES,
        [0.0, 4.0, 8.0],  # noise sigma, DN
        [0.5, 1.0, 1.5],  # gain
        [(0.0, 0.0), (0.3, -0.2)],  # gradient
    )
)


@pytest.mark.parametrize(("size", "noise", "gain", "gradient"), CASES)
def test_area_ratio_within_tolerance(
    size: tuple[int, int], noise: float, gain: float, gradient: tuple[float, float]
) -> None:
    h, w = size
    det = RedAreaDetector()
    red = rs.red_bgr(HUES[hash((size, noise, gain)) % len(HUES)])
    spots = [(int(0.1 * w), int(0.2 * h), 2), (int(0.9 * w), int(0.7 * h), 2)]  # off the bands
    ref_cover = rs.coverage(size, _bands(h, w, 0.5))
    ref = det.red_area(rs.frame(ref_cover, red, gain=gain, gradient=gradient, noise=noise))
    for i, fraction in enumerate((0.06, 0.2, 0.33, 0.57)):
        cover = rs.coverage(size, _bands(h, w, fraction))
        img = rs.frame(
            cover, red, gain=gain, gradient=gradient, noise=noise, highlights=spots, seed=i + 1
        )
        ratio = det.red_area(img) / ref
        assert ratio == pytest.approx(cover.sum() / ref_cover.sum(), abs=RATIO_TOL)


@pytest.mark.parametrize("noise", [0.0, 8.0])
def test_polygon_area_relative_error_small(noise: float) -> None:
    cover = rs.coverage((480, 640), [rs.star(300.2, 250.6, 180, 90, n=7)])
    area = RedAreaDetector().red_area(rs.frame(cover, rs.red_bgr(178), noise=noise, seed=3))
    assert area == pytest.approx(cover.sum(), rel=0.005)


def test_red_on_both_sides_of_the_hue_wrap_counts_fully() -> None:
    # Reds near hue 0 and near 180 in one frame. (R - G is lower toward
    # orange, so far more orange reds mixed in one frame count partly; see
    # the detector's docstring.)
    h, w = 120, 160
    img = rs.frame(np.zeros((h, w)), rs.red_bgr(0))
    img[:, 20:60] = rs.red_bgr(2)
    img[:, 60:100] = rs.red_bgr(178)
    img[:, 100:110] = rs.red_bgr(1)
    assert RedAreaDetector().red_area(img) == pytest.approx(90 * h, abs=1e-6)


def test_no_red_frame_measures_zero_despite_noise() -> None:
    det = RedAreaDetector()
    for gain in (0.5, 1.0, 1.5):
        img = rs.frame(np.zeros((240, 320)), rs.red_bgr(0), gain=gain, noise=8.0, seed=5)
        assert det.red_area(img) < 1.0


def test_highlights_off_the_face_add_nothing() -> None:
    cover = rs.coverage((240, 320), _bands(240, 320, 0.4))
    spots = [(30, 40, 3), (290, 200, 3), (40, 210, 2)]
    det = RedAreaDetector()
    plain = det.red_area(rs.frame(cover, rs.red_bgr(0)))
    lit = det.red_area(rs.frame(cover, rs.red_bgr(0), highlights=spots))
    assert lit == pytest.approx(plain, abs=0.5)


def test_highlights_on_the_face_are_a_measured_negative_bias() -> None:
    # Documented behaviour: white highlights read as not red, so the area
    # loses their (drawn) area; nothing else changes.
    cover = rs.coverage((240, 320), _bands(240, 320, 0.4))
    spots = [(160, 60, 3), (150, 120, 2), (170, 200, 3)]
    det = RedAreaDetector()
    plain = det.red_area(rs.frame(cover, rs.red_bgr(0)))
    lit = det.red_area(rs.frame(cover, rs.red_bgr(0), highlights=spots))
    mask = np.zeros((240, 320), np.uint8)
    for x, y, r in spots:
        cv2.circle(mask, (x, y), r, 255, -1)
    # The highlights shift the levels slightly (one lies on a level row), which
    # moves the band edges' fractions by a few hundredths: 10 % tolerance.
    assert plain - lit == pytest.approx(np.count_nonzero(mask), rel=0.1)


def test_non_contiguous_frame_gives_the_same_area() -> None:
    cover = rs.coverage((240, 320), [rs.star(150.3, 121.7, 90, 40)])
    img = rs.frame(cover, rs.red_bgr(176), noise=4.0)
    det = RedAreaDetector()
    flipped = img[:, ::-1]
    assert not flipped.flags["C_CONTIGUOUS"]
    assert det.red_area(flipped) == pytest.approx(det.red_area(img), abs=1e-6)


def test_read_only_frame_gives_the_same_area() -> None:
    # Camera drivers hand out read-only views of their buffers.
    cover = rs.coverage((240, 320), [rs.star(150.3, 121.7, 90, 40)])
    img = rs.frame(cover, rs.red_bgr(3), noise=4.0)
    det = RedAreaDetector()
    locked = img.copy()
    locked.flags.writeable = False
    assert det.red_area(locked) == det.red_area(img)
    assert det.thresholds(locked) == det.thresholds(img)
    assert det.levels(locked) == det.levels(img)


@pytest.mark.parametrize("n", [7, 8, 9, 65, 111])
def test_small_frames_half_red(n: int) -> None:
    # Frames of fewer pixels than one 256-pixel block of the kernel, and more.
    img = rs.frame(np.zeros((n, n)), rs.red_bgr(0))
    img[:, : n // 2] = rs.red_bgr(0)
    assert RedAreaDetector().red_area(img) == pytest.approx(n * (n // 2), abs=1e-6)


def test_one_pixel_frames_do_not_fail() -> None:
    det = RedAreaDetector()
    assert det.red_area(np.full((1, 1, 3), 128, np.uint8)) == 0.0
    assert 0.0 <= det.red_area(np.array([[rs.red_bgr(0)]], np.uint8)) <= 1.0


def test_result_is_a_python_float() -> None:
    img = rs.frame(rs.coverage((60, 80), [rs.band(10, 30, 60)]), rs.red_bgr(0))
    assert type(RedAreaDetector().red_area(img)) is float
