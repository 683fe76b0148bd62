"""Synthetic fingertip frames: determinism, exact area, eq. (11) through the detector."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from cavs_tasks.errors import ConfigError, ModelInputError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.perception import FingertipRenderer, Projection, RedAreaDetector, RenderConfig

D_GRID = np.round(np.linspace(0.5, 3.9, 9), 3)
#: Area-ratio tolerance, absolute on the fraction (one percentage point of
#: r_img, the unit the paper states r_img and eq. (12)'s dead band in).
RATIO_TOL = 0.01


def test_same_seed_same_frames_other_seed_other_frames() -> None:
    cfg = RenderConfig(noise_sigma_dn=6.0, highlights=3, seed=11)
    a, b = FingertipRenderer(cfg), FingertipRenderer(cfg)
    for d in (0.5, 2.0, 3.5):
        assert np.array_equal(a.render(d), b.render(d))
    other = FingertipRenderer(RenderConfig(noise_sigma_dn=6.0, highlights=3, seed=12))
    assert not np.array_equal(FingertipRenderer(cfg).render(2.0), other.render(2.0))


def test_an_explicit_generator_is_used() -> None:
    cfg = RenderConfig(noise_sigma_dn=4.0)
    a = FingertipRenderer(cfg, rng=np.random.default_rng(5)).render(1.0)
    b = FingertipRenderer(cfg, rng=np.random.default_rng(5)).render(1.0)
    c = FingertipRenderer(cfg, rng=np.random.default_rng(6)).render(1.0)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("size", [(320, 240), (640, 480)])
def test_frame_shape_dtype(size: tuple[int, int]) -> None:
    w, h = size
    frame = FingertipRenderer(RenderConfig(width_px=w, height_px=h)).render(2.0)
    assert frame.shape == (h, w, 3)
    assert frame.dtype == np.uint8


def test_paper_projection_area_ratio_is_eq11_exactly() -> None:
    geo = CavsGeometry()
    r = FingertipRenderer(RenderConfig(), geo)
    ref = r.true_red_area(geo.d_sc_mm)
    for d in [0.0, 0.05, *D_GRID, 4.5, 5.0]:
        assert r.true_red_area(float(d)) / ref == pytest.approx(geo.r_img(float(d)), abs=1e-9)


def test_blended_edges_carry_the_fractional_area() -> None:
    # Unmix the red channel of a noise-free frame: sum of red fractions = true area.
    cfg = RenderConfig(noise_sigma_dn=0.0)
    r = FingertipRenderer(cfg)
    bg, red = cfg.background_bgr[2], cfg.red_bgr[2]
    for d in (0.37, 1.41, 2.93):
        frame = r.render(d)
        alpha = (frame[..., 2].astype(float) - bg) / (red - bg)
        # Rounding to whole DN: at most 0.5 / 70 per edge pixel.
        assert alpha.sum() == pytest.approx(r.true_red_area(d), abs=2 * cfg.height_px * 0.5 / 70)


def test_default_faces_fill_half_the_width_at_sc_and_stay_inside() -> None:
    r = FingertipRenderer()
    (l0, _), (_, r1) = r.face_columns(3.5)
    assert (r1 - l0) / 320 == pytest.approx(0.50, abs=0.01)
    (l0, _), (_, r1) = r.face_columns(5.0)
    assert l0 > 0 and r1 < 320


def test_rest_shows_no_red() -> None:
    r = FingertipRenderer(RenderConfig(noise_sigma_dn=8.0))
    assert r.true_red_area(0.0) == 0.0
    assert RedAreaDetector().red_area(r.render(0.0)) < 1.0


CONDITIONS = [
    {"noise_sigma_dn": 8.0, "highlights": 4},
    {"noise_sigma_dn": 8.0, "gain": 0.6, "gradient": (0.3, 0.2)},
    {"noise_sigma_dn": 6.0, "gain": 1.4, "highlights": 2},
    {"noise_sigma_dn": 8.0, "width_px": 640, "height_px": 480, "highlights": 6},
]


@pytest.mark.parametrize("overrides", CONDITIONS)
def test_measured_ratio_matches_eq11(overrides: dict[str, Any]) -> None:
    geo = CavsGeometry()
    r = FingertipRenderer(RenderConfig(seed=3, **overrides), geo)
    det = RedAreaDetector()
    ref = det.red_area(r.render(geo.d_sc_mm))
    for d in D_GRID:
        measured = det.red_area(r.render(float(d))) / ref
        assert measured == pytest.approx(geo.r_img(float(d)), abs=RATIO_TOL)


def test_pinhole_with_full_height_faces_equals_paper() -> None:
    paper = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0))
    pinhole = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0, projection=Projection.PINHOLE))
    for d in (0.5, 2.0, 3.9):
        for a, b in zip(paper.face_columns(d), pinhole.face_columns(d), strict=True):
            # The paper path interpolates the model's r_img table: 1e-7 px apart.
            assert a == pytest.approx(b, abs=1e-5)
        diff = paper.render(d).astype(int) - pinhole.render(d)
        assert np.abs(diff).max() <= 1


def test_pinhole_finite_faces_deviate_from_eq11_as_documented() -> None:
    geo = CavsGeometry()
    r = FingertipRenderer(RenderConfig(projection="pinhole", face_half_height_mm=2.0), geo)
    ref = r.true_red_area(geo.d_sc_mm)

    def deviation(d: float) -> float:
        return r.true_red_area(d) / ref / geo.r_img(d) - 1

    assert deviation(0.5) == pytest.approx(-0.47, abs=0.01)
    assert deviation(3.3) == pytest.approx(-0.04, abs=0.01)
    assert deviation(3.9) == pytest.approx(0.09, abs=0.01)
    frame = r.render(2.0)
    assert RedAreaDetector().red_area(frame) == pytest.approx(r.true_red_area(2.0), rel=0.01)


def test_offset_central_joint_uses_the_exact_pose() -> None:
    # With p_Cx0 != 0 the faces no longer meet on the axis; the pose path runs.
    geo = CavsGeometry(p_ax_mm=-4.8)
    r = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0), geo)
    (_, l1), (r0, _) = r.face_columns(2.0)
    assert l1 == pytest.approx(320 / 2 + r.config.focal_px * geo.p_cx0_mm / geo.p_dy_mm(2.0))
    assert r0 == pytest.approx(320 - l1)
    assert r.true_red_area(2.0) > 0


def test_deformation_outside_the_model_is_rejected() -> None:
    with pytest.raises(ModelInputError):
        FingertipRenderer().render(-0.1)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"width_px": 4}, "render.width_px"),
        ({"height_px": 320.5}, "render.height_px"),
        ({"fx_px": -1.0}, "render.fx_px"),
        ({"cx_px": 999.0}, "render.cx_px"),
        ({"projection": "fisheye"}, "render.projection"),
        ({"band_rows": (0.6, 0.4)}, "render.band_rows"),
        ({"face_half_height_mm": 0.0}, "render.face_half_height_mm"),
        ({"red_bgr": (0, 0, 300)}, "render.red_bgr"),
        ({"noise_sigma_dn": -1.0}, "render.noise_sigma_dn"),
        ({"noise_sigma_dn": 32.5}, "render.noise_sigma_dn"),  # one byte a sample: +-127 DN
        ({"gain": 0.0}, "render.gain"),
        ({"gradient": (3.0, 0.0)}, "render.gradient"),
        ({"highlights": -1}, "render.highlights"),
        ({"highlight_peak": 2.0}, "render.highlight_peak"),
        ({"noise_bank_frames": 0}, "render.noise_bank_frames"),
    ],
)
def test_bad_render_settings_name_the_field(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(ConfigError) as info:
        RenderConfig(**kwargs)
    assert info.value.field == field


def test_gradient_that_turns_the_light_off_is_rejected() -> None:
    with pytest.raises(ConfigError, match=r"render\.gradient"):
        FingertipRenderer(RenderConfig(gradient=(1.99, 1.99)))


def _reference_frame(r: FingertipRenderer, d: float) -> np.ndarray:
    """A paper-projection frame without noise in plain numpy: cover x (red - bg) over the band.

    The cover is the renderer's own exact-area path (``_column_cover``, the
    union of the faces by interval merging), independent of the kernel's.
    """
    cfg = r.config
    cover = r._column_cover(d)
    rows = np.zeros(cfg.height_px)
    r0, r1 = round(cfg.band_rows[0] * cfg.height_px), round(cfg.band_rows[1] * cfg.height_px)
    rows[r0:r1] = 1.0
    bg = np.clip(np.rint(r._bg_f), 0, 255)
    red = np.clip(np.rint(r._red_f), 0, 255)
    mix = rows[:, None, None] * cover[None, :, None]
    out: np.ndarray = np.floor(bg + mix * (red - bg) + 0.5).astype(np.uint8)
    return out


@pytest.mark.parametrize(
    ("overrides", "geometry"),
    [
        ({}, CavsGeometry()),
        ({"band_rows": (0.2, 0.7), "gradient": (0.3, -0.2)}, CavsGeometry()),
        ({"width_px": 97, "height_px": 31}, CavsGeometry()),
        # Faces overlapping (p_Cx0 = 0.2 mm) and apart (p_Cx0 = -0.6 mm): the union is painted.
        ({}, CavsGeometry(p_ax_mm=-4.8)),
        ({}, CavsGeometry(p_ax_mm=-5.6)),
    ],
)
def test_compiled_frame_equals_a_numpy_reference(
    overrides: dict[str, Any], geometry: CavsGeometry
) -> None:
    r = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0, **overrides), geometry)
    for d in (0.0, 0.37, 1.41, 2.93, 4.6):
        assert np.array_equal(r.render(d), _reference_frame(r, d)), d


def test_noise_is_added_with_saturation_and_its_sigma() -> None:
    sigma = 20.0
    clean = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0)).render(2.0)
    noisy = FingertipRenderer(RenderConfig(noise_sigma_dn=sigma)).render(2.0)
    diff = noisy.astype(int) - clean
    # Channels well inside [0, 255] (bg 115..150, red 40..185): at 20 DN only the
    # red face's 40 DN channel clips, about 2 % of its samples.
    assert diff.mean() == pytest.approx(0.0, abs=0.2)
    assert diff.std() == pytest.approx(sigma, rel=0.02)
    # Red at gain 1.7 is 314 DN, 255 in the clean frame: noise must saturate there, not wrap.
    lit = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0, gain=1.7)).render(2.0)
    bright = FingertipRenderer(RenderConfig(noise_sigma_dn=sigma, gain=1.7)).render(2.0)
    top = lit == 255
    assert top.sum() > 10_000
    assert bright[top].min() >= 255 - 6 * sigma
    assert (bright[top] == 255).mean() == pytest.approx(0.5, abs=0.02)


def test_a_twin_shares_the_camera_but_draws_its_own_noise() -> None:
    cfg = RenderConfig(noise_sigma_dn=4.0, seed=3)
    first = FingertipRenderer(cfg)
    twin = first.twin(np.random.default_rng(8))
    again = FingertipRenderer(cfg).twin(np.random.default_rng(8))
    a, b = first.render(2.0), twin.render(2.0)
    assert not np.array_equal(a, b)  # other noise offsets
    assert np.array_equal(b, again.render(2.0))  # but seeded: the same twin frames
    clean = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0, seed=3)).render(2.0)
    assert abs((b.astype(int) - clean).std() - 4.0) < 0.2
    assert twin._noise is first._noise  # one bank in memory


def test_twin_cameras_red_area_errors_are_not_correlated() -> None:
    # One bank, two cameras: the frames' noise comes from windows of the same bytes.
    # What the loop sees, the red-area error, must still be independent between the
    # twins and between consecutive frames (|r| < 0.1; 0.036 is the 95 % band of zero).
    first = FingertipRenderer(RenderConfig(noise_sigma_dn=3.0), rng=np.random.default_rng([0, 0]))
    twin = first.twin(np.random.default_rng([0, 1]))
    detector = RedAreaDetector()
    true = first.true_red_area(1.7)
    left = np.array([detector.red_area(first.render(1.7)) - true for _ in range(1500)])
    right = np.array([detector.red_area(twin.render(1.7)) - true for _ in range(1500)])
    assert left.std() > 0.3 and right.std() > 0.3  # there is noise to correlate
    assert abs(np.corrcoef(left, right)[0, 1]) < 0.1
    assert abs(np.corrcoef(left[:-1], left[1:])[0, 1]) < 0.1


def test_the_kept_noise_free_frame_follows_the_deformation_and_noise_stays_fresh() -> None:
    clean = FingertipRenderer(RenderConfig(noise_sigma_dn=0.0))
    first = clean.render(1.2)
    assert not np.array_equal(clean.render(2.4), first)  # a new deformation is painted
    assert np.array_equal(clean.render(1.2), first)
    assert np.array_equal(FingertipRenderer(RenderConfig(noise_sigma_dn=0.0)).render(1.2), first)
    noisy = FingertipRenderer(RenderConfig(noise_sigma_dn=4.0))
    a, b = noisy.render(1.2), noisy.render(1.2)
    assert not np.array_equal(a, b)  # same deformation, new noise each frame
    assert abs(float((a.astype(int) - first).std()) - 4.0) < 0.2
