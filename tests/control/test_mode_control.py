"""FrictionModeControl: per-finger targets, saturation at the travel limits, convergence."""

from __future__ import annotations

import math

import pytest
from finger_double import SimulatedFinger

from cavs_tasks.control import (
    BangBangController,
    ConvergenceRule,
    FingerCommand,
    FrictionModeControl,
    ModelBasedController,
)
from cavs_tasks.errors import ConfigError, ModelInputError, SafetyLimitError
from cavs_tasks.model.fingers import FINGERS, Finger, FingerLimits
from cavs_tasks.model.limits import OverloadLimit
from cavs_tasks.model.modes import FrictionMode, ModeThresholds

LEFT, RIGHT = Finger.LEFT, Finger.RIGHT
TRAVEL = FingerLimits(min_m=-0.010, max_m=0.010)
START = {LEFT: 0.0, RIGHT: 0.0}
MM = 1e-3
"""One millimetre, m: eq. (12)'s steps are in mm, the interface in m."""


def _control(controller=None, travel=TRAVEL, positions=START, **kw) -> FrictionModeControl:  # type: ignore[no-untyped-def]
    return FrictionModeControl(
        BangBangController() if controller is None else controller, travel, positions, **kw
    )


# ---------------------------------------------------------------------------
# Targets and steps.
# ---------------------------------------------------------------------------


def test_no_target_no_step() -> None:
    control = _control()
    command = control.update(LEFT, 0.7)
    assert command == FingerCommand(
        finger=LEFT,
        delta_m=0.0,
        requested_m=0.0,
        position_m=0.0,
        saturated=False,
        converged=False,
        frames_in_band=0,
        r_img=0.7,
        r_target=None,
    )
    assert control.target(LEFT) is None


def test_targets_come_from_the_mode_thresholds() -> None:
    control = _control()
    control.set_target(FrictionMode.SC)
    assert control.target(LEFT) is FrictionMode.SC
    assert control.update(LEFT, 0.5).r_target == 1.00
    control.set_target(FrictionMode.LC, [RIGHT])
    assert control.update(RIGHT, 0.5).r_target == 0.40
    assert control.update(LEFT, 0.5).r_target == 1.00  # untouched
    custom = _control(convergence=ConvergenceRule(thresholds=ModeThresholds(lc_target=0.35)))
    custom.set_target(FrictionMode.LC)
    assert custom.update(LEFT, 0.5).r_target == 0.35
    with pytest.raises(ConfigError, match="mode"):
        control.set_target(FrictionMode.TRANSITION)


def test_steps_accumulate_into_the_commanded_position() -> None:
    control = _control()
    control.set_target(FrictionMode.LC)
    first = control.update(LEFT, 0.6)  # above 0.40 + eps: open 0.25 mm
    second = control.update(LEFT, 0.2)  # below: close 0.5 mm
    assert (first.delta_m, first.position_m) == (0.25 * MM, 0.25 * MM)
    assert (second.delta_m, second.position_m) == (-0.5 * MM, -0.25 * MM)
    assert control.position_m(LEFT) == -0.25 * MM
    assert control.position_m(RIGHT) == 0.0


def test_per_finger_controllers() -> None:
    control = _control(
        {
            LEFT: BangBangController(open_step_mm=0.1, close_step_mm=-0.2),
            RIGHT: BangBangController(),
        }
    )
    control.set_target(FrictionMode.LC)
    assert control.update(LEFT, 0.6).delta_m == pytest.approx(0.1 * MM)
    assert control.update(RIGHT, 0.6).delta_m == pytest.approx(0.25 * MM)
    assert control.update(LEFT, 0.1).delta_m == pytest.approx(-0.2 * MM)
    assert control.update(RIGHT, 0.1).delta_m == pytest.approx(-0.5 * MM)


def test_per_finger_travel_keyed_by_finger() -> None:
    control = _control(
        travel={LEFT: FingerLimits(-0.005, 0.0001), RIGHT: FingerLimits(-0.005, 0.005)},
        positions={LEFT: 0.0, RIGHT: 0.0},
    )
    control.set_target(FrictionMode.LC, [LEFT, RIGHT])
    left = control.update(LEFT, 0.9)
    right = control.update(RIGHT, 0.9)
    assert left.delta_m == pytest.approx(0.1 * MM)
    assert left.saturated
    assert (right.delta_m, right.saturated) == (0.25 * MM, False)
    assert left.finger is LEFT and right.finger is RIGHT


def test_clear_target_stops_stepping_and_convergence() -> None:
    control = _control(convergence=ConvergenceRule(frames=1))
    control.set_target(FrictionMode.LC)
    assert control.update(LEFT, 0.40).converged
    control.clear_target([LEFT])
    command = control.update(LEFT, 0.9)
    assert (command.delta_m, command.converged, command.r_target) == (0.0, False, None)
    assert control.update(RIGHT, 0.40).converged


# ---------------------------------------------------------------------------
# Saturation: stop at the limit, and say so.
# ---------------------------------------------------------------------------


def test_opening_past_the_limit_is_saturated_and_flagged() -> None:
    control = _control(travel=FingerLimits(-0.010, 0.0001))
    control.set_target(FrictionMode.LC)
    command = control.update(LEFT, 0.9)  # wants +0.25 mm, only 0.1 mm left
    assert command.requested_m == 0.25 * MM
    assert command.delta_m == pytest.approx(0.1 * MM)
    assert command.position_m == 0.0001
    assert command.saturated
    again = control.update(LEFT, 0.9)  # already at the limit
    assert (again.delta_m, again.position_m, again.saturated) == (0.0, 0.0001, True)
    released = control.update(LEFT, 0.1)  # closing moves away from the limit
    assert released.delta_m == pytest.approx(-0.5 * MM)
    assert not released.saturated


def test_closing_past_the_limit_is_saturated_and_flagged() -> None:
    control = _control(travel=FingerLimits(-0.0003, 0.010))
    control.set_target(FrictionMode.SC)
    command = control.update(RIGHT, 0.2)  # wants -0.5 mm, only -0.3 mm left
    assert command.requested_m == -0.5 * MM
    assert command.position_m == -0.0003
    assert command.delta_m == pytest.approx(-0.3 * MM)
    assert command.saturated
    assert control.update(RIGHT, 0.2).saturated


def test_a_step_ending_exactly_on_the_limit_is_not_saturated() -> None:
    control = _control(travel=FingerLimits(-0.0005, 0.010))
    control.set_target(FrictionMode.SC)
    command = control.update(LEFT, 0.2)
    assert (command.position_m, command.saturated) == (-0.0005, False)


def test_holding_at_a_limit_is_not_saturation() -> None:
    control = _control(travel=FingerLimits(-0.010, 0.0))
    control.set_target(FrictionMode.LC)
    assert not control.update(LEFT, 0.40).saturated


# ---------------------------------------------------------------------------
# Convergence: the one rule (tests/control/test_convergence.py), applied per finger.
# ---------------------------------------------------------------------------


def test_convergence_follows_the_rule_per_finger() -> None:
    # binary-exact target and margin, so the mean's edge is exactly representable
    control = _control(
        convergence=ConvergenceRule(
            frames=3, margin=0.03125, thresholds=ModeThresholds(lc_target=0.375)
        )
    )
    control.set_target(FrictionMode.LC)
    sequence = [
        (0.375, 1, False),
        (0.375, 2, False),
        (0.375, 3, True),  # three frames in LC, mean on target
        (0.43, 4, True),  # mean 0.39 of the last three: still held
        (0.45, 0, False),  # out of the LC region: resets
        (0.375, 1, False),
        (0.375, 2, False),
        (0.375, 3, True),
    ]
    for r, frames, converged in sequence:
        command = control.update(LEFT, r)
        assert (command.frames_in_band, command.converged) == (frames, converged), r
        assert control.converged(LEFT) is converged
    assert not control.converged(RIGHT)  # fingers count separately


def test_convergence_is_judged_on_the_frame_before_its_step() -> None:
    control = _control(convergence=ConvergenceRule(frames=1))
    control.set_target(FrictionMode.LC)
    command = control.update(LEFT, 0.42)  # in the LC region, yet eq. (12) still opens
    assert command.converged
    assert command.delta_m == 0.25 * MM


def test_set_target_resets_convergence() -> None:
    control = _control(convergence=ConvergenceRule(frames=2))
    control.set_target(FrictionMode.LC)
    control.update(LEFT, 0.40)
    assert control.update(LEFT, 0.40).converged
    control.set_target(FrictionMode.LC)  # same mode again: still a reset
    assert not control.converged(LEFT)
    assert control.update(LEFT, 0.40).frames_in_band == 1


def test_default_convergence_is_the_papers_rule() -> None:
    assert _control().convergence == ConvergenceRule(frames=6, margin=0.04)


# ---------------------------------------------------------------------------
# Stepping from the position at capture, and the overload warning.
# ---------------------------------------------------------------------------


def test_the_step_starts_from_the_position_at_capture() -> None:
    control = _control()
    control.set_target(FrictionMode.SC)
    first = control.update(LEFT, 0.5)  # closes 0.5 mm from 0.0
    assert first.position_m == -0.5 * MM
    # A late frame, captured while the finger was still at -0.2 mm: its step
    # starts there, not from the -0.5 mm already commanded.
    late = control.update(LEFT, 0.5, position_m=-0.2 * MM)
    assert (late.position_m, late.delta_m) == (
        pytest.approx(-0.7 * MM),
        pytest.approx(-0.5 * MM),
    )
    with pytest.raises(SafetyLimitError, match=r"left\.position_m"):
        control.update(LEFT, 0.5, position_m=0.011)


def test_no_closing_step_at_the_overload_warning() -> None:
    limit = OverloadLimit()
    control = _control(ModelBasedController())
    # A target above the warning would ask a controller to close there.
    control.set_target(FrictionMode.SC)
    below = control.update(LEFT, limit.warn_r_img - 0.01)
    assert not below.overload_warning and below.delta_m > 0.0  # above 1.00: opens
    control2 = _control(_AlwaysClose())
    control2.set_target(FrictionMode.SC)
    under = control2.update(LEFT, limit.warn_r_img - 1e-6)
    assert (under.delta_m, under.overload_warning) == (-0.5 * MM, False)
    at = control2.update(LEFT, limit.warn_r_img)
    assert (at.delta_m, at.requested_m, at.overload_warning) == (0.0, -0.5 * MM, True)
    opening = _control(BangBangController())
    opening.set_target(FrictionMode.SC)
    assert opening.update(LEFT, limit.warn_r_img).delta_m == 0.25 * MM  # opening is allowed


class _AlwaysClose:
    """A controller that always closes 0.5 mm (to show the warning alone stops it)."""

    def step(self, r_img: float, r_target: float) -> float:
        return -0.5


def test_a_warning_not_above_the_sc_target_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"overload\.warn_margin"):
        _control(overload=OverloadLimit(warn_margin=0.2))


# ---------------------------------------------------------------------------
# Closed loop on two simulated fingers.
# ---------------------------------------------------------------------------


def _two_finger_loop(
    control: FrictionModeControl, frames: int
) -> list[dict[Finger, FingerCommand]]:
    fingers = {
        LEFT: SimulatedFinger(position_mm=0.0, contact_mm=-1.0),  # touching 1 mm in
        RIGHT: SimulatedFinger(position_mm=0.0, contact_mm=0.5, object_stiffness_n_per_mm=8.0),
    }
    history = []
    for _ in range(frames):
        commands = {name: control.update(name, f.r_img()) for name, f in fingers.items()}
        for name, f in fingers.items():
            f.position_mm = commands[name].position_m * 1000.0
        history.append(commands)
    return history


def test_model_based_loop_converges_both_fingers_and_switches_modes() -> None:
    control = _control(ModelBasedController())
    control.set_target(FrictionMode.SC)
    history = _two_finger_loop(control, 15)
    assert all(history[-1][name].converged for name in FINGERS)
    frames_to_converge = [
        next(k for k, h in enumerate(history) if h[name].converged) for name in FINGERS
    ]
    assert max(frames_to_converge) <= 12
    assert not any(c.saturated for h in history for c in h.values())


def test_eq12_limit_cycle_never_meets_the_default_convergence_on_a_rigid_contact() -> None:
    # 0.1 mm off the 0.25 mm lattice, so no step lands in the deadband: the
    # cycle's r_img swing (about 0.14 at LC) exceeds the 0.03 band.
    control = _control(positions={LEFT: 0.0, RIGHT: 0.0})
    control.set_target(FrictionMode.LC)
    finger = SimulatedFinger(position_mm=0.0, contact_mm=-0.1)
    converged = []
    for _ in range(80):
        command = control.update(LEFT, finger.r_img())
        finger.position_mm = command.position_m * 1000.0
        converged.append(command.converged)
    assert not any(converged)


# ---------------------------------------------------------------------------
# Validation.
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.nan, -0.1, 1.51, 40.0, math.inf])
def test_bad_r_img_raises(bad: float) -> None:
    control = _control()
    control.set_target(FrictionMode.LC)
    with pytest.raises(ModelInputError, match="r_img"):
        control.update(LEFT, bad)
    with pytest.raises(ModelInputError, match="r_img"):
        _control().update(LEFT, bad)  # refused even with no target


def test_unknown_finger_raises() -> None:
    control = _control()
    for call in (
        lambda: control.update("middle", 0.4),  # type: ignore[arg-type]
        lambda: control.set_target(FrictionMode.LC, ["thumb"]),  # type: ignore[list-item]
        lambda: control.position_m("LEFT"),  # type: ignore[arg-type]
    ):
        with pytest.raises(ConfigError, match="finger"):
            call()


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"controller": {LEFT: BangBangController()}}, "controller"),
        ({"controller": "eq. (12)"}, "controller"),
        ({"travel": {LEFT: TRAVEL, RIGHT: TRAVEL, "thumb": TRAVEL}}, "limits"),
        ({"travel": (-0.001, 0.001)}, "limits"),
        ({"positions": {LEFT: 0.0}}, "positions_m"),
        ({"positions": {LEFT: 0.0, RIGHT: "0"}}, "positions_m"),
        ({"convergence": {"frames": 6}}, "convergence"),
        ({"overload": 1.114}, "overload"),
    ],
)
def test_bad_construction_raises_config_error(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        _control(**kwargs)


def test_positions_outside_travel_raise_safety_limit_error() -> None:
    with pytest.raises(SafetyLimitError, match=r"right\.position_m"):
        _control(positions={LEFT: 0.0, RIGHT: 0.011})
    control = _control()
    with pytest.raises(SafetyLimitError, match=r"left\.position_m"):
        control.sync_position(LEFT, math.nan)
    control.sync_position(LEFT, -0.010)
    assert control.position_m(LEFT) == -0.010


def test_plain_finger_names_still_find_their_finger() -> None:
    # Finger is a StrEnum: "left" is Finger.LEFT, so a caller's plain names work.
    control = _control(positions={"left": 0.0, "right": 0.0})  # type: ignore[dict-item]
    control.set_target(FrictionMode.LC)
    assert control.update(LEFT, 0.6).finger is LEFT  # type: ignore[arg-type]


@pytest.mark.parametrize(("lo", "hi"), [(1.0, 1.0), (2.0, 1.0), (math.nan, 1.0), (0.0, math.inf)])
def test_bad_travel_raises(lo: float, hi: float) -> None:
    with pytest.raises(ConfigError, match="finger_limits"):
        FingerLimits(lo, hi)
