"""One error hierarchy for cavs_tasks, rooted at :class:`CavsError`.

Every error names the *field* (or topic, or port) at fault, what was
*expected* and what was *got*, so a user can fix the input without reading
a traceback. Errors that are about bad values also derive from
:class:`ValueError`, so generic ``except ValueError`` code keeps working.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "CalibrationError",
    "CavsError",
    "ConfigError",
    "DriverError",
    "FrameError",
    "ModelInputError",
    "SafetyLimitError",
    "StaleDataError",
    "TreeLoadError",
]


def _show(value: Any) -> str:
    """Render a received value briefly: long reprs are cut so messages stay one line."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class CavsError(Exception):
    """Root of every error raised by cavs_tasks.

    Args:
        field: The field, port, topic or file the error is about.
        expected: What was expected, in words ("a float in [0, 1.5]").
        got: What was received. Omitted from the message when ``None``
            and ``show_got`` is false.
        detail: Optional extra sentence.
    """

    def __init__(
        self,
        field: str,
        expected: str,
        got: Any = None,
        *,
        detail: str = "",
        show_got: bool = True,
    ) -> None:
        self.field = field
        self.expected = expected
        self.got = got
        self.detail = detail
        message = f"{field}: expected {expected}"
        if show_got:
            message += f", got {_show(got)}"
        if detail:
            message += f" ({detail})"
        super().__init__(message)


class ConfigError(CavsError, ValueError):
    """A config or scene value is missing, unknown, mistyped or out of range."""


class ModelInputError(CavsError, ValueError):
    """A model function got a value outside its domain (NaN, negative d, r out of range)."""


class FrameError(CavsError, ValueError):
    """A camera frame has the wrong shape, dtype, channel count or encoding, or is empty."""


class CalibrationError(CavsError):
    """A calibration record is missing, corrupt, or of another schema version."""


class DriverError(CavsError):
    """A backend (simulator or ROS 2) could not do what was asked."""


class StaleDataError(DriverError):
    """Sensor data is older than allowed, or never arrived."""


class SafetyLimitError(CavsError, ValueError):
    """A command would move a finger or the arm outside its limits; it was not executed."""


class TreeLoadError(CavsError, ValueError):
    """A BT XML file is malformed or uses an unknown node, port or value.

    Args:
        file: The XML file (or ``"<string>"``).
        line: The 1-based line of the offending element, or 0 if unknown.
        field: The node, attribute or port at fault.
        expected: What was expected.
        got: What was found.
    """

    def __init__(
        self, file: str, line: int, field: str, expected: str, got: Any = None, **kw: Any
    ) -> None:
        self.file = file
        self.line = line
        super().__init__(f"{file}:{line}: {field}", expected, got, **kw)
