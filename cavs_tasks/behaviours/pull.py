"""The wrist's zero and the SC grip's pull reaction: :class:`TareWrist`, :class:`PullReaction`.

A wrist force/torque sensor reads the tube's pull plus a bias of its own (up
to 0.5 N an axis on the simulated one). :class:`TareWrist` measures that
bias with nothing held, as a UR's ``zero_ftsensor()`` does, and writes it to
its output ports; :class:`PullReaction` reads the pull less that bias.

:class:`PullReaction` is a guard for SC holds (run it beside the motion in a
:class:`~cavs_tasks.behaviours.guard.Guarded`). eq. (1) makes the grip's
capacity proportional to the pressing force, and Fig. 3's SC branch rises
steeply past r_img 1.00, so pressing a little harder raises the capacity a
lot: 1.06 holds 1.31 times what 1.00 holds. As the pull nears ``near`` times
the capacity the tree assumes at the present squeeze, the leaf raises the
SC target by ``step``, up to ``max_r_img``, below the overload warning.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from typing import Any

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    count_check,
    inputs,
    number_check,
    ports,
    require,
    wrist_of,
)
from cavs_tasks.behaviours.slide_until import WRENCH_WINDOW, PullFilter
from cavs_tasks.drivers.base import FINGERS, FrictionLoop, Robot
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.mechanics import DEFAULT_FORCE_CURVE, DEFAULT_FRICTION, friction_capacity
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode

__all__ = ["NOMINAL_SC_CAPACITY_N", "REACTION_WINDOW", "PullReaction", "TareWrist"]

REACTION_WINDOW = 4
"""Wrist readings averaged by the reaction, samples (one a tree tick): 0.05 N sd
an axis on the simulated sensor, a lag of 0.2 s."""

#: The nominal SC/LC ratio (Sec. III: "over twice"; the default band's centre, 3).
_NOMINAL_RATIO = 3.0
#: The nominal friction: Fig. 4's assumed LC slopes, SC three times LC.
_NOMINAL_FRICTION = dataclasses.replace(
    DEFAULT_FRICTION,
    mu_sc_lateral=DEFAULT_FRICTION.mu_lc_lateral * _NOMINAL_RATIO,
    mu_sc_longitudinal=DEFAULT_FRICTION.mu_lc_longitudinal * _NOMINAL_RATIO,
)


@functools.lru_cache(maxsize=64)
def _force_at(r_img: float) -> float:
    """Fig. 3's nominal pressing force at ``r_img`` (through eq. (11) with Table I), N."""
    return float(DEFAULT_FORCE_CURVE.force_n(_nominal_geometry().deformation(r_img)))


@functools.lru_cache(maxsize=1)
def _nominal_geometry() -> CavsGeometry:
    """The nominal camera model (building one tabulates eq. (11): built once)."""
    return CavsGeometry()


NOMINAL_SC_CAPACITY_N = 2 * float(
    friction_capacity(
        _nominal_geometry().deformation(DEFAULT_THRESHOLDS.sc_target),
        math.pi / 2,
        _NOMINAL_FRICTION,
    )
)
"""Two fingers' eq. (1) capacity at r_img 1.00 against a pull in the plate's
plane (across the CAVS, lateral), with the nominal friction (Fig. 4's assumed
LC slopes, SC three times LC), N: 2.15 N."""


class TareWrist(CavsBehaviour):
    """Read the wrist with nothing held and write its bias (``bias_x``, ``bias_y``, N).

    Run it standing still before the grasp. SUCCESS once ``samples`` new
    readings have been averaged.

    Setup kwargs: ``robot`` (with ``wrench``).
    """

    PORTS = inputs(
        samples=(
            PortInformation(
                int,
                required=False,
                default_value=WRENCH_WINDOW,
                description="wrist readings averaged",
            ),
            count_check(1, 1000),
        ),
    )
    OUTPUT_PORTS = ports(
        bias_x=PortInformation(float, description="the wrist's x force with nothing held, N"),
        bias_y=PortInformation(float, description="the wrist's y force with nothing held, N"),
    )

    def __init__(
        self, samples: int | None = None, name: str = "", behaviour_class_name: str | None = None
    ) -> None:
        super().__init__(name, behaviour_class_name, samples=samples)
        self._robot: Robot | None = None
        self._filter = PullFilter(WRENCH_WINDOW)

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot``."""
        self._robot = require(self.name, kwargs, "robot", Robot)

    def begin(self) -> None:
        """Start a fresh average."""
        self._filter = PullFilter(int(self.read_inputs()["samples"]))

    def poll(self) -> Status:
        """Average new readings; SUCCESS with the bias."""
        assert self._robot is not None
        self._filter.add(wrist_of(self.name, self._robot), self.name)
        if not self._filter.full:
            return Status.RUNNING
        bx, by = self._filter.mean()
        self.write_output("bias_x", bx)
        self.write_output("bias_y", by)
        self.feedback_message = f"wrist bias ({bx:+.2f}, {by:+.2f}) N"
        return Status.SUCCESS


class PullReaction(CavsBehaviour):
    """Squeeze an SC hold harder as the pull nears the grip's assumed capacity (a guard; RUNNING).

    Args:
        bias_x: The wrist's x bias, N (from :class:`TareWrist`).
        bias_y: The wrist's y bias, N.
        capacity: Two fingers' capacity at the SC target the tree assumes, N.
        near: React when the pull exceeds this fraction of the capacity at
            the present squeeze.
        step: How much to raise the SC target at a time, r_img fraction.
        max_r_img: The highest SC target it asks for.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``robot`` (with ``wrench``), ``friction``.
    """

    PORTS = inputs(
        bias_x=(
            PortInformation(
                float,
                required=False,
                default_value=0.0,
                description="the wrist's x bias, N (TareWrist)",
            ),
            number_check(-50, 50),
        ),
        bias_y=(
            PortInformation(
                float,
                required=False,
                default_value=0.0,
                description="the wrist's y bias, N (TareWrist)",
            ),
            number_check(-50, 50),
        ),
        capacity=(
            PortInformation(
                float,
                required=False,
                default_value=NOMINAL_SC_CAPACITY_N,
                description="two fingers' SC capacity at r_img 1.00 the tree assumes, N",
            ),
            number_check(0.0, 100.0, lo_open=True, unit="N"),
        ),
        # 0.5: the paper bounds mu_SC / mu_LC only from below ("over twice",
        # Sec. III) and the nominal assumes three times; a grip at twice with
        # LC friction 30 % low holds 0.47 of the nominal capacity, so the
        # reaction starts at half of it.
        near=(
            PortInformation(
                float,
                required=False,
                default_value=0.5,
                description="react above this fraction of the capacity at the present squeeze",
            ),
            number_check(0.0, 1.0, lo_open=True),
        ),
        step=(
            PortInformation(
                float,
                required=False,
                default_value=0.02,
                description="how much to raise the SC target at a time, r_img fraction",
            ),
            number_check(0.0, 0.1, lo_open=True),
        ),
        # 1.06: on a CAVS whose SC reference reads 3 % low (true r_img 1.092)
        # Fig. 3 gives 1.78 N, 1.96 N on a CAVS 10 % stiffer: under the 2.0 N
        # overload; and below the loop's overload warning, 1.074.
        max_r_img=(
            PortInformation(
                float,
                required=False,
                default_value=1.06,
                description="the highest SC target asked for, r_img fraction",
            ),
            number_check(1.0, 1.07),
        ),
    )
    OUTPUT_PORTS = ports(
        r_img_target=PortInformation(float, description="the SC target it squeezed to, fraction")
    )

    def __init__(
        self,
        bias_x: float | None = None,
        bias_y: float | None = None,
        capacity: float | None = None,
        near: float | None = None,
        step: float | None = None,
        max_r_img: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(
            name,
            behaviour_class_name,
            bias_x=bias_x,
            bias_y=bias_y,
            capacity=capacity,
            near=near,
            step=step,
            max_r_img=max_r_img,
        )
        self._robot: Robot | None = None
        self._friction: FrictionLoop | None = None
        self._values: dict[str, Any] = {}
        self._filter = PullFilter(REACTION_WINDOW)
        self._r = DEFAULT_THRESHOLDS.sc_target

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot`` and ``friction``."""
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._friction = require(self.name, kwargs, "friction", FrictionLoop)

    def begin(self) -> None:
        """Start at the SC target."""
        assert self._robot is not None
        self._values = self.read_inputs()
        wrist_of(self.name, self._robot)
        self._filter = PullFilter(REACTION_WINDOW)
        self._r = DEFAULT_THRESHOLDS.sc_target

    def capacity_at(self, r_img: float) -> float:
        """The capacity the tree assumes at ``r_img``: eq. (1) scales with Fig. 3's force, N."""
        return float(
            self._values["capacity"] * _force_at(r_img) / _force_at(DEFAULT_THRESHOLDS.sc_target)
        )

    def poll(self) -> Status:
        """Read the pull; squeeze one step when it nears the capacity. Always RUNNING."""
        assert self._robot is not None and self._friction is not None
        self._filter.add(wrist_of(self.name, self._robot), self.name)
        if not self._filter.full:
            return Status.RUNNING
        v = self._values
        fx, fy = self._filter.mean()
        pull = math.hypot(fx - v["bias_x"], fy - v["bias_y"])
        limit = v["near"] * self.capacity_at(self._r)
        if pull > limit and self._r < v["max_r_img"]:
            self._r = min(self._r + v["step"], v["max_r_img"])
            self._friction.set_target(FrictionMode.SC, FINGERS, r_target=self._r)
            self.write_output("r_img_target", self._r)
            self.feedback_message = (
                f"pull {pull:.2f} N > {limit:.2f} N: squeezing to r_img {self._r:.2f}"
            )
        return Status.RUNNING
