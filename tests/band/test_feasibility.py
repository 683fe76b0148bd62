"""The hook-seating infeasibility criterion: physical, from the draw alone, no run."""

from __future__ import annotations

import re

import pytest

from cavs_tasks.band import WorldDraw, load_band
from cavs_tasks.band.feasibility import band_safe_squeeze, feasibility_table, hook_margin
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.mechanics import DEFAULT_FORCE_CURVE
from cavs_tasks.trees import task_file


def _draw(**changes: float) -> WorldDraw:
    return WorldDraw(0, "test", load_band().nominal | changes)


def test_the_nominal_world_is_feasible_with_the_scene_s_stretch() -> None:
    m = hook_margin(_draw())
    # The scene is laid out so that hooking needs about 1.8 N (scenes/tube_plate.yaml).
    assert m.needed_n == pytest.approx(1.8, abs=0.05)
    # Best grip: both fingers at the 2.0 N overload limit, fully in SC (mu_SC = 3 x 0.30).
    assert m.best_grip_n == pytest.approx(2 * (0.9 * 2.0 + 0.05), rel=1e-6)
    assert m.needed_n < m.sc_grip_n < m.best_grip_n
    assert m.feasible and m.reason == ""


def test_a_stiff_tube_a_weak_grip_and_a_tight_hook_are_infeasible() -> None:
    m = hook_margin(
        _draw(axial_stiffness_n=26.0, mu_lc_factor=0.7, mu_ratio_lateral=2.0, hook_tolerance_mm=1.5)
    )
    assert not m.feasible
    assert "hook B needs" in m.reason and f"{m.safe_grip_n:.2f} N" in m.reason
    assert "r_img 1.064" in m.reason


def test_the_pull_needed_scales_with_ea_and_the_grip_with_mu_sc() -> None:
    base = hook_margin(_draw())
    stiff = hook_margin(_draw(axial_stiffness_n=26.0))
    assert stiff.needed_n == pytest.approx(base.needed_n * 26.0 / 20.0)
    assert stiff.best_grip_n == base.best_grip_n
    weak = hook_margin(_draw(mu_ratio_lateral=2.0))
    assert weak.best_grip_n == pytest.approx(2 * (0.6 * 2.0 + 0.05))
    assert weak.needed_n == base.needed_n
    # A looser hook or pin B moved toward the cylinder needs less stretch.
    assert hook_margin(_draw(hook_tolerance_mm=2.5)).needed_n < base.needed_n


def test_the_criterion_alone_decides_at_its_boundary() -> None:
    # Weak grip (ratio 2, mu_LC x0.7): find the EA at which the needed pull meets the grip.
    weak = {"mu_ratio_lateral": 2.0, "mu_lc_factor": 0.7}
    m = hook_margin(_draw(**weak))
    ea_limit = 20.0 * m.safe_grip_n / m.needed_n
    assert hook_margin(_draw(**weak, axial_stiffness_n=ea_limit * 0.99)).feasible
    assert not hook_margin(_draw(**weak, axial_stiffness_n=ea_limit * 1.01)).feasible


def test_a_softer_cavs_reaches_the_limit_further_and_holds_no_less() -> None:
    soft = hook_margin(_draw(cavs_force_left=0.9, cavs_force_right=0.9))
    base = hook_margin(_draw())
    # The same 2.0 N squeeze gives the same normal force, so the same capacity.
    assert soft.best_grip_n == pytest.approx(base.best_grip_n, rel=1e-6)
    assert soft.sc_grip_n == pytest.approx(0.9 * (base.sc_grip_n - 0.1) + 0.1, rel=1e-6)


def test_the_table_is_computed_from_the_band_alone() -> None:
    band = load_band()
    table = feasibility_table(band, range(200))
    assert set(table) == set(range(200))
    assert table == feasibility_table(band, range(200)), "deterministic"


def test_the_safe_squeeze_is_the_band_s_worst_cavs_at_the_overload_force() -> None:
    band = load_band()
    squeeze = band_safe_squeeze(band)
    assert squeeze == pytest.approx(1.064, abs=5e-4)
    # On the worst CAVS of the band (SC reference 3 % high, force x1.1) that
    # reading presses with the 2.0 N overload force, on the nominal one with less.
    geometry, curve = CavsGeometry(), DEFAULT_FORCE_CURVE
    worst = 1.1 * float(curve.force_n(geometry.deformation(squeeze * 1.03)))
    assert worst == pytest.approx(2.0, abs=1e-3)
    assert float(curve.force_n(geometry.deformation(squeeze))) < 2.0 / 1.1


def test_the_criterion_is_the_grip_at_the_safe_squeeze_not_at_the_overload_force() -> None:
    # A draw that the overload force's grip could seat but the safe squeeze's cannot.
    weak = {"mu_ratio_lateral": 2.2, "mu_lc_factor": 0.8, "axial_stiffness_n": 20.0}
    m = hook_margin(_draw(**weak))
    assert m.safe_grip_n < m.needed_n < m.best_grip_n
    assert not m.feasible


def test_the_closed_loop_routine_never_squeezes_past_the_safe_squeeze() -> None:
    from cavs_tasks.behaviours import PullReaction

    limit = band_safe_squeeze(load_band())
    assert PullReaction.INPUT_PORTS["max_r_img"].default_value <= limit
    text = task_file("tube-routine-closed").read_text(encoding="utf-8")
    squeezes = [float(v) for v in re.findall(r'(?:r_target|max_r_img)="([0-9.]+)"', text)]
    assert squeezes and max(squeezes) <= limit
