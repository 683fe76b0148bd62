"""Force-deformation (Fig. 3), friction capacity (eq. (1), Fig. 4), r_img estimates, overload."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from cavs_tasks.errors import ConfigError, ModelInputError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.mechanics import (
    DEFAULT_FORCE_CURVE,
    DEFAULT_FRICTION,
    ForceCurve,
    FrictionCoefficients,
    ecmsf,
    friction_capacity,
    friction_capacity_from_r_img,
    normal_force_from_r_img,
    overload_point,
    pair_friction_capacity,
    sc_weight,
)
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode

CURVE = DEFAULT_FORCE_CURVE
GEOMETRY = CavsGeometry()
LC_END, SC_START, SC_TOP = 1.9, 3.3, 3.8  # mm; Sec. III and the documented reading
KNOTS = (0.0, LC_END, SC_START, SC_TOP)

# ---------------------------------------------------------------------------
# Fig. 3: the key points of Sec. III.
# ---------------------------------------------------------------------------


def test_key_points_of_sec_iii_are_on_the_curve_exactly() -> None:
    assert CURVE.force_n(0.0) == 0.0
    assert CURVE.force_n(LC_END) == 1.43  # LC ends at the local maximum
    assert CURVE.force_n(SC_START) == 0.97  # SC starts at the local minimum
    assert CURVE.force_n(SC_TOP) == 2.0  # top of the SC range tested
    assert CURVE.stiffness_n_per_mm(LC_END) == 0.0
    assert CURVE.stiffness_n_per_mm(SC_START) == 0.0


def _away_from_knots(lo: float, hi: float, gap: float = 1e-9) -> st.SearchStrategy[float]:
    return st.floats(lo + gap, hi - gap)


@settings(max_examples=300, deadline=None)
@given(d=_away_from_knots(0.0, LC_END))
def test_lc_branch_rises(d: float) -> None:
    assert CURVE.stiffness_n_per_mm(d) > 0.0


@settings(max_examples=300, deadline=None)
@given(d=_away_from_knots(LC_END, SC_START))
def test_buckling_branch_falls(d: float) -> None:
    assert CURVE.stiffness_n_per_mm(d) < 0.0


@settings(max_examples=300, deadline=None)
@given(d=st.floats(SC_START + 1e-9, 1e3))
def test_sc_branch_rises_for_any_larger_deformation(d: float) -> None:
    assert CURVE.stiffness_n_per_mm(d) > 0.0


def test_the_two_extrema_are_the_only_interior_extrema() -> None:
    d = np.linspace(0.0, 6.0, 600_001)
    slope = CURVE.stiffness_n_per_mm(d)
    sign_changes = d[1:][np.diff(np.sign(slope)) != 0]
    # sign(0) at a knot makes each extremum show as a pair of steps, both at the knot
    np.testing.assert_allclose(np.unique(np.round(sign_changes, 9)), [LC_END, SC_START])
    f = CURVE.force_n(d)
    interior = (d > 0) & (d < 6.0)
    local_max = interior[1:-1] & (f[1:-1] > f[:-2]) & (f[1:-1] >= f[2:])
    local_min = interior[1:-1] & (f[1:-1] < f[:-2]) & (f[1:-1] <= f[2:])
    assert d[1:-1][local_max].tolist() == pytest.approx([LC_END], abs=1e-5)
    assert d[1:-1][local_min].tolist() == pytest.approx([SC_START], abs=1e-5)


@settings(max_examples=200, deadline=None)
@given(delta=st.floats(1e-6, 0.5), side=st.sampled_from([-1.0, 1.0]))
def test_extrema_values(delta: float, side: float) -> None:
    assert CURVE.force_n(LC_END + side * delta) < 1.43
    assert CURVE.force_n(SC_START + side * delta) > 0.97


@settings(max_examples=200, deadline=None)
@given(d=st.floats(1e-3, 8.0))
def test_stiffness_is_the_derivative_of_force(d: float) -> None:
    h = 1e-6
    numeric = (CURVE.force_n(d + h) - CURVE.force_n(d - h)) / (2 * h)
    assert CURVE.stiffness_n_per_mm(d) == pytest.approx(numeric, abs=1e-5)


@pytest.mark.parametrize("knot", KNOTS[1:])
def test_curve_is_c1_at_every_knot(knot: float) -> None:
    h = 1e-9
    assert CURVE.force_n(knot - h) == pytest.approx(CURVE.force_n(knot + h), abs=1e-8)
    left, right = CURVE.stiffness_n_per_mm(knot - h), CURVE.stiffness_n_per_mm(knot + h)
    assert left == pytest.approx(right, abs=1e-7)


def test_stiff_linear_extension_beyond_the_last_point() -> None:
    for d in (3.8, 4.0, 10.0, 1e4):
        assert CURVE.force_n(d) == pytest.approx(2.0 + 4.0 * (d - 3.8), rel=1e-12)
        assert CURVE.stiffness_n_per_mm(d) == 4.0


def test_calibrated_sc_state_lies_in_the_sc_force_range_tested() -> None:
    # r_img = 1 is d_SC = 3.5 mm (Table I); Sec. III tested SC at 1.1-2.0 N.
    assert 1.1 <= CURVE.force_n(GEOMETRY.d_sc_mm) <= 2.0
    # and the LC forces tested (0.1-1.3 N) all lie below the LC peak
    assert CURVE.deformation_mm(1.3, FrictionMode.LC) < LC_END


def test_branch_of_a_deformation() -> None:
    assert CURVE.branch(0.0) is FrictionMode.LC
    assert CURVE.branch(LC_END) is FrictionMode.LC
    assert CURVE.branch(np.nextafter(LC_END, 9.0)) is FrictionMode.TRANSITION
    assert CURVE.branch(np.nextafter(SC_START, 0.0)) is FrictionMode.TRANSITION
    assert CURVE.branch(SC_START) is FrictionMode.SC
    assert CURVE.branch(50.0) is FrictionMode.SC


# ---------------------------------------------------------------------------
# Branch inverses.
# ---------------------------------------------------------------------------

BRANCH_FORCES = {
    FrictionMode.LC: (0.0, 1.43),
    FrictionMode.TRANSITION: (0.97, 1.43),
    FrictionMode.SC: (0.97, 50.0),
}


@settings(max_examples=300, deadline=None)
@given(branch=st.sampled_from(list(FrictionMode)), u=st.floats(0.0, 1.0))
def test_inverse_on_each_branch(branch: FrictionMode, u: float) -> None:
    lo, hi = BRANCH_FORCES[branch]
    f = lo + u * (hi - lo)
    d = CURVE.deformation_mm(f, branch)
    assert CURVE.force_n(d) == pytest.approx(f, abs=1e-12)
    span = {
        FrictionMode.LC: (0.0, LC_END),
        FrictionMode.TRANSITION: (LC_END, SC_START),
        FrictionMode.SC: (SC_START, math.inf),
    }[branch]
    assert span[0] <= d <= span[1]


@settings(max_examples=300, deadline=None)
@given(d=st.floats(0.0, 9.0))
def test_deformation_round_trip_away_from_the_extrema(d: float) -> None:
    if min(abs(d - LC_END), abs(d - SC_START)) < 0.01:
        return  # zero slope there: the inverse is ill-conditioned (documented)
    back = CURVE.deformation_mm(CURVE.force_n(d), CURVE.branch(d))
    assert back == pytest.approx(d, abs=1e-9)


def test_inverse_is_exact_at_the_knots() -> None:
    assert CURVE.deformation_mm(0.0, FrictionMode.LC) == 0.0
    assert CURVE.deformation_mm(1.43, FrictionMode.LC) == LC_END
    assert CURVE.deformation_mm(1.43, FrictionMode.TRANSITION) == LC_END
    assert CURVE.deformation_mm(0.97, FrictionMode.TRANSITION) == SC_START
    assert CURVE.deformation_mm(0.97, FrictionMode.SC) == SC_START
    assert CURVE.deformation_mm(2.0, FrictionMode.SC) == SC_TOP


def test_force_alone_cannot_tell_lc_from_sc_but_r_img_can() -> None:
    f = 1.2
    ds = [CURVE.deformation_mm(f, branch) for branch in FrictionMode]
    assert len({round(d, 6) for d in ds}) == 3
    for d in ds:
        assert CURVE.force_n(d) == pytest.approx(f, abs=1e-12)
    modes = [DEFAULT_THRESHOLDS.classify(GEOMETRY.r_img(d)) for d in ds]
    assert modes == [FrictionMode.LC, FrictionMode.TRANSITION, FrictionMode.SC]


@pytest.mark.parametrize(
    ("branch", "force"),
    [
        (FrictionMode.LC, -0.01),
        (FrictionMode.LC, 1.44),
        (FrictionMode.TRANSITION, 0.96),
        (FrictionMode.TRANSITION, 1.44),
        (FrictionMode.SC, 0.9),
        (FrictionMode.SC, math.inf),
        (FrictionMode.SC, math.nan),
    ],
)
def test_force_outside_a_branch_raises(branch: FrictionMode, force: float) -> None:
    with pytest.raises(ModelInputError, match="force_n"):
        CURVE.deformation_mm(force, branch)
    with pytest.raises(ModelInputError, match="force_n"):
        CURVE.deformation_mm(np.array([1.0, force]), branch)


# ---------------------------------------------------------------------------
# Scalars, arrays, validation.
# ---------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(
    d=hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
        elements=st.floats(0.0, 8.0),
    )
)
def test_arrays_in_arrays_out(d: np.ndarray) -> None:
    f = CURVE.force_n(d)
    k = CURVE.stiffness_n_per_mm(d)
    w = sc_weight(d)
    for out in (f, k, w):
        assert isinstance(out, np.ndarray)
        assert out.shape == d.shape
    expected = [CURVE.force_n(float(x)) for x in d.ravel()]
    np.testing.assert_array_equal(np.ravel(f), expected)


def test_scalars_in_floats_out() -> None:
    assert type(CURVE.force_n(2)) is float
    assert type(CURVE.stiffness_n_per_mm(np.float64(2.0))) is float
    assert type(CURVE.deformation_mm(1.0, FrictionMode.SC)) is float
    assert type(sc_weight(2.5)) is float
    assert type(friction_capacity(2.0, 0.1)) is float


@pytest.mark.parametrize("d", [math.nan, -1e-12, -3.0, math.inf])
def test_bad_deformation_raises(d: float) -> None:
    with pytest.raises(ModelInputError, match="d_mm"):
        CURVE.force_n(d)
    with pytest.raises(ModelInputError, match="d_mm"):
        CURVE.stiffness_n_per_mm(np.array([[1.0, d]]))
    with pytest.raises(ModelInputError, match="d_mm"):
        friction_capacity(d, 0.0)
    with pytest.raises(ModelInputError, match="d_mm"):
        sc_weight(d)


def test_non_numbers_raise() -> None:
    with pytest.raises(ModelInputError):
        CURVE.force_n(True)
    with pytest.raises(ModelInputError):
        CURVE.force_n(np.array(["1.0"]))


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"d_lc_end_mm": 3.5}, "force_curve"),  # LC end after SC start
        ({"d_sc_top_mm": 3.0}, "force_curve"),
        ({"d_lc_end_mm": 0.0}, "force_curve"),
        ({"f_sc_start_n": 1.5}, "force_curve"),  # minimum above the maximum
        ({"f_sc_top_n": 1.0}, "force_curve"),
        ({"f_lc_end_n": math.nan}, "f_lc_end_n"),
        ({"d_sc_top_mm": math.inf}, "d_sc_top_mm"),
        ({"lc_initial_stiffness_n_per_mm": 0.0}, "lc_initial_stiffness_n_per_mm"),
        ({"lc_initial_stiffness_n_per_mm": 2.3}, "lc_initial_stiffness_n_per_mm"),  # > 3 x 0.753
        ({"sc_top_stiffness_n_per_mm": 6.2}, "sc_top_stiffness_n_per_mm"),  # > 3 x 2.06
        ({"sc_top_stiffness_n_per_mm": True}, "sc_top_stiffness_n_per_mm"),
    ],
)
def test_bad_curve_raises_config_error(overrides: dict[str, float], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        ForceCurve(**overrides)


def test_the_monotonic_bound_is_tight_and_still_monotonic() -> None:
    steep = ForceCurve(
        lc_initial_stiffness_n_per_mm=3.0 * 1.43 / 1.9,
        sc_top_stiffness_n_per_mm=3.0 * 1.03 / 0.5,
    )
    d = np.linspace(0.0, 5.0, 100_001)
    slope = steep.stiffness_n_per_mm(d)
    lc, buckling, sc = d < LC_END, (d > LC_END) & (d < SC_START), d > SC_START
    assert np.all(slope[lc] > -1e-12)
    assert np.all(slope[buckling] < 0)
    assert np.all(slope[sc] > -1e-12)


def test_other_key_points_move_the_extrema() -> None:
    curve = ForceCurve(d_lc_end_mm=1.6, f_lc_end_n=1.2, d_sc_start_mm=3.0, f_sc_start_n=0.8)
    assert curve.force_n(1.6) == 1.2
    assert curve.stiffness_n_per_mm(1.6) == 0.0
    assert curve.force_n(3.0) == 0.8
    d = np.linspace(0.01, 5.0, 50_000)
    slope = curve.stiffness_n_per_mm(d)
    assert np.all(slope[d < 1.6] > 0)
    assert np.all(slope[(d > 1.6) & (d < 3.0)] < 0)
    assert np.all(slope[d > 3.0] > 0)


# ---------------------------------------------------------------------------
# Friction capacity (eq. (1), Fig. 4).
# ---------------------------------------------------------------------------

LONGITUDINAL, LATERAL = 0.0, math.pi / 2


def _ecmsf(d: float, angle: float) -> float:
    return ecmsf(friction_capacity(d, angle), CURVE.force_n(d))


def test_eq1_is_the_ratio() -> None:
    assert ecmsf(1.5, 1.0) == 1.5
    assert ecmsf(0.0, 2.0) == 0.0
    for bad in [(1.0, 0.0), (-0.1, 1.0), (1.0, math.nan), (math.inf, 1.0)]:
        with pytest.raises(ModelInputError):
            ecmsf(*bad)


@pytest.mark.parametrize("angle", [LONGITUDINAL, LATERAL])
def test_sc_ecmsf_is_over_twice_lc(angle: float) -> None:
    # Away from small loads: LC at 1.0 N and 1.3 N, SC at 1.1-2.0 N (Sec. III ranges).
    lc = max(_ecmsf(CURVE.deformation_mm(f, FrictionMode.LC), angle) for f in (1.0, 1.3))
    sc = min(_ecmsf(CURVE.deformation_mm(f, FrictionMode.SC), angle) for f in (1.1, 1.5, 2.0))
    assert sc > 2.0 * lc


@pytest.mark.parametrize("angle", [LONGITUDINAL, LATERAL])
def test_ecmsf_is_large_at_small_load(angle: float) -> None:
    # The non-zero intercept (adhesion) makes mu = f_MAX / f_N large for small f_N.
    small = _ecmsf(CURVE.deformation_mm(0.1, FrictionMode.LC), angle)
    large = _ecmsf(CURVE.deformation_mm(1.3, FrictionMode.LC), angle)
    assert small > 1.2 * large


def test_longitudinal_is_about_twice_lateral_with_the_larger_change_ratio() -> None:
    c = DEFAULT_FRICTION
    for mode in ("lc", "sc"):
        ratio = getattr(c, f"mu_{mode}_longitudinal") / getattr(c, f"mu_{mode}_lateral")
        assert 1.8 <= ratio <= 2.2
    assert c.mu_sc_longitudinal / c.mu_lc_longitudinal > c.mu_sc_lateral / c.mu_lc_lateral
    assert c.adhesion_lateral_n > 0 and c.adhesion_longitudinal_n > 0
    d_lc, d_sc = 1.5, 3.5
    lon = friction_capacity(d_sc, LONGITUDINAL) / friction_capacity(d_lc, LONGITUDINAL)
    lat = friction_capacity(d_sc, LATERAL) / friction_capacity(d_lc, LATERAL)
    assert lon > lat


@settings(max_examples=200, deadline=None)
@given(d=st.floats(0.0, 8.0))
def test_capacity_on_the_axes_is_the_f_max_line(d: float) -> None:
    c, f_n, w = DEFAULT_FRICTION, CURVE.force_n(d), sc_weight(d)
    mu_lon = c.mu_lc_longitudinal + w * (c.mu_sc_longitudinal - c.mu_lc_longitudinal)
    mu_lat = c.mu_lc_lateral + w * (c.mu_sc_lateral - c.mu_lc_lateral)
    lon = friction_capacity(d, LONGITUDINAL)
    lat = friction_capacity(d, LATERAL)
    assert lon == pytest.approx(mu_lon * f_n + c.adhesion_longitudinal_n, rel=1e-12)
    assert lat == pytest.approx(mu_lat * f_n + c.adhesion_lateral_n, rel=1e-12)
    if d <= LC_END:
        assert lon == pytest.approx(0.60 * f_n + 0.08, rel=1e-12)
    if d >= SC_START:
        assert lat == pytest.approx(1.2 * f_n + 0.05, rel=1e-12)


@settings(max_examples=200, deadline=None)
@given(d=st.floats(0.0, 8.0), angle=st.floats(-10.0, 10.0))
def test_capacity_lies_on_the_ellipse(d: float, angle: float) -> None:
    lon = friction_capacity(d, LONGITUDINAL)
    lat = friction_capacity(d, LATERAL)
    c = friction_capacity(d, angle)
    assert (c * math.cos(angle) / lon) ** 2 + (c * math.sin(angle) / lat) ** 2 == pytest.approx(1.0)
    assert lat - 1e-12 <= c <= lon + 1e-12
    assert friction_capacity(d, -angle) == pytest.approx(c, rel=1e-12)
    assert friction_capacity(d, math.pi - angle) == pytest.approx(c, rel=1e-12)


def test_capacity_falls_from_longitudinal_to_lateral() -> None:
    angles = np.linspace(0.0, math.pi / 2, 1001)
    c = friction_capacity(3.5, angles)
    assert np.all(np.diff(c) < 0)


def test_friction_changes_smoothly_through_buckling() -> None:
    w = sc_weight(np.array([0.0, LC_END, SC_START, 9.0]))
    np.testing.assert_array_equal(w, [0.0, 0.0, 1.0, 1.0])
    d = np.linspace(LC_END, SC_START, 10_001)
    assert np.all(np.diff(sc_weight(d)) >= 0)
    # C1 at both ends: the one-sided slopes of the weight vanish.
    h = 1e-7
    assert (sc_weight(LC_END + h) - sc_weight(LC_END)) / h == pytest.approx(0.0, abs=1e-5)
    assert (sc_weight(SC_START) - sc_weight(SC_START - h)) / h == pytest.approx(0.0, abs=1e-5)
    # the capacity is continuous and C1 at the mode boundaries
    for knot in (LC_END, SC_START):
        left = (friction_capacity(knot, 0.3) - friction_capacity(knot - h, 0.3)) / h
        right = (friction_capacity(knot + h, 0.3) - friction_capacity(knot, 0.3)) / h
        assert left == pytest.approx(right, abs=1e-4)


def test_broadcasting_and_pairs() -> None:
    d = np.array([[1.0], [3.5]])
    angles = np.array([0.0, 0.5, math.pi / 2])
    c = friction_capacity(d, angles)
    assert isinstance(c, np.ndarray)
    assert c.shape == (2, 3)
    assert c[1, 0] == pytest.approx(friction_capacity(3.5, 0.0), rel=1e-12)
    pair = pair_friction_capacity(3.5, 1.0, 0.5)
    assert type(pair) is float
    assert pair == friction_capacity(3.5, 0.5) + friction_capacity(1.0, 0.5)
    pair_arr = pair_friction_capacity(np.array([3.5, 1.0]), 2.0, 0.0)
    assert isinstance(pair_arr, np.ndarray)
    assert pair_arr.shape == (2,)
    with pytest.raises(ModelInputError, match="angle_rad"):
        friction_capacity(np.ones(3), np.ones(2))


def test_pair_names_the_finger_at_fault() -> None:
    with pytest.raises(ModelInputError, match="d_right_mm"):
        pair_friction_capacity(1.0, -1.0, 0.0)
    with pytest.raises(ModelInputError, match="d_left_mm"):
        pair_friction_capacity(math.nan, 1.0, 0.0)
    with pytest.raises(ModelInputError, match="angle_rad"):
        pair_friction_capacity(1.0, 1.0, math.nan)


@pytest.mark.parametrize("angle", [math.nan, math.inf, -math.inf])
def test_bad_angle_raises(angle: float) -> None:
    with pytest.raises(ModelInputError, match="angle_rad"):
        friction_capacity(1.0, angle)


def test_without_adhesion_an_unloaded_cavs_holds_nothing() -> None:
    dry = FrictionCoefficients(adhesion_lateral_n=0.0, adhesion_longitudinal_n=0.0)
    c = friction_capacity(0.0, np.linspace(-4.0, 4.0, 101), dry)
    assert np.all(c == 0.0)
    assert friction_capacity(0.0, 0.0, FrictionCoefficients(adhesion_lateral_n=0.0)) == 0.08
    assert friction_capacity(1.0, 0.7, dry) > 0.0


@pytest.mark.parametrize(
    "overrides",
    [
        {"mu_lc_lateral": 0.0},
        {"mu_sc_longitudinal": -1.0},
        {"mu_sc_lateral": math.nan},
        {"adhesion_lateral_n": -0.01},
        {"adhesion_longitudinal_n": math.inf},
        {"mu_lc_longitudinal": True},
    ],
)
def test_bad_coefficients_raise_config_error(overrides: dict[str, float]) -> None:
    with pytest.raises(ConfigError, match=next(iter(overrides))):
        FrictionCoefficients(**overrides)


# ---------------------------------------------------------------------------
# Estimates from r_img and the overload point.
# ---------------------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(r=st.floats(0.0, 1.5))
def test_normal_force_from_r_img_goes_through_the_inverse_model(r: float) -> None:
    d = GEOMETRY.deformation(r)
    assert normal_force_from_r_img(r, GEOMETRY) == CURVE.force_n(d)
    assert friction_capacity_from_r_img(r, 0.2, GEOMETRY) == friction_capacity(d, 0.2)


def test_normal_force_from_r_img_arrays_and_errors() -> None:
    r = np.array([[0.0, 0.4], [1.0, 1.2]])
    f = normal_force_from_r_img(r, GEOMETRY)
    assert isinstance(f, np.ndarray)
    assert f.shape == (2, 2)
    assert f[1, 0] == pytest.approx(CURVE.force_n(GEOMETRY.d_sc_mm), rel=1e-12)
    for bad in (math.nan, -0.1, 1.6):
        with pytest.raises(ModelInputError, match="r"):
            normal_force_from_r_img(bad, GEOMETRY)


def test_overload_point_is_where_the_sc_branch_leaves_the_range() -> None:
    point = overload_point(GEOMETRY)
    assert point.force_n == 2.0
    assert point.d_mm == SC_TOP
    assert point.r_img == GEOMETRY.r_img(SC_TOP)
    assert point.r_img > 1.0  # beyond the calibrated SC state, as seen in Sec. V-D
    assert normal_force_from_r_img(point.r_img, GEOMETRY) == pytest.approx(2.0, abs=1e-9)
    lower = overload_point(GEOMETRY, force_limit_n=1.5)
    assert SC_START < lower.d_mm < SC_TOP
    assert CURVE.force_n(lower.d_mm) == pytest.approx(1.5, abs=1e-12)
    assert lower.r_img < point.r_img


@pytest.mark.parametrize("limit", [0.97, 0.5, math.nan, 30.0])
def test_bad_overload_limit_raises_config_error(limit: float) -> None:
    with pytest.raises(ConfigError, match="force_limit_n"):
        overload_point(GEOMETRY, force_limit_n=limit)
