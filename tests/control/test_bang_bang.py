"""Eq. (12): exact steps, the deadband, validation, and its limit cycle on a simulated finger."""

from __future__ import annotations

import math

import numpy as np
import pytest
from finger_double import SimulatedFinger, run
from hypothesis import given, settings
from hypothesis import strategies as st

from cavs_tasks.control import BangBangController, FrictionController
from cavs_tasks.errors import ConfigError, ModelInputError
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS

EQ12 = BangBangController()
LC_TARGET, SC_TARGET = 0.40, 1.00  # Sec. V-C


def test_defaults_are_the_papers() -> None:
    assert EQ12.open_step_mm == 0.25
    assert EQ12.close_step_mm == -0.5
    assert EQ12.epsilon == 0.005
    assert isinstance(EQ12, FrictionController)


@pytest.mark.parametrize(
    ("r_img", "r_target", "expected"),
    [
        (0.50, LC_TARGET, 0.25),  # too much red area: deformed too much, open
        (0.4051, LC_TARGET, 0.25),
        (0.4049, LC_TARGET, 0.0),
        (0.40, LC_TARGET, 0.0),
        (0.3951, LC_TARGET, 0.0),
        (0.3949, LC_TARGET, -0.5),
        (0.0, LC_TARGET, -0.5),  # no red area at all: close
        (1.2, SC_TARGET, 0.25),
        (1.0049, SC_TARGET, 0.0),
        (0.9951, SC_TARGET, 0.0),
        (0.93, SC_TARGET, -0.5),
        (1.5, 0.0, 0.25),
    ],
)
def test_eq12_steps_and_deadband(r_img: float, r_target: float, expected: float) -> None:
    step = EQ12.step(r_img, r_target)
    assert step == expected
    assert type(step) is float


@pytest.mark.parametrize(
    ("r_img", "r_target"),
    # pairs whose computed difference is exactly +-epsilon = 0.005 in binary floating point
    [(0.005, 0.0), (0.01, 0.005), (0.005, 0.01)],
)
def test_boundary_at_exactly_epsilon_holds(r_img: float, r_target: float) -> None:
    assert abs(r_img - r_target) == 0.005
    assert EQ12.step(r_img, r_target) == 0.0
    beyond = np.nextafter(r_img, math.inf if r_img > r_target else -math.inf)
    assert abs(beyond - r_target) > 0.005
    assert EQ12.step(float(beyond), r_target) == (0.25 if r_img > r_target else -0.5)


def test_boundary_with_an_exactly_representable_epsilon() -> None:
    eps = 2.0**-7  # 0.0078125, so r_target +- eps is exact
    controller = BangBangController(epsilon=eps)
    assert controller.step(0.5 + eps, 0.5) == 0.0
    assert controller.step(0.5 - eps, 0.5) == 0.0
    assert controller.step(float(np.nextafter(0.5 + eps, 1.0)), 0.5) == 0.25
    assert controller.step(float(np.nextafter(0.5 - eps, 0.0)), 0.5) == -0.5


@settings(max_examples=300, deadline=None)
@given(r=st.floats(0.0, 1.5), target=st.floats(0.0, 1.5))
def test_only_three_outputs_with_the_sign_of_the_error(r: float, target: float) -> None:
    step = EQ12.step(r, target)
    assert step in (0.25, 0.0, -0.5)
    if step > 0:
        assert r > target
    if step < 0:
        assert r < target
    if abs(r - target) > 0.0051:
        assert step != 0.0


def test_per_finger_step_sizes() -> None:
    # eq. (12)'s steps carry the finger index i: one instance per finger
    left = BangBangController(open_step_mm=0.1, close_step_mm=-0.3)
    right = BangBangController(open_step_mm=0.4, close_step_mm=-0.8, epsilon=0.01)
    assert (left.step(0.6, 0.4), left.step(0.2, 0.4)) == (0.1, -0.3)
    assert (right.step(0.6, 0.4), right.step(0.2, 0.4)) == (0.4, -0.8)
    assert right.step(0.408, 0.4) == 0.0
    assert left.step(0.408, 0.4) == 0.1


@pytest.mark.parametrize("bad", [math.nan, -0.01, 1.5000001, 40.0, math.inf, "0.4", True, None])
def test_bad_ratio_raises_model_input_error(bad: object) -> None:
    with pytest.raises(ModelInputError, match="r_img"):
        EQ12.step(bad, 0.4)  # type: ignore[arg-type]
    with pytest.raises(ModelInputError, match="r_target"):
        EQ12.step(0.4, bad)  # type: ignore[arg-type]


def test_percent_is_refused_with_a_hint() -> None:
    with pytest.raises(ModelInputError, match=r"0\.40, not 40"):
        EQ12.step(40.0, 0.4)


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"open_step_mm": 0.0}, "open_step_mm"),
        ({"open_step_mm": -0.25}, "open_step_mm"),
        ({"close_step_mm": 0.5}, "close_step_mm"),
        ({"close_step_mm": -math.inf}, "close_step_mm"),
        ({"epsilon": 0.0}, "epsilon"),
        ({"epsilon": math.nan}, "epsilon"),
        ({"open_step_mm": True}, "open_step_mm"),
        ({"epsilon": "0.005"}, "epsilon"),
    ],
)
def test_bad_config_raises(overrides: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        BangBangController(**overrides)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------
# The limit cycle (Fig. 11: "maintained at around its desired value").
# ---------------------------------------------------------------------------


def _tail(
    controller: BangBangController, start_d: float, target: float, k: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    finger = SimulatedFinger.at_deformation(start_d, object_stiffness_n_per_mm=k)
    trace = run(controller, finger, target, 90)
    return np.array(trace.r[-30:]), np.array(trace.d[-30:]), np.array(trace.steps[-30:])


@settings(max_examples=60, deadline=None)
@given(start_d=st.floats(0.0, 4.7), target=st.sampled_from([LC_TARGET, SC_TARGET]))
def test_eq12_limit_cycles_around_its_target_on_a_rigid_contact(
    start_d: float, target: float
) -> None:
    r, d, steps = _tail(EQ12, start_d, target, None)
    if np.all(steps == 0.0):
        # a step happened to land inside the deadband: it stays there
        assert np.all(np.abs(r - target) <= EQ12.epsilon)
        return
    # period 3: close 0.5 from the low point, then open 0.25 twice
    np.testing.assert_allclose(d[3:], d[:-3], atol=1e-9)
    assert sorted(np.round(steps[:3], 12).tolist()) == [-0.5, 0.25, 0.25]
    # the peak-to-peak deformation is the closing step
    assert d.max() - d.min() == pytest.approx(0.5, abs=1e-9)
    assert r.min() < target - EQ12.epsilon
    assert r.max() > target + EQ12.epsilon
    if target == LC_TARGET:
        # with the paper's steps the LC cycle reaches past the LC boundary (0.44)
        assert r.max() > DEFAULT_THRESHOLDS.lc_max


@pytest.mark.parametrize("target", [LC_TARGET, SC_TARGET])
def test_limit_cycle_amplitude_is_set_by_the_step_size(target: float) -> None:
    # start 0.1 mm off a multiple of the steps so neither run lands in the deadband
    half = BangBangController(open_step_mm=0.125, close_step_mm=-0.25)
    start = 0.1
    r_full, d_full, _ = _tail(EQ12, start, target, None)
    r_half, d_half, _ = _tail(half, start, target, None)
    assert np.ptp(d_full) == pytest.approx(0.5, abs=1e-9)
    assert np.ptp(d_half) == pytest.approx(0.25, abs=1e-9)
    assert np.ptp(r_half) < 0.6 * np.ptp(r_full)
    assert r_half.min() < target < r_half.max()


@pytest.mark.parametrize("target", [LC_TARGET, SC_TARGET])
def test_a_compliant_object_narrows_the_cycle(target: float) -> None:
    r_rigid, _, _ = _tail(EQ12, 0.1, target, None)
    r_soft, _, steps = _tail(EQ12, 0.1, target, 2.0)
    assert np.any(steps != 0.0)
    assert r_soft.min() < target < r_soft.max()
    assert np.ptp(r_soft) < np.ptp(r_rigid)
