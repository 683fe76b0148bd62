"""When a friction mode counts as reached and held: the one convergence rule.

Sec. V-C asks the loop to hold r_img "at around" 40 % to slide and 100 % to
hold, and Sec. IV-B puts the LC/SC boundary at 44 %: the LC target sits 4
points below it "taking account of the noise effect". The rule reads those
two numbers directly. A finger has *reached and held* its mode when, over
the last ``frames`` camera frames,

1. every frame lies in the target mode's region (LC: r_img < 0.44; SC:
   r_img >= 0.926, where Fig. 3's SC begins), and
2. the window's mean lies within ``margin`` (the paper's 4-point noise
   margin) of the target (0.40 or 1.00).

The first condition refuses a limit cycle that crosses into another mode's
region, however well it is centred: eq. (12)'s LC cycle 0.35 -> 0.49 -> 0.42
is LC only two frames in three. The second refuses a finger parked at the
edge of its region (r_img 0.93 is SC, but not the held SC of 100 %). A
limit cycle that stays inside the region and is centred on the target meets
it, so the paper's own law can.

``frames`` defaults to 6: two periods of eq. (12)'s slowest limit cycle.
With its steps of -0.5 and +0.25 mm, a cycle is one closing step and two
opening steps (|close| = 2 x open), 3 frames; a window of two full cycles
cannot be filled by a cycle that leaves the region once a period, and at
30 frames/s it is 0.2 s.

The friction loop (through :class:`~cavs_tasks.control.FrictionModeControl`)
applies the rule and reports it as ``FingerState.converged``; the tree's
wait, the guard's regions, the scripted sequences, the testing fakes and the
ROS 2 reports all read that, or this module.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from cavs_tasks.control.controller import check_config_number
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode, ModeThresholds

__all__ = [
    "DEFAULT_CONVERGENCE",
    "DEFAULT_CONVERGENCE_FRAMES",
    "NOISE_MARGIN",
    "ConvergenceRule",
    "ConvergenceWindow",
]

NOISE_MARGIN = round(DEFAULT_THRESHOLDS.lc_max - DEFAULT_THRESHOLDS.lc_target, 6)
"""The paper's noise margin, fraction: 0.04, the LC target (40 %) below the LC
boundary (44 %), "taking account of the noise effect" (Sec. V-C, Sec. IV-B)."""

DEFAULT_CONVERGENCE_FRAMES = 6
"""Frames of the window: two periods of eq. (12)'s 3-frame limit cycle (one
-0.5 mm close, two +0.25 mm opens); not in the paper. 0.2 s at 30 frames/s."""


@dataclass(frozen=True)
class ConvergenceRule:
    """The friction mode is reached and held (see the module docstring).

    Args:
        frames: Frames in the window, >= 1 (default :data:`DEFAULT_CONVERGENCE_FRAMES`).
        margin: Largest distance of the window's mean from the target,
            fraction, in (0, 0.5] (default :data:`NOISE_MARGIN`, 0.04).
        thresholds: The mode regions and targets.

    Raises:
        ConfigError: If a value is out of range or of the wrong type.
    """

    frames: int = DEFAULT_CONVERGENCE_FRAMES
    margin: float = NOISE_MARGIN
    thresholds: ModeThresholds = DEFAULT_THRESHOLDS

    def __post_init__(self) -> None:
        if isinstance(self.frames, bool) or not isinstance(self.frames, int) or self.frames < 1:
            raise ConfigError("convergence.frames", "an integer >= 1", self.frames)
        check_config_number(
            "convergence.margin", self.margin, lambda v: 0 < v <= 0.5, "a fraction in (0, 0.5]"
        )
        if not isinstance(self.thresholds, ModeThresholds):
            raise ConfigError("convergence.thresholds", "a ModeThresholds", self.thresholds)

    def region(self, mode: FrictionMode) -> tuple[float, float]:
        """The r_img region [lo, hi) of ``mode``: LC [0, 0.44), SC [0.926, inf).

        Raises:
            ConfigError: For TRANSITION, which is not a mode to be held.
        """
        return self.thresholds.region(mode)

    def window(self, mode: FrictionMode, target: float | None = None) -> ConvergenceWindow:
        """A fresh window judging frames against ``mode`` (and ``target``, an SC squeeze)."""
        return ConvergenceWindow(self, mode, target)


DEFAULT_CONVERGENCE = ConvergenceRule()
"""The rule with the paper's numbers: 6 frames, margin 0.04."""


class ConvergenceWindow:
    """One finger's last frames, judged by a :class:`ConvergenceRule` for one mode.

    Args:
        rule: The rule.
        mode: The target mode (LC or SC).
        target: The r_img the mean must come within the margin of; the
            mode's target by default (an SC squeeze passes its own).

    Raises:
        ConfigError: For TRANSITION.
    """

    __slots__ = ("_frames", "_hi", "_lo", "_margin", "_target", "_values", "in_region")

    def __init__(
        self, rule: ConvergenceRule, mode: FrictionMode, target: float | None = None
    ) -> None:
        self._lo, self._hi = rule.region(mode)
        self._target = rule.thresholds.target(mode) if target is None else target
        self._margin = rule.margin
        self._frames = rule.frames
        self._values: deque[float] = deque(maxlen=rule.frames)
        self.in_region = 0
        """Consecutive frames, the last one included, inside the mode's region."""

    def add(self, r_img: float) -> bool:
        """Judge one more frame's r_img (fraction); whether the mode is now reached and held."""
        self._values.append(r_img)
        self.in_region = self.in_region + 1 if self._lo <= r_img < self._hi else 0
        return self.converged

    @property
    def converged(self) -> bool:
        """Whether the last ``frames`` frames meet the rule."""
        if self.in_region < self._frames:
            return False
        mean = math.fsum(self._values) / self._frames
        return abs(mean - self._target) <= self._margin + 1e-12
