"""Fixtures of the simulator tests."""

from __future__ import annotations

import pytest
from sim_helpers import Run, scripted_run


@pytest.fixture(scope="session")
def nominal_run() -> Run:
    """The nominal scripted routine, run once for the session, with a trace."""
    return scripted_run(trace=True)
