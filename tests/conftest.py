"""Fixtures shared by the whole suite: a clean blackboard and the real planner."""

from __future__ import annotations

import faulthandler
import sys

import pytest

from cavs_tasks.task.plan import Planner
from cavs_tasks.task.scene import load_scene

pytest_plugins = ["cavs_tasks.testing.fixtures"]


@pytest.fixture(autouse=True)
def _blackboard_cleared(clean_blackboard: None) -> None:
    """py_trees' blackboard is process-global: every test starts and ends with it empty."""


@pytest.fixture(scope="session")
def planner() -> Planner:
    """The planner on the packaged scene of Fig. 10."""
    return Planner(load_scene())


#: After the last test, interpreter shutdown (which reclaims every leftover rclpy
#: entity) must end within this long (s), or faulthandler's watchdog ends the
#: process with every thread's stack and exit code 1. It needs no GIL, so a
#: teardown blocked in C with the GIL held (the rclpy/Fast DDS hang of issue 9)
#: fails CI in bounded time instead of stalling it. Each test has the same bound
#: through ``faulthandler_timeout`` in pyproject.toml.
EXIT_TIMEOUT_S = 120.0


def pytest_unconfigure(config: pytest.Config) -> None:
    """Bound the interpreter's shutdown after the suite."""
    faulthandler.dump_traceback_later(EXIT_TIMEOUT_S, exit=True, file=sys.__stderr__)
