"""Per-finger friction-mode control: targets, finger positions, saturation, convergence.

The runtime loop owns the clock, the camera and the gripper; this module owns
the arithmetic. Once per camera frame per finger the loop calls
:meth:`FrictionModeControl.update` with that finger's r_img and the finger's
position when the frame was captured, and sends the returned ``position_m``
to the gripper. Stepping from the position at capture, not from the last
command, keeps a late frame from counting a step twice: each command is the
frame's own position plus the controller's step.

The interface is the drivers': fingers are :class:`~cavs_tasks.model.fingers.Finger`,
travel is :class:`~cavs_tasks.model.fingers.FingerLimits`, positions are metres.
Millimetres, the unit of eq. (12)'s step, stay inside: the controllers step in
mm, and each finger's position is kept in mm between frames.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import NamedTuple, TypeVar

from cavs_tasks.control.controller import FrictionController, check_r_img
from cavs_tasks.control.convergence import ConvergenceRule, ConvergenceWindow
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.model.fingers import FINGERS, Finger, FingerLimits
from cavs_tasks.model.limits import DEFAULT_OVERLOAD, OverloadLimit
from cavs_tasks.model.modes import FrictionMode

__all__ = ["FingerCommand", "FrictionModeControl"]

_T = TypeVar("_T")


class FingerCommand(NamedTuple):
    """What to do with one finger after one camera frame. Metres, opening positive."""

    finger: Finger
    """The finger this command moves."""
    delta_m: float
    """The step applied this frame, after saturation, m."""
    requested_m: float
    """The controller's step before saturation, m."""
    position_m: float
    """The commanded absolute finger position after the step, m (send this)."""
    saturated: bool
    """The requested step would have crossed a finger limit; it stopped at the limit."""
    converged: bool
    """The mode is reached and held by the convergence rule, this frame included."""
    frames_in_band: int
    """Consecutive frames, this one included, with r_img inside the target mode's region."""
    r_img: float
    """The r_img this command answers, fraction."""
    r_target: float | None
    """The target r_img, fraction; None while no target is set (the finger holds)."""
    overload_warning: bool = False
    """r_img is at or above the overload warning: a closing step was not taken."""


@dataclass
class _FingerState:
    """One finger's controller, travel and state; positions in mm, the controllers' unit."""

    finger: Finger
    controller: FrictionController
    limits: FingerLimits
    min_mm: float
    max_mm: float
    position_mm: float = 0.0
    mode: FrictionMode | None = None
    r_target: float | None = None
    window: ConvergenceWindow | None = None


class FrictionModeControl:
    """Both fingers' friction-mode control: one controller, target and position per finger.

    Args:
        controller: One controller for both fingers, or a mapping with one per
            finger (for per-finger step sizes, the subscript i of eq. (12)).
        limits: The finger travel, one for both or a mapping per finger, m.
        positions_m: The current position of each finger, m (each inside its travel).
        convergence: The convergence rule (its thresholds give the mode
            regions and targets, LC 0.40 and SC 1.00 by default).
        overload: The overload limit; no closing step is taken at or above
            its warning.

    Raises:
        ConfigError: If a finger is missing or unknown in a mapping, or an
            argument has the wrong type.
        SafetyLimitError: If a starting position lies outside its travel.
    """

    def __init__(
        self,
        controller: FrictionController | Mapping[Finger, FrictionController],
        limits: FingerLimits | Mapping[Finger, FingerLimits],
        positions_m: Mapping[Finger, float],
        convergence: ConvergenceRule | None = None,
        overload: OverloadLimit = DEFAULT_OVERLOAD,
    ) -> None:
        controllers = _per_finger("controller", controller, FrictionController)
        travels = _per_finger("limits", limits, FingerLimits)
        positions: dict[Finger, float] = _per_finger("positions_m", positions_m, (int, float))
        self._convergence = ConvergenceRule() if convergence is None else convergence
        if not isinstance(self._convergence, ConvergenceRule):
            raise ConfigError("convergence", "a ConvergenceRule", convergence)
        if not isinstance(overload, OverloadLimit):
            raise ConfigError("overload", "an OverloadLimit", overload)
        self._thresholds = self._convergence.thresholds
        self._overload = overload
        self._warn = overload.warn_r_img
        if not self._thresholds.sc_target < self._warn:
            raise ConfigError(
                "overload.warn_margin",
                f"a warning above the SC target {self._thresholds.sc_target:g}",
                round(self._warn, 4),
            )
        self._fingers = {
            f: _FingerState(
                f, controllers[f], travels[f], travels[f].min_m * 1000, travels[f].max_m * 1000
            )
            for f in FINGERS
        }
        for f in FINGERS:
            self.sync_position(f, positions[f])

    @property
    def convergence(self) -> ConvergenceRule:
        """The convergence rule in use."""
        return self._convergence

    @property
    def overload(self) -> OverloadLimit:
        """The overload limit in use."""
        return self._overload

    def set_target(
        self,
        mode: FrictionMode,
        fingers: Iterable[Finger] = FINGERS,
        r_target: float | None = None,
    ) -> None:
        """Drive ``fingers`` to ``mode``: r_img 0.40 for LC, 1.00 for SC. Resets their convergence.

        ``r_target`` squeezes an SC hold harder than the SC target (a pull
        reaction): an r_img from the SC target up to, not including, the
        overload warning (:attr:`OverloadLimit.warn_r_img`, 1.074 by default).

        Raises:
            ConfigError: For TRANSITION (not a target), an unknown finger, or an
                ``r_target`` outside SC's squeeze range or given for LC.
        """
        r_target = self.checked_r_target(mode, r_target)
        for finger in fingers:
            state = self._state(finger)
            state.mode, state.r_target = mode, r_target
            state.window = self._convergence.window(mode, r_target)

    def checked_r_target(self, mode: FrictionMode, r_target: float | None) -> float:
        """The r_img a target means: the mode's, or a checked SC squeeze ``r_target``.

        Raises:
            ConfigError: As :meth:`set_target`.
        """
        nominal = self._thresholds.target(mode)
        if r_target is None:
            return nominal
        lo, hi = self._thresholds.sc_target, self._warn
        if mode is not FrictionMode.SC or not (
            isinstance(r_target, (int, float)) and lo <= r_target < hi
        ):
            raise ConfigError(
                "r_target",
                f"an SC squeeze in [{lo:g}, {hi:.3f}) (the SC target up to the overload warning)",
                r_target,
            )
        return float(r_target)

    def clear_target(self, fingers: Iterable[Finger] = FINGERS) -> None:
        """Stop driving ``fingers``: later updates command no step until a new target.

        Raises:
            ConfigError: For an unknown finger.
        """
        for finger in fingers:
            state = self._state(finger)
            state.mode, state.r_target, state.window = None, None, None

    def target(self, finger: Finger) -> FrictionMode | None:
        """The mode ``finger`` is driven to, or None."""
        return self._state(finger).mode

    def position_m(self, finger: Finger) -> float:
        """The last commanded (or synced) position of ``finger``, m."""
        return self._state(finger).position_mm / 1000.0

    def converged(self, finger: Finger) -> bool:
        """Whether ``finger`` has met the convergence criterion at its last update."""
        window = self._state(finger).window
        return window is not None and window.converged

    def sync_position(self, finger: Finger, position_m: float) -> None:
        """Take ``finger``'s position from the gripper (after a hold or an outside move), m.

        Raises:
            SafetyLimitError: If the position lies outside the finger's travel.
        """
        state = self._state(finger)
        limits = state.limits
        if isinstance(position_m, bool) or not (
            isinstance(position_m, (int, float)) and limits.contains(position_m)
        ):
            raise SafetyLimitError(
                f"{finger}.position_m",
                f"a position in [{limits.min_m:g}, {limits.max_m:g}] m",
                position_m,
            )
        state.position_mm = float(position_m) * 1000.0

    def update(
        self, finger: Finger, r_img: float, position_m: float | None = None
    ) -> FingerCommand:
        """Process one camera frame of ``finger``: step its controller, saturate, judge.

        Convergence is judged on this frame's r_img (before the step acts).
        The step starts from ``position_m``, the finger's position when the
        frame was captured (the last command if None). A step that would
        cross a travel limit stops at the limit and the command is flagged
        ``saturated``; at or above the overload warning a closing step is not
        taken and the command is flagged ``overload_warning``.

        Args:
            finger: The finger the frame is from.
            r_img: The frame's red-area ratio, fraction.
            position_m: The finger's position at the frame's capture, m.

        Raises:
            ConfigError: For an unknown finger.
            ModelInputError: If r_img is NaN, negative or above 1.5.
            SafetyLimitError: If ``position_m`` lies outside the finger's travel.
        """
        state = self._state(finger)
        r = check_r_img(r_img)
        if position_m is not None:
            self.sync_position(finger, position_m)
        warning = r >= self._warn
        window = state.window
        if state.r_target is None or window is None:
            requested = 0.0
            converged, in_region = False, 0
        else:
            requested = state.controller.step(r, state.r_target)
            converged = window.add(r)
            in_region = window.in_region
        step = 0.0 if warning and requested < 0.0 else requested
        wanted = state.position_mm + step
        position = min(max(wanted, state.min_mm), state.max_mm)
        saturated = position != wanted
        delta = position - state.position_mm
        state.position_mm = position
        return FingerCommand(
            finger=state.finger,
            delta_m=delta / 1000.0,
            requested_m=requested / 1000.0,
            position_m=position / 1000.0,
            saturated=saturated,
            converged=converged,
            frames_in_band=in_region,
            r_img=r,
            r_target=state.r_target,
            overload_warning=warning,
        )

    def _state(self, finger: Finger) -> _FingerState:
        try:
            return self._fingers[finger]
        except (KeyError, TypeError):
            raise ConfigError("finger", f"one of {[f.value for f in FINGERS]}", finger) from None


def _per_finger(
    name: str, value: _T | Mapping[Finger, _T], kind: type | tuple[type, ...]
) -> dict[Finger, _T]:
    """One value for both fingers, or a mapping with exactly the two fingers."""
    names = [f.value for f in FINGERS]
    if isinstance(value, Mapping):
        unknown = sorted(set(map(str, value)) - set(names))
        missing = [f for f in FINGERS if f not in value]
        if unknown or missing:
            raise ConfigError(name, f"a mapping with exactly {names}", sorted(map(str, value)))
        values: dict[Finger, _T] = {f: value[f] for f in FINGERS}
    else:
        values = dict.fromkeys(FINGERS, value)
    for finger, item in values.items():
        if isinstance(item, bool) or not isinstance(item, kind):
            raise ConfigError(f"{name}[{finger}]", f"a {_kind_name(kind)}", item)
    return values


def _kind_name(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(k.__name__ for k in kinds)
