"""A clock that moves only when told to, and drives the fakes with it."""

from __future__ import annotations

import math
from collections.abc import Callable

from cavs_tasks.errors import ConfigError

__all__ = ["ManualClock"]


class ManualClock:
    """An injectable :class:`~cavs_tasks.drivers.base.Clock`, advanced explicitly. Seconds.

    Fakes subscribe with :meth:`on_advance`; each :meth:`advance` then steps
    them once, in subscription order, after the time has moved. One advance
    is one camera frame and one arm control step of the fakes.

    Args:
        start: Initial time, s.
    """

    def __init__(self, start: float = 0.0) -> None:
        if not math.isfinite(start):
            raise ConfigError("ManualClock.start", "a finite time in s", start)
        self._now = float(start)
        self._listeners: list[Callable[[float], None]] = []

    def now(self) -> float:
        """Current time, s."""
        return self._now

    def advance(self, dt: float) -> None:
        """Move time forward by ``dt`` s and step every subscriber.

        Raises:
            ConfigError: If ``dt`` is negative or not finite.
        """
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ConfigError("ManualClock.advance.dt", "a finite time step >= 0 s", dt)
        self._now += dt
        for listener in self._listeners:
            listener(self._now)

    def on_advance(self, listener: Callable[[float], None]) -> None:
        """Call ``listener(now)`` after every advance."""
        self._listeners.append(listener)
