"""The simulator as a runner backend: time passes by stepping the world.

Sim time runs as fast as the physics steps, except while an operator step
waits for a person (Sec. V-C's operator mode): then it runs at wall pace
(:meth:`SimBackend.pace_to_wall`), so the friction loop holds for as long as
the person takes, as it would on the robot.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from cavs_tasks.drivers.base import Robot
from cavs_tasks.drivers.sim.world import SimWorld
from cavs_tasks.task.goals import TaskGoal
from cavs_tasks.task.verdict import Verdict

__all__ = ["SimBackend"]


class SimBackend:
    """The runner's ``Backend`` (and ``WallPaced``, :mod:`cavs_tasks.runtime.runner`) over a world.

    Args:
        world: The simulation.
        goal: The referee's goal.
        wall: The wall clock for the wall pace, s (``time.perf_counter``).
        sleep: How to wait for it, s (``time.sleep``).
    """

    def __init__(
        self,
        world: SimWorld,
        goal: TaskGoal | None = None,
        *,
        wall: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.world = world
        self.goal = goal
        self._robot = world.robot
        self._wall, self._sleep = wall, sleep
        self._paced_from: tuple[float, float] | None = None

    @property
    def robot(self) -> Robot:
        """The simulated robot."""
        return self._robot

    def pace_to_wall(self, on: bool) -> None:
        """Run sim time no faster than the wall from now on (``on``), or as fast as it steps."""
        self._paced_from = (self._wall(), self.world.clock.t) if on else None

    def advance_to(self, t: float) -> None:
        """Step the physics until sim time reaches ``t``, s (at wall pace, first wait for it)."""
        world = self.world
        if self._paced_from is not None:
            wall0, sim0 = self._paced_from
            ahead = (t - sim0) - (self._wall() - wall0)
            if ahead > 0.0:
                self._sleep(ahead)
        while world.clock.t + 1e-9 < t:
            world.step()

    def verdict(self) -> Verdict | None:
        """The referee's verdict on the run so far, against the task's goal."""
        return self.world.verdict(self.goal)

    def stop_requested(self) -> str | None:
        """None: nothing outside a simulated run asks it to stop."""
        return None
