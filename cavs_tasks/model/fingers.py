"""The gripper's two fingers, i in {left, right} of eq. (12), and their travel (metres)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from cavs_tasks.errors import ConfigError

__all__ = ["FINGERS", "Finger", "FingerLimits"]


class Finger(StrEnum):
    """One of the gripper's two fingers, i in {left, right} of eq. (12)."""

    LEFT = "left"
    RIGHT = "right"


FINGERS: tuple[Finger, Finger] = (Finger.LEFT, Finger.RIGHT)


@dataclass(frozen=True)
class FingerLimits:
    """Travel of one finger along the grip axis, metres (opening positive).

    Raises:
        ConfigError: If the range is empty or not finite.
    """

    min_m: float
    max_m: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_m) and math.isfinite(self.max_m)):
            raise ConfigError("finger_limits", "finite bounds in m", (self.min_m, self.max_m))
        if not self.min_m < self.max_m:
            raise ConfigError("finger_limits", "min_m < max_m", (self.min_m, self.max_m))

    def contains(self, position_m: float) -> bool:
        """Whether a finger position (m) is within travel, bounds included."""
        return self.min_m <= position_m <= self.max_m
