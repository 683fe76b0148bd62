"""The simulated person of operator mode (Sec. V-C): hands that move the arm, and a self-confirmer.

In the paper's experiment a person moved the arm while the friction mode was
controlled automatically. On the simulator nobody's hands are on the arm, so
:class:`SimulatedPerson` stands in for them: it is an
:class:`~cavs_tasks.drivers.base.Arm` whose motions are a person's
(:mod:`.hand_motion`: minimum-jerk strokes along the planned waypoints, a
seeded placement error, one correction from the distance readout) played on
the simulated arm in freedrive (:meth:`~cavs_tasks.drivers.sim.arm.SimArm.follow`).
An operator step hands its motion to it once the step is confirmed.

:class:`AutoOperator` confirms every operator step at once (``--operator
auto``: tests, CI and campaigns); a person at a terminal confirms with Enter
instead (the CLI's operator).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from cavs_tasks.drivers.base import MotionStatus, Pose, Workspace
from cavs_tasks.drivers.sim.arm import SimArm
from cavs_tasks.drivers.sim.config import ArmLimits
from cavs_tasks.drivers.sim.hand_motion import HandPath, PersonSettings, Placement, hand_path

__all__ = ["PERSON_STREAM", "AutoOperator", "SimulatedPerson"]

#: Added to the run's seed for the person's random stream, so the person's
#: errors are drawn apart from the cameras' and the wrist's noise (seeded by
#: the run's seed alone) and adding a person changes none of them.
PERSON_STREAM = 15


class SimulatedPerson:
    """The arm as a simulated person moves it by hand; an :class:`~cavs_tasks.drivers.base.Arm`.

    ``move_along`` (and ``move_to``) start the person's motion through the
    waypoints (:func:`~cavs_tasks.drivers.sim.hand_motion.hand_path`); the rest
    is the arm's: its pose, its status (RUNNING until the person's correction
    ends), ``cancel`` (the person stops where the hand is) and ``stop``.

    Args:
        arm: The simulated arm the person moves.
        limits: The arm's speed limits, which the person keeps to.
        settings: How the person moves (default :class:`PersonSettings`).
        seed: The run's seed; the person's errors come from their own stream
            (:data:`PERSON_STREAM`).
    """

    def __init__(
        self,
        arm: SimArm,
        limits: ArmLimits,
        settings: PersonSettings | None = None,
        seed: int = 0,
    ) -> None:
        self._arm = arm
        self._limits = limits
        self.settings = settings or PersonSettings()
        self._rng = np.random.default_rng([seed, PERSON_STREAM])
        self.paths: list[HandPath] = []
        """Every motion the person made, in order (its placement errors included)."""

    @property
    def workspace(self) -> Workspace:
        """The arm's box, m."""
        return self._arm.workspace

    @property
    def last_placement(self) -> Placement | None:
        """The errors of the last motion, or None before the first."""
        return self.paths[-1].placement if self.paths else None

    def pose(self) -> Pose:
        """The TCP pose."""
        return self._arm.pose()

    def move_to(self, target: Pose, speed: float) -> None:
        """Move the arm by hand to ``target`` (see :meth:`move_along`)."""
        self.move_along([target], speed)

    def move_along(self, waypoints: Sequence[Pose], speed: float) -> None:
        """Move the arm by hand through ``waypoints``, at a mean speed from ``speed`` (m/s).

        The stroke's mean speed is ``speed`` times the person's ``speed_factor``.

        Raises:
            SafetyLimitError: For no waypoints, a waypoint outside the
                workspace or a speed outside (0, max], as the arm refuses them;
                nothing moves.
        """
        self._arm.check_motion(waypoints, speed)  # the arm's refusals, counted by the referee
        box, limits = self._arm.workspace, self._limits
        path = hand_path(
            self._arm.pose(),
            waypoints,
            speed,
            self.settings,
            self._rng,
            limits.max_speed_m_s,
            limits.max_angular_speed_rad_s,
            (box.lower, box.upper),
        )
        self._arm.follow(path)
        self.paths.append(path)

    def status(self) -> MotionStatus:
        """The state of the person's current or last motion."""
        return self._arm.status()

    def cancel(self) -> None:
        """Tell the person to stop: the hand stops where it is (CANCELLED)."""
        self._arm.cancel()

    def stop(self) -> None:
        """Protective stop of the arm."""
        self._arm.stop()


class AutoOperator:
    """An :class:`~cavs_tasks.drivers.base.Operator` who confirms every request at once.

    ``--operator auto``: with a :class:`SimulatedPerson` moving the arm, a
    manual run needs nobody at the terminal (tests, CI, campaigns).

    Args:
        on_request: Called with each prompt (e.g. to print it), or None.
    """

    def __init__(self, on_request: Callable[[str], None] | None = None) -> None:
        self._on_request = on_request
        self.prompts: list[str] = []
        """Every request, in order."""

    def request(self, prompt: str) -> None:
        """Take the request; it is confirmed already."""
        self.prompts.append(prompt)
        if self._on_request is not None:
            self._on_request(prompt)

    def confirmed(self) -> bool:
        """Always: the request was confirmed as it was made."""
        return True
