"""The simulated person's hand motion: placement error, truncation, seed, correction, profile."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cavs_tasks.drivers.base import Pose
from cavs_tasks.drivers.sim.hand_motion import (
    MIN_JERK_PEAK_RATIO,
    PersonSettings,
    hand_path,
    min_jerk,
    quaternion_angle,
    truncated_normal,
)
from cavs_tasks.errors import ConfigError

START = Pose((0.40, 0.0, 0.20))
TARGET = Pose((0.48, -0.07, 0.06))
LIMITS = (0.25, 1.5)  # the simulated arm's m/s and rad/s


def path(seed: int = 0, settings: PersonSettings | None = None, waypoints=(TARGET,), speed=0.1):
    rng = np.random.default_rng(seed)
    return hand_path(START, list(waypoints), speed, settings or PersonSettings(), rng, *LIMITS)


def test_placement_error_is_gaussian_per_axis_with_the_stated_sigmas() -> None:
    rng = np.random.default_rng(1)
    settings = PersonSettings()
    paths = [hand_path(START, [TARGET], 0.1, settings, rng, *LIMITS).placement for _ in range(4000)]
    pos = np.array([p.error_m for p in paths])
    rot = np.array([p.error_rad for p in paths])
    # a normal truncated at 3 sigma has sd 0.9866 sigma; 4000 draws: sd of the sd about 1.1 %
    assert np.allclose(pos.std(axis=0), 0.001 * 0.9866, rtol=0.05)
    assert np.allclose(rot.std(axis=0), math.radians(1.5) * 0.9866, rtol=0.05)
    assert np.all(np.abs(pos.mean(axis=0)) < 0.001 * 0.06)  # 4 sd of the mean
    assert abs(np.corrcoef(pos[:, 0], pos[:, 1])[0, 1]) < 0.06  # independent axes


def test_errors_are_truncated_at_three_sigma() -> None:
    rng = np.random.default_rng(2)
    draws = np.array(truncated_normal(rng, 2.0, 3.0, 50_000))
    assert np.abs(draws).max() <= 6.0
    # redrawn, not clipped: clipping would pile 0.27 % (135) at the bound; a truncated
    # normal puts 2 of 50,000 within 0.01 of it, and keeps its tail beyond 2.5 sigma (485)
    assert np.sum(np.abs(draws) > 5.99) < 20
    assert 400 < np.sum(np.abs(draws) > 5.0) < 570
    assert truncated_normal(rng, 0.0, 3.0, 3) == (0.0, 0.0, 0.0)


def test_the_same_seed_gives_the_same_motion_and_another_seed_another() -> None:
    a, b, c = path(seed=5), path(seed=5), path(seed=6)
    assert a.placement == b.placement
    assert [a.pose_at(t) for t in (0.3, 1.0, 2.5)] == [b.pose_at(t) for t in (0.3, 1.0, 2.5)]
    assert a.placement.error_m != c.placement.error_m


def test_the_correction_leaves_the_stated_residual_of_each_axis() -> None:
    settings = PersonSettings(correction_residual=0.25)
    p = path(seed=3, settings=settings)
    e, r = p.placement.error_m, p.placement.residual_m
    assert r == pytest.approx(tuple(0.25 * v for v in e), abs=1e-15)
    assert p.placement.after_correction[0] == pytest.approx(0.25 * p.placement.before_correction[0])
    # before the correction the hand is off by the whole error, at the end by the residual
    first, pause, _ = p.strokes
    before = p.pose_at(first.duration_s + pause.duration_s / 2)[0]
    end = p.pose_at(p.duration_s)[0]
    assert np.allclose(np.subtract(before, TARGET.position), e, atol=1e-12)
    assert np.allclose(np.subtract(end, TARGET.position), r, atol=1e-12)
    assert quaternion_angle(p.pose_at(p.duration_s)[1], TARGET.orientation) == pytest.approx(
        p.placement.after_correction[1], rel=1e-6
    )


def test_no_correction_and_an_exact_one_are_the_ends_of_the_residual() -> None:
    off = path(seed=4, settings=PersonSettings(correction_residual=1.0)).placement
    exact = path(seed=4, settings=PersonSettings(correction_residual=0.0)).placement
    assert off.residual_m == off.error_m
    assert exact.residual_m == (0.0, 0.0, 0.0)


def test_a_final_descent_is_corrected_above_it_as_a_hook_over_a_pin() -> None:
    over = Pose((0.23, 0.035, 0.025))
    down = Pose((0.23, 0.035, 0.009))
    p = path(seed=7, waypoints=(Pose((0.40, 0.0, 0.025)), over, down), speed=0.015)
    *_, lower = p.strokes
    # the hand starts down only after the correction, with the residual kept
    top = np.subtract(p.pose_at(lower.start_s)[0], over.position)
    assert np.allclose(top, p.placement.residual_m, atol=1e-12)
    assert np.allclose(
        np.subtract(p.pose_at(p.duration_s)[0], down.position), p.placement.residual_m, atol=1e-12
    )
    assert len(path(seed=7).strokes) == 3  # no descent: corrected at the target


def test_minimum_jerk_starts_and_ends_at_rest_and_peaks_at_1_875_times_the_mean() -> None:
    assert (min_jerk(0.0), min_jerk(0.5), min_jerk(1.0)) == (0.0, 0.5, 1.0)
    h = 1e-6
    assert (min_jerk(h) - min_jerk(0.0)) / h < 1e-9
    assert (min_jerk(1.0) - min_jerk(1.0 - h)) / h < 1e-9
    assert (min_jerk(0.5 + h) - min_jerk(0.5 - h)) / (2 * h) == pytest.approx(MIN_JERK_PEAK_RATIO)
    taus = np.linspace(0, 1, 101)
    assert np.all(np.diff([min_jerk(t) for t in taus]) >= 0)


def test_a_stroke_takes_the_planned_mean_speed_within_the_arms_limits() -> None:
    settings = PersonSettings(position_sigma_m=0.0, angle_sigma_rad=0.0)
    slow = path(settings=settings, speed=0.02)
    length = math.dist(START.position, TARGET.position)
    assert slow.strokes[0].duration_s == pytest.approx(length / 0.02)
    # at 0.2 m/s mean the peak (1.875x) would pass the arm's 0.25 m/s: slowed to keep within it
    fast = path(settings=settings, speed=0.2)
    assert fast.strokes[0].duration_s == pytest.approx(MIN_JERK_PEAK_RATIO * length / 0.25)
    dt = 1e-3
    speeds = [
        math.dist(fast.pose_at(t + dt)[0], fast.pose_at(t)[0]) / dt
        for t in np.arange(0, fast.strokes[0].duration_s, dt)
    ]
    assert max(speeds) <= 0.25 * 1.0001
    short = path(settings=settings, waypoints=(Pose((0.40, 0.0, 0.199)),))
    assert short.strokes[0].duration_s == settings.min_stroke_s


def test_the_hand_keeps_the_tool_inside_the_workspace() -> None:
    box = ((0.15, -0.35, 0.002), (0.75, 0.35, 0.5))
    on_floor = Pose((0.48, -0.07, 0.003))
    for seed in range(50):
        rng = np.random.default_rng(seed)
        p = hand_path(START, [on_floor], 0.1, PersonSettings(), rng, *LIMITS, box)
        assert all(p.pose_at(t)[0][2] >= 0.002 for t in np.linspace(0, p.duration_s, 60))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("position_sigma_m", -0.001),
        ("angle_sigma_rad", math.nan),
        ("truncate_sigmas", 0.0),
        ("correction_residual", 1.5),
        ("speed_factor", 0.0),
        ("min_stroke_s", -1.0),
    ],
)
def test_bad_settings_are_refused_naming_the_field(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=rf"PersonSettings\.{field}: expected .* got"):
        PersonSettings(**{field: value})


def test_scaled_settings_scale_both_sigmas_only() -> None:
    double = PersonSettings().scaled(2.0)
    assert double.position_sigma_m == pytest.approx(0.002)
    assert double.angle_sigma_rad == pytest.approx(math.radians(3.0))
    assert double.correction_residual == PersonSettings().correction_residual
    with pytest.raises(ConfigError, match=r"scaled\.k"):
        PersonSettings().scaled(-1.0)
