"""Guarding a motion: fail it if the friction mode leaves its band while the arm moves.

The idiom is a parallel whose success is the motion's and whose failure is
anyone's (py_trees ``SuccessOnSelected`` on the motion):

.. code-block:: python

    guarded(SlideAlongTube(grip_point="wrap"), FrictionModeGuard())

or, in BT XML,

.. code-block:: xml

    <Guarded name="SlideGuarded">
      <SlideAlongTube grip_point="wrap"/>
      <FrictionModeGuard/>
    </Guarded>

When the motion succeeds, the guard is stopped (INVALID). When the guard
fails, the parallel fails and stops the motion, whose ``terminate`` cancels
the arm. The first child is the motion; every later child is a guard.
"""

from __future__ import annotations

from collections.abc import Sequence

from py_trees.behaviour import Behaviour
from py_trees.common import ParallelPolicy, Status
from py_trees.composites import Parallel
from py_trees.ports import PortInformation, PortsMixin

from cavs_tasks.behaviours.base import (
    count_check,
    inputs,
    number_check,
    ports,
)
from cavs_tasks.behaviours.friction import ModeFollower
from cavs_tasks.drivers.base import Finger
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.limits import DEFAULT_OVERLOAD
from cavs_tasks.model.modes import FrictionMode

__all__ = [
    "DEFAULT_MAX_OUT_FRAMES",
    "DEFAULT_OVERLOAD_R_IMG",
    "DEFAULT_STALE_AFTER_S",
    "FrictionModeGuard",
    "Guarded",
    "guarded",
]

DEFAULT_OVERLOAD_R_IMG = DEFAULT_OVERLOAD.r_img
"""r_img above which a finger is overloaded, fraction: the one overload limit
(:class:`~cavs_tasks.control.OverloadLimit`, Fig. 3's 2.0 N, r_img 1.114). The
friction loop holds the fingers there too; the guard fails its motion where
no loop does first. Sec. V-D's excursions above 100 % stay below it."""

DEFAULT_MAX_OUT_FRAMES = 5
"""Consecutive new frames out of the mode's band before the guard trips. Eq. (12)
corrects r_img by one step a frame and limit-cycles about its target (Sec. V-C,
NOTES), so brief excursions must not trip it; 5 is an assumption."""

DEFAULT_STALE_AFTER_S = 0.5
"""Time without a new frame from a finger's camera before the guard trips, s.
An assumption: many frame periods at the tens-of-Hz camera rate."""


class FrictionModeGuard(ModeFollower):
    """RUNNING while the friction mode holds; FAILURE, with the reason, when it does not.

    On every new frame of each selected finger it checks, in order:

    - contact: the CAVS still touches the tube;
    - overload: r_img <= ``overload``;
    - band: r_img is in the mode's region (LC: below ``lc_max`` = 0.44; SC: at
      or above ``sc_min`` = 0.926; ``ModeThresholds.region``, the region of
      the convergence rule). Out of band for more than
      ``max_out_frames`` consecutive frames trips it, so eq. (12)'s limit
      cycle does not.

    It also trips when a camera sends no new frame for ``stale_after`` s.
    It never succeeds: run it in parallel with a motion (:func:`guarded`).

    Args:
        mode: "LC" or "SC"; omitted, each finger's target set by the last
            SetFrictionMode (see :mod:`cavs_tasks.behaviours.keys`).
        fingers: "both" (default), "left" or "right".
        overload: r_img limit, fraction (default :data:`DEFAULT_OVERLOAD_R_IMG`).
        max_out_frames: Frames allowed out of band (default :data:`DEFAULT_MAX_OUT_FRAMES`).
        stale_after: Seconds without a new frame (default :data:`DEFAULT_STALE_AFTER_S`).
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``friction``, ``robot`` (for its clock), optional ``thresholds``.
    """

    PORTS = inputs(
        overload=(
            PortInformation(float, required=False, default_value=DEFAULT_OVERLOAD_R_IMG),
            number_check(0.0, 1.5, lo_open=True),
        ),
        max_out_frames=(
            PortInformation(int, required=False, default_value=DEFAULT_MAX_OUT_FRAMES),
            count_check(0, 10_000),
        ),
        stale_after=(
            PortInformation(float, required=False, default_value=DEFAULT_STALE_AFTER_S),
            number_check(0.0, 3600.0, lo_open=True, unit="s"),
        ),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        mode: FrictionMode | str | None = None,
        fingers: str | None = None,
        overload: float | None = None,
        max_out_frames: int | None = None,
        stale_after: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(
            name,
            behaviour_class_name,
            mode=mode,
            fingers=fingers,
            overload=overload,
            max_out_frames=max_out_frames,
            stale_after=stale_after,
        )
        self._bands: list[tuple[float, float]] = []
        self._last_new: list[float] = []
        self._out: list[int] = []
        self._overload = DEFAULT_OVERLOAD_R_IMG
        self._max_out = DEFAULT_MAX_OUT_FRAMES
        self._stale_after = DEFAULT_STALE_AFTER_S

    def begin(self) -> None:
        """Fix the modes and their bands; frames already seen are not judged again."""
        assert self._robot is not None
        values = self.read_inputs()
        self.follow(values)
        self._overload = values["overload"]
        self._max_out = values["max_out_frames"]
        self._stale_after = values["stale_after"]
        self._bands = [self._thresholds.region(m) for m in self._modes]
        self._last_new = [self._robot.clock.now()] * len(self._fingers)
        self._out = [0] * len(self._fingers)
        self.feedback_message = "guarding " + ", ".join(
            f"{f} {m}" for f, m in zip(self._fingers, self._modes, strict=True)
        )

    def poll(self) -> Status:
        """Judge each new frame; RUNNING while all is well."""
        assert self._friction is not None and self._robot is not None
        now = self._robot.clock.now()
        for i, finger in enumerate(self._fingers):
            state = self._friction.state(finger)
            if not state.stamp > self._last_stamp[i]:
                if now - self._last_new[i] > self._stale_after:
                    return self.fail(
                        f"no new frame from the {finger} camera for "
                        f"{now - self._last_new[i]:.2f} s (limit {self._stale_after:g} s)"
                    )
                continue
            self._last_stamp[i] = state.stamp
            self._last_new[i] = now
            r = state.r_img
            if not state.contact:
                return self.fail(f"{finger} finger lost contact during {self._modes[i]}")
            if r > self._overload:
                return self.fail(
                    f"{finger} finger overloaded: r_img {r:.2f} > {self._overload:.2f}"
                )
            lo, hi = self._bands[i]
            if lo <= r < hi:
                self._out[i] = 0
                continue
            self._out[i] += 1
            if self._out[i] > self._max_out:
                return self.fail(self._band_reason(i, finger, r, state.saturated))
        return Status.RUNNING

    def _band_reason(self, i: int, finger: Finger, r_img: float, saturated: bool) -> str:
        th = self._thresholds
        need = f"< {th.lc_max:.2f}" if self._modes[i] is FrictionMode.LC else f">= {th.sc_min:.3f}"
        return (
            f"{finger} finger left {self._modes[i]} for {self._out[i]} frames: r_img "
            f"{r_img:.2f}, {self._modes[i]} needs {need}"
            + (" (finger at its travel limit)" if saturated else "")
        )


class Guarded(PortsMixin, Parallel):
    """A motion run in parallel with guards: SUCCESS with the motion, FAILURE with anyone.

    Args:
        name: Node name.
        children: The motion first, then one or more guards.
        behaviour_class_name: XML tag (set by the parser).

    Raises:
        ConfigError: With fewer than two children.
    """

    INPUT_PORTS = ports()  # a composite, not TypedPorts: no ports
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        name: str = "Guarded",
        children: Sequence[Behaviour] | None = None,
        behaviour_class_name: str | None = None,
    ) -> None:
        kids = list(children or [])
        if len(kids) < 2:
            raise ConfigError(
                f"{name}.children", "a motion followed by one or more guards", len(kids)
            )
        super().__init__(
            name=name,
            policy=ParallelPolicy.SuccessOnSelected([kids[0]], synchronise=True),
            children=kids,
            behaviour_class_name=behaviour_class_name,
        )


def guarded(motion: Behaviour, *guards: Behaviour, name: str = "") -> Guarded:
    """Run ``motion`` guarded by ``guards`` (see :class:`Guarded`).

    Args:
        motion: The behaviour whose success is the parallel's.
        *guards: One or more reactive checks, e.g. :class:`FrictionModeGuard`.
        name: Node name; "Guarded" + the motion's name when empty.

    Raises:
        ConfigError: Without a guard.
    """
    return Guarded(name=name or f"Guarded{motion.name}", children=[motion, *guards])
