"""Slide in LC until the robot's own sensors say so: :class:`SlideUntil` (Sec. V-C, steps 2 and 4).

The open-loop :class:`~cavs_tasks.behaviours.motions.SlideAlongTube` slides
to where the plan says a grip point is. :class:`SlideUntil` slides the same
way but stops as soon as a *sensed* condition holds, and fails, with the
reason, if the slide reaches its grip point or its travel limit first.
Every condition is read from the robot's streams only:

- ``pull_rise``: the wrist wrench's in-plane force has changed by at least
  ``threshold`` N since the slide began (the tube catching on something, a
  hook seating, a feature dragged against the fingers);
- ``pull_drop``: the in-plane pull has fallen by at least ``threshold`` N
  along the direction it had when the slide began (the tube going slack);
- ``pull_above``: the in-plane pull, less the wrist's bias (``bias_x``,
  ``bias_y``, from :class:`~cavs_tasks.behaviours.pull.TareWrist`), is at
  least ``threshold`` N: a level, not a change, so a grip that drags the tube
  is felt wherever the slide began;
- ``r_img_change``: either finger's r_img has moved by at least
  ``threshold`` (a fraction) from its value when the slide began (a load on
  the CAVS: the pull across the grip presses one finger and relieves the
  other, see the README's "Tube loads on the CAVS").

Changes are measured from readings taken by the leaf itself, so a wrist
sensor's constant bias cancels: before a pull condition's slide starts, the
leaf stands still for :data:`WRENCH_WINDOW` readings and takes their mean as
its reference, and it compares the mean of the last :data:`WRENCH_WINDOW`
readings with it while sliding. The travel is the arm's measured TCP
displacement from where the slide began.

The leaf writes where it stopped to its output port ``travel_m``
(:meth:`~cavs_tasks.behaviours.base.TypedPorts.write_output`).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from enum import StrEnum
from typing import Any

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    PortCheck,
    inputs,
    measured_strain_ports,
    number_check,
    ports,
    require,
)
from cavs_tasks.behaviours.motions import SlideAlongTube
from cavs_tasks.drivers.base import FINGERS, FrictionLoop, MotionState, WristWrench
from cavs_tasks.errors import ConfigError, DriverError

__all__ = ["WRENCH_WINDOW", "PullFilter", "SlideCondition", "SlideUntil"]

WRENCH_WINDOW = 8
"""Wrist readings averaged for a pull, samples. Not in the paper: with the
simulated sensor's 0.1 N noise a mean of 8 has 0.035 N sd per axis, so a
change of two means has 0.05 N: a threshold of 0.25 N or more (five of those)
is not tripped by noise (a false trip per slide is then below 1e-5), and the
mean lags a step by 4 samples (0.13 s at 30 Hz, 2.7 mm of a 20 mm/s slide)."""


class SlideCondition(StrEnum):
    """What :class:`SlideUntil` waits for."""

    PULL_RISE = "pull_rise"
    PULL_DROP = "pull_drop"
    PULL_ABOVE = "pull_above"
    R_IMG_CHANGE = "r_img_change"


def _condition(value: object) -> SlideCondition:
    if isinstance(value, SlideCondition):
        return value
    if isinstance(value, str) and value.strip().lower() in SlideCondition.__members__.values():
        return SlideCondition(value.strip().lower())
    raise ValueError(value)


def _on_felt(value: object) -> str:
    if isinstance(value, str) and value.strip().lower() in ("succeed", "fail"):
        return value.strip().lower()
    raise ValueError(value)


class PullFilter:
    """The mean in-plane wrist force over the last ``window`` new readings, N.

    A reading counts once: a repeated stamp is the same reading.
    """

    def __init__(self, window: int = WRENCH_WINDOW) -> None:
        self._window = window
        self._samples: deque[tuple[float, float]] = deque(maxlen=window)
        self._stamp = -math.inf
        self.count = 0
        """New readings taken so far."""

    def add(self, wrench: WristWrench, owner: str) -> None:
        """Take the sensor's newest reading if it is new.

        Raises:
            DriverError: If the sensor has not sent a reading yet.
        """
        reading = wrench.latest()
        if reading is None:
            raise DriverError(f"{owner}.wrench", "a wrist wrench reading", "none yet")
        if reading.stamp != self._stamp:
            self._stamp = reading.stamp
            self._samples.append((reading.force[0], reading.force[1]))
            self.count += 1

    @property
    def full(self) -> bool:
        """Whether ``window`` readings have been taken."""
        return len(self._samples) == self._window

    def mean(self) -> tuple[float, float]:
        """The mean (fx, fy) of the readings held, N."""
        n = max(len(self._samples), 1)
        return (sum(s[0] for s in self._samples) / n, sum(s[1] for s in self._samples) / n)


class SlideUntil(SlideAlongTube):
    """Slide the fingertips along the tube toward a grip point until a sensed condition holds.

    Run it in LC. SUCCESS when the condition holds (the arm is stopped there);
    FAILURE with a reason when the slide reaches ``grip_point`` or travels
    ``max_travel_m`` without it, or when the sensor it needs is missing.
    With ``on_felt="fail"`` it is a guarded slide instead: the condition is a
    FAILURE with what was felt, and reaching the grip point is the SUCCESS
    (the travel limit and a missing sensor stay failures, unlike under an
    Inverter). Before judging the end of a slide it waits until its window
    holds readings taken after the arm stopped.

    Args:
        grip_point: The grip point of the scene the slide heads for; reaching
            it without the condition is a failure.
        until: "pull_rise", "pull_drop", "pull_above" or "r_img_change".
        threshold: The change that ends the slide: N for a pull, a fraction
            for r_img.
        max_travel_m: Longest slide, m, measured on the arm's pose.
        on_felt: "succeed" (stop there, SUCCESS) or "fail" (a guard).
        bias_x: The wrist's x bias, N (``pull_above`` needs both).
        bias_y: The wrist's y bias, N.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).
        short_of_m: Head for this much tube (m, unstretched) before the
            grip point (:class:`~cavs_tasks.behaviours.motions.SlideAlongTube`).
        anchor_strain: The anchor piece's strain as measured (``Prestretch``):
            the grip point is placed on the tube with it.
        axial_stiffness_n: The tube's EA as measured (``Prestretch``). With it
            and the bias, the pull read before the slide (an LC grip sliding
            holds the piece at its capacity) over EA is the held piece's
            strain, and the grip point is placed with that, not the plan's.

    Setup kwargs: ``robot`` (with ``wrench`` for a pull condition),
    ``friction``, ``planner``.
    """

    INSTRUCTION = "Slide the fingertips along the tube toward the {grip_point} point until {until}"
    PORTS = inputs(
        until=(
            PortInformation(str, description="pull_rise, pull_drop, pull_above or r_img_change"),
            PortCheck("pull_rise, pull_drop, pull_above or r_img_change", _condition),
        ),
        threshold=(
            PortInformation(float, description="N for a pull, a fraction for r_img"),
            number_check(0.0, 10.0, lo_open=True),
        ),
        # 0.3 m: about the tube's length (320 mm, Sec. V-B), the longest slide it allows.
        max_travel_m=(
            PortInformation(
                float, required=False, default_value=0.3, description="longest slide, m"
            ),
            number_check(0.0, 0.5, lo_open=True, unit="m"),
        ),
        on_felt=(
            PortInformation(
                str,
                required=False,
                default_value="succeed",
                description="succeed: SUCCESS when felt; fail: FAILURE when felt (a guard)",
            ),
            PortCheck('"succeed" or "fail"', _on_felt),
        ),
        bias_x=(
            PortInformation(float, required=False, description="the wrist's x bias, N"),
            number_check(-50.0, 50.0, unit="N"),
        ),
        bias_y=(
            PortInformation(float, required=False, description="the wrist's y bias, N"),
            number_check(-50.0, 50.0, unit="N"),
        ),
        **measured_strain_ports(),
    )
    OUTPUT_PORTS = ports(
        travel_m=PortInformation(float, description="how far the slide went, m"),
    )

    def __init__(
        self,
        grip_point: str | None = None,
        until: str | SlideCondition | None = None,
        threshold: float | None = None,
        max_travel_m: float | None = None,
        on_felt: str | None = None,
        bias_x: float | None = None,
        bias_y: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
        short_of_m: float | None = None,
        anchor_strain: float | None = None,
        axial_stiffness_n: float | None = None,
    ) -> None:
        super().__init__(grip_point, name, behaviour_class_name, short_of_m=short_of_m)
        given = {
            "anchor_strain": anchor_strain,
            "axial_stiffness_n": axial_stiffness_n,
            "until": until,
            "threshold": threshold,
            "max_travel_m": max_travel_m,
            "on_felt": on_felt,
            "bias_x": bias_x,
            "bias_y": bias_y,
        }
        for port, value in given.items():
            if value is not None:
                self._given[port] = self.check(port, value)
        self._friction: FrictionLoop | None = None
        self._values: dict[str, Any] = {}
        self._start_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._start_pull: tuple[float, float] = (0.0, 0.0)
        self._start_r: tuple[float, ...] = ()
        self._pull = PullFilter()
        self._taring = False
        self._arrived_at: int | None = None
        self._strains: dict[str, float] = {}

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot``, ``planner`` and ``friction``."""
        super().bind(kwargs)
        self._friction = require(self.name, kwargs, "friction", FrictionLoop)

    def begin(self) -> None:
        """Read the ports; start the reference readings (a pull) or the slide (r_img)."""
        assert self._robot is not None
        self._values = self.read_inputs()
        self._pull = PullFilter()
        self._arrived_at = None
        self._taring = self._values["until"] is not SlideCondition.R_IMG_CHANGE
        if self._taring and self._robot.wrench is None:
            raise ConfigError(
                f"{self.name}.until",
                "a robot with a wrist wrench sensor, or until=r_img_change",
                self._values["until"].value,
            )
        biased = self._values["bias_x"] is not None and self._values["bias_y"] is not None
        if self._values["until"] is SlideCondition.PULL_ABOVE and not biased:
            raise ConfigError(
                f"{self.name}.bias_x",
                "the wrist's bias (bias_x and bias_y, from TareWrist) for until=pull_above",
                None,
            )
        if not self._taring:
            self._start()

    def _start(self) -> None:
        """Take the starting readings, then plan and send the slide."""
        assert self._robot is not None and self._friction is not None
        self._start_pull = self._pull.mean()
        self._start_r = tuple(self._friction.state(f).r_img for f in FINGERS)
        self._start_xyz = self._robot.arm.pose().position
        v = self._values
        self._strains = {}
        if v["anchor_strain"] is not None:
            self._strains["anchor_strain"] = v["anchor_strain"]
        ea, bx, by = v["axial_stiffness_n"], v["bias_x"], v["bias_y"]
        if ea is not None and bx is not None and by is not None and self._pull.full:
            pull = math.hypot(self._start_pull[0] - bx, self._start_pull[1] - by)
            self._strains["held_strain"] = pull / ea
        super().begin()

    def measured_strains(self) -> Mapping[str, float]:
        """The anchor's strain given and the held piece's read before the slide, if any."""
        return self._strains

    def _travel(self) -> float:
        assert self._robot is not None
        return math.dist(self._robot.arm.pose().position, self._start_xyz)

    def _sensed(self) -> tuple[float, str]:
        """The condition's current value and its words."""
        assert self._robot is not None and self._friction is not None
        until: SlideCondition = self._values["until"]
        if until is SlideCondition.R_IMG_CHANGE:
            change = max(
                abs(self._friction.state(f).r_img - r0)
                for f, r0 in zip(FINGERS, self._start_r, strict=True)
            )
            return change, f"r_img changed by {change:.3f}"
        fx, fy = self._pull.mean()
        if until is SlideCondition.PULL_ABOVE:
            level = math.hypot(fx - self._values["bias_x"], fy - self._values["bias_y"])
            return level, f"pull at {level:.2f} N"
        dx, dy = fx - self._start_pull[0], fy - self._start_pull[1]
        if until is SlideCondition.PULL_RISE:
            change = math.hypot(dx, dy)
            return change, f"pull changed by {change:.2f} N"
        sx, sy = self._start_pull
        norm = math.hypot(sx, sy)
        drop = -(dx * sx + dy * sy) / norm if norm > 0.0 else 0.0
        return drop, f"pull fell by {drop:.2f} N"

    def poll(self) -> Status:
        """Take the reference, then stop on the condition; fail on the grip point or travel."""
        assert self._robot is not None
        wrench = self._robot.wrench
        if wrench is not None and self._values["until"] is not SlideCondition.R_IMG_CHANGE:
            self._pull.add(wrench, self.name)
        if self._taring:
            if not self._pull.full:
                self.feedback_message = f"reading the wrist ({WRENCH_WINDOW} samples), still"
                return Status.RUNNING
            self._taring = False
            self._start()
            return Status.RUNNING
        value, words = self._sensed()
        travel = self._travel()
        limit = self._values["max_travel_m"]
        threshold = self._values["threshold"]
        guard = self._values["on_felt"] == "fail"
        if value >= threshold:
            self._stop_arm()
            self.write_output("travel_m", travel)
            felt = f"{words} (>= {threshold:g}) after {travel * 1000:.1f} mm"
            if guard:
                return self.fail(f"felt: {felt}, before the {self._values['grip_point']} point")
            self.feedback_message = felt
            return Status.SUCCESS
        if travel > limit:
            self._stop_arm()
            self.write_output("travel_m", travel)
            return self.fail(
                f"slid {travel * 1000:.1f} mm, past the {limit * 1000:.0f} mm limit, and "
                f"{words}, not {threshold:g}"
            )
        if self._arrived_at is None:
            status = super().poll()
            if status is not Status.SUCCESS:
                return status
            self._arrived_at = self._pull.count
        # The mean lags its window: judge the end only once it holds readings
        # taken after the arm stopped.
        if self._pull.full and self._pull.count - self._arrived_at < WRENCH_WINDOW:
            return Status.RUNNING
        self.write_output("travel_m", travel)
        reached = f"reached the {self._values['grip_point']} point after {travel * 1000:.1f} mm"
        if guard:
            self.feedback_message = f"{reached}; {words}, under {threshold:g}"
            return Status.SUCCESS
        return self.fail(f"{reached} and {words}, not {threshold:g}")

    def _stop_arm(self) -> None:
        assert self._robot is not None
        if self._sent and self._robot.arm.status().state is MotionState.RUNNING:
            self._robot.arm.cancel()
        self._sent = False
