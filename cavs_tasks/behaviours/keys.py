"""The blackboard keys of cavs_tasks behaviours: every one of them, in one place.

Behaviours talk to the robot through the drivers handed to ``setup()``, not
through the blackboard. The blackboard carries only the tree's *intent* that
one behaviour states and others follow:

- ``/cavs/target_mode/left`` and ``/cavs/target_mode/right``: written by
  :class:`~cavs_tasks.behaviours.friction.SetFrictionMode`; read by
  :class:`~cavs_tasks.behaviours.friction.WaitForFrictionMode` and
  :class:`~cavs_tasks.behaviours.guard.FrictionModeGuard` when they are given
  no ``mode``.

The value is a :class:`~cavs_tasks.model.modes.FrictionMode` (LC or SC): the
mode the tree last asked the friction loop to hold on that finger. Because
Wait and Guard follow it, editing only ``mode=`` of a step's SetFrictionMode
changes the whole step consistently.
"""

from __future__ import annotations

from types import MappingProxyType

from cavs_tasks.drivers.base import Finger

__all__ = ["NAMESPACE", "TARGET_MODE"]

NAMESPACE = "/cavs"
"""Root of every blackboard key cavs_tasks writes."""

TARGET_MODE = MappingProxyType(
    {finger: f"{NAMESPACE}/target_mode/{finger.value}" for finger in Finger}
)
"""Per finger: the friction mode the tree last set (FrictionMode)."""
