"""The interface every friction-mode controller implements, and its input check."""

from __future__ import annotations

import math
from collections.abc import Callable
from numbers import Real
from typing import Protocol, runtime_checkable

from cavs_tasks.errors import ConfigError, ModelInputError
from cavs_tasks.model.geometry import R_MAX

__all__ = ["FrictionController", "check_config_number", "check_r_img"]


@runtime_checkable
class FrictionController(Protocol):
    """One finger's controller: a finger step from the measured and desired r_img."""

    def step(self, r_img: float, r_target: float) -> float:
        """The desired finger displacement Delta d_f for this frame, mm (opening positive).

        Args:
            r_img: Measured red-area ratio, fraction (eq. (11); 0.40, not 40).
            r_target: Desired red-area ratio r_imgd, fraction.

        Raises:
            ModelInputError: If either ratio is NaN, negative or above 1.5.
        """
        ...


def check_r_img(value: float, name: str = "r_img") -> float:
    """Validate a red-area ratio (a fraction in [0, 1.5]) and return it as a float.

    Raises:
        ModelInputError: If the value is not a real number, is NaN, negative or above 1.5.
    """
    if type(value) is float and 0.0 <= value <= R_MAX:
        return value  # the common case, checked without the ABC test below
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ModelInputError(name, "a real number (a fraction, 0.40 not 40)", value)
    if not 0.0 <= value <= R_MAX or math.isnan(value):
        raise ModelInputError(name, f"a fraction in [0, {R_MAX:g}] (0.40, not 40)", value)
    return float(value)


def check_config_number(
    field: str, value: object, ok: Callable[[float], bool], expected: str
) -> float:
    """Validate a config number: real, finite, not a bool, and ``ok(value)``.

    Raises:
        ConfigError: Naming ``field``, ``expected`` and the value received.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ConfigError(field, expected, value)
    number = float(value)
    if not (math.isfinite(number) and ok(number)):
        raise ConfigError(field, expected, value)
    return number
