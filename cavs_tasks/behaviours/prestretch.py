"""Stretch the held tube to a strain, or to the grip's limit, by feel: :class:`Prestretch`.

Hook B reaches pin B only if the whole tube is stretched: the final route is
longer than the tube (the scene's comment gives the figures). The piece laid
on the cylinder while wrapping keeps the strain it was laid at, because the
cylinder's capstan friction holds it (Euler-Eytelwein), so whatever strain
the wrap lays it at, the short piece held at the hook must make up the rest.
With the anchor laid below the strain the whole tube needs, the hook needs a
pull above the uniform tension, and on a weak grip more than it can hold.

This leaf, run in SC before the wrap, steps the tool along the tube (its
x axis, away from pin A) and reads the wrist after each step, standing
still. The straight piece from pin A to the fingers is an elastic string of
material ``s`` on a span ``D`` (pin A to the fingers): its pull is
``P = EA (D - s) / s`` and its stiffness ``k = dP/dD = EA / s``, so from the
readings alone

    EA = k D - P,   strain = P / EA,

with ``k`` the least-squares slope of the pull against the travel. The leaf
stops at the first of:

- the target strain (the whole tube's need, with a margin);
- the grip slipping: over the last two steps the pull rose by less than
  :data:`STALL_FRACTION` of what ``k`` predicts. The tube then runs through
  the fingers at their capacity, so the piece is at the grip's limit, the
  most any later step can use;
- ``max_pull``, or ``max_travel``.

It fails, with the reason, when the pull does not rise over the first
:data:`FIRST_STEPS` steps: the tube is slack or not held, or the grip slips at once, holding no
more than it did before the leaf began (an LC grip, not SC).

Only the wrist wrench, the arm pose and the plan's geometry of pin A are
read.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    inputs,
    number_check,
    ports,
    require,
    tool_axis_in_plane,
    wrist_of,
)
from cavs_tasks.behaviours.motions import MotionPlanner, send_to_pose
from cavs_tasks.behaviours.slide_until import PullFilter
from cavs_tasks.drivers.base import MotionState, Pose, Robot, WristWrench
from cavs_tasks.errors import DriverError

__all__ = [
    "FIRST_STEPS",
    "MAX_SLOPE_ERROR",
    "MIN_RISE_N",
    "ONSET_FRACTION",
    "PRESTRETCH_WINDOW",
    "STALL_FRACTION",
    "TARGET_STEPS",
    "Prestretch",
    "SpanPlanner",
    "pull_slope",
    "slope_error",
]

PRESTRETCH_WINDOW = 20
"""Wrist readings averaged at each stand-still, samples (one a tree tick, 2 s
at 10 Hz). The simulated sensor's 0.1 N noise gives a mean of 0.022 N sd and
a change over two steps of 0.032 N sd: the softest tube of the default band
(EA 14 N held 0.3 m from pin A, 47 N/m) rises 0.19 N over two 2 mm steps."""

STALL_FRACTION = 0.3
"""Below this fraction of the predicted rise over the last two steps, the
grip is slipping. A slipping grip holds the pull at its capacity (a rise of
0 +- noise); one that holds rises by k times the travel. 0.3 of the softest
tube's 0.19 N is 4 sd above a plateau's noise, so a holding grip is taken
for a slip about once in 10^5 checks; a slip missed once is caught at the
next step, and costs only the 2 mm of tube that ran through the fingers."""

ONSET_FRACTION = 0.5
"""A step whose rise is below this fraction of the predicted may be a slip's
onset: the strain it reads is not trusted until the next step has been read.
Half way between a plateau (0) and a holding grip (1)."""

MAX_SLOPE_ERROR = 0.03
"""The target strain is taken only once the slope's standard error is below
this fraction of it: the strain's error (EA = k D - P) is about as large, 0.3
% of strain at 10 %, which places hook B within 0.5 mm. The softest tube of
the band gets there after about 8 steps, a stiff one after 5 or 6. A strain
read from too few readings sent one draw's slide to the hook 30 mm on."""

TARGET_STEPS = 4
"""Steps before the target strain may end the stretch: over 8 mm the slope of
five readings has 7 % sd on the softest tube, and the strain's error is about
as large (EA = k D - P), 0.7 % of strain at 10 %."""

FIRST_STEPS = 3
"""Steps after which a pull that has not risen fails the leaf: 6 mm, on which
the softest tube of the default band rises 0.28 N."""

MIN_RISE_N = 0.1
"""A rise over the first steps below this means the pull does not grow with
the stretch: 3 sd of the change of two readings above none, and 5.6 sd below
the softest tube's 0.28 N, N."""


@runtime_checkable
class SpanPlanner(MotionPlanner, Protocol):
    """A planner that knows the straight tube's span from its anchor (pin A)."""

    def straight_span(self, pose: Pose) -> float:
        """Length of the straight tube from pin A to the fingers at ``pose``, m."""
        ...


def slope_error(points: list[tuple[float, float]]) -> float:
    """Standard error of :func:`pull_slope` over ``points`` from its residuals, N/m (inf if < 3)."""
    n = len(points)
    if n < 3:
        return math.inf
    k = pull_slope(points)
    mx = sum(p[0] for p in points) / n
    my = sum(p[1] for p in points) / n
    sxx = sum((p[0] - mx) ** 2 for p in points)
    if sxx <= 0.0:
        return math.inf
    residuals = sum((p[1] - my - k * (p[0] - mx)) ** 2 for p in points)
    return math.sqrt(residuals / (n - 2) / sxx)


def pull_slope(points: list[tuple[float, float]]) -> float:
    """Least-squares slope of pull against travel over ``points`` (travel m, pull N), N/m."""
    n = len(points)
    mx = sum(p[0] for p in points) / n
    my = sum(p[1] for p in points) / n
    sxx = sum((p[0] - mx) ** 2 for p in points)
    if sxx <= 0.0:
        return 0.0
    return sum((p[0] - mx) * (p[1] - my) for p in points) / sxx


class Prestretch(CavsBehaviour):
    """Stretch the held tube along its axis until a strain, the grip's limit, or a bound (SC).

    SUCCESS with the strain, pull and EA it measured on the output ports (the
    wrap keeps that strain when given it); FAILURE with the reason when the
    pull does not grow with the stretch.

    Args:
        bias_x: The wrist's x bias, N (from
            :class:`~cavs_tasks.behaviours.pull.TareWrist`).
        bias_y: The wrist's y bias, N.
        target_strain: The strain to stop at, fraction.
        max_pull: The largest pull to stretch to, N.
        step: The length of one step, m.
        max_travel: The farthest the tool moves, m.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``robot`` (with ``wrench``), ``planner`` (a :class:`SpanPlanner`).
    """

    PORTS = inputs(
        bias_x=(
            PortInformation(float, description="the wrist's x bias, N (TareWrist)"),
            number_check(-50, 50, unit="N"),
        ),
        bias_y=(
            PortInformation(float, description="the wrist's y bias, N (TareWrist)"),
            number_check(-50, 50, unit="N"),
        ),
        # 10 %: the whole tube's need on the packaged plate is 9.0 % at the nominal
        # pin B and hook tolerance (2 mm), 9.5 % at the default band's worst (pin B
        # 1 mm out, 1.5 mm tolerance); rounded up for the estimate's error.
        target_strain=(
            PortInformation(
                float, required=False, default_value=0.10, description="strain to stop at"
            ),
            number_check(0.0, 0.3, lo_open=True, unit="(fraction)"),
        ),
        # 3 N: below the 4 N that pulls hook A off its pin (the simulated hooks'
        # holding force; the paper gives none), above the band's stiffest tube at
        # 10 % (26 N x 0.10 = 2.6 N).
        max_pull=(
            PortInformation(
                float, required=False, default_value=3.0, description="largest pull, N"
            ),
            number_check(0.0, 20.0, lo_open=True, unit="N"),
        ),
        step=(
            PortInformation(float, required=False, default_value=0.002, description="one step, m"),
            number_check(0.0, 0.01, lo_open=True, unit="m"),
        ),
        # 25 mm: from the softest LC slide's strain (2.5 %) to 10 % on the 0.3 m
        # held before the wrap is 22 mm; the wrap grip point leaves 20 mm of tail,
        # of which a slip detected two steps late uses 4 mm.
        max_travel=(
            PortInformation(
                float, required=False, default_value=0.025, description="farthest travel, m"
            ),
            number_check(0.0, 0.05, lo_open=True, unit="m"),
        ),
    )
    OUTPUT_PORTS = ports(
        strain=PortInformation(float, description="the held piece's strain at the end, fraction"),
        pull_n=PortInformation(float, description="the tared pull at the end, N"),
        axial_stiffness_n=PortInformation(float, description="EA = k D - P, N"),
    )

    def __init__(
        self,
        bias_x: float | None = None,
        bias_y: float | None = None,
        target_strain: float | None = None,
        max_pull: float | None = None,
        step: float | None = None,
        max_travel: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(
            name,
            behaviour_class_name,
            bias_x=bias_x,
            bias_y=bias_y,
            target_strain=target_strain,
            max_pull=max_pull,
            step=step,
            max_travel=max_travel,
        )
        self._robot: Robot | None = None
        self._planner: SpanPlanner | None = None
        self._values: dict[str, Any] = {}
        self._start: Pose | None = None
        self._u = (1.0, 0.0)
        self._filter = PullFilter(PRESTRETCH_WINDOW)
        self._points: list[tuple[float, float]] = []
        self._commanded = 0.0
        self._moving = False

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot`` and ``planner``."""
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._planner = require(self.name, kwargs, "planner", SpanPlanner)

    def _wrench(self) -> WristWrench:
        assert self._robot is not None
        return wrist_of(self.name, self._robot)

    def begin(self) -> None:
        """Read the ports; take the first reading where the tool stands."""
        assert self._robot is not None
        self._values = self.read_inputs()
        self._wrench()
        self._start = self._robot.arm.pose()
        self._u = tool_axis_in_plane(self._start.orientation, "x")
        self._filter = PullFilter(PRESTRETCH_WINDOW)
        self._points = []
        self._commanded = 0.0
        self._moving = False

    def _pull(self) -> float:
        """The tared mean pull toward pin A (against the tool's x axis), N."""
        bx, by = float(self._values["bias_x"]), float(self._values["bias_y"])
        fx, fy = self._filter.mean()
        return -((fx - bx) * self._u[0] + (fy - by) * self._u[1])

    def _travel(self) -> float:
        """How far the tool has moved along its x axis from the start, m (measured)."""
        assert self._robot is not None and self._start is not None
        p, q = self._robot.arm.pose().position, self._start.position
        return (p[0] - q[0]) * self._u[0] + (p[1] - q[1]) * self._u[1]

    def poll(self) -> Status:
        """Step, stand, read; stop at the strain, a slip or a bound."""
        assert self._robot is not None
        if self._moving:
            status = self._robot.arm.status()
            if status.state is MotionState.RUNNING:
                return Status.RUNNING
            self._moving = False
            if status.state is not MotionState.SUCCEEDED:
                raise DriverError(
                    "arm.motion", "a completed stretching step", status.reason or status.state.value
                )
            self._filter = PullFilter(PRESTRETCH_WINDOW)
        self._filter.add(self._wrench(), self.name)
        if not self._filter.full:
            self.feedback_message = f"reading the wrist at {self._commanded * 1000:.0f} mm"
            return Status.RUNNING
        self._points.append((self._travel(), self._pull()))
        return self._judge()

    def _judge(self) -> Status:
        v, pts = self._values, self._points
        (x, pull) = pts[-1]
        if len(pts) == FIRST_STEPS + 1 and pull - pts[0][1] < MIN_RISE_N:
            return self.fail(
                f"the pull rose {pull - pts[0][1]:.2f} N over the first "
                f"{(x - pts[0][0]) * 1000:.1f} mm (from {pts[0][1]:.2f} N): the tube is slack, "
                "not held, or slipping at once through a grip no stronger than before"
            )
        if len(pts) >= 4:
            k = pull_slope(pts[:-2])
            rise = pull - pts[-3][1]
            if rise < STALL_FRACTION * k * (x - pts[-3][0]):
                return self._done("the grip slipped", k)
        # The newest reading may be the first on a slip's plateau: k comes from the
        # readings before it, and a last step that rose under ONSET_FRACTION of
        # what k predicts is not taken for the target (the next step tells).
        k = pull_slope(pts[:-1]) if len(pts) > 2 else pull_slope(pts)
        onset = len(pts) > 2 and pull - pts[-2][1] < ONSET_FRACTION * k * (x - pts[-2][0])
        settled = len(pts) > TARGET_STEPS and slope_error(pts[:-1]) <= MAX_SLOPE_ERROR * k
        if settled and not onset and self._strain(k) >= v["target_strain"]:
            return self._done("the strain reached", k)
        if pull >= v["max_pull"]:
            return self._done("the largest pull reached", k)
        if self._commanded + v["step"] > v["max_travel"] + 1e-9:
            return self._done("the largest travel reached", k)
        self._step()
        return Status.RUNNING

    def _ea(self, k: float) -> float:
        """EA = k D - P from slope ``k``, the span D where the tool stands and the last pull, N."""
        assert self._planner is not None and self._robot is not None
        return k * self._planner.straight_span(self._robot.arm.pose()) - self._points[-1][1]

    def _strain(self, k: float) -> float:
        """The held piece's strain from slope ``k`` and the last reading (NaN if EA <= 0)."""
        ea = self._ea(k)
        return self._points[-1][1] / ea if ea > 0.0 else math.nan

    def _step(self) -> None:
        assert self._robot is not None and self._planner is not None and self._start is not None
        self._commanded += self._values["step"]
        x, y, z = self._start.position
        d = self._commanded
        goal = Pose((x + d * self._u[0], y + d * self._u[1], z), self._start.orientation)
        send_to_pose(self._robot, self._planner, goal)
        self._moving = True
        self.feedback_message = f"stretching: {d * 1000:.0f} mm, pull {self._points[-1][1]:.2f} N"

    def _done(self, why: str, k: float) -> Status:
        x, pull = self._points[-1]
        ea = self._ea(k)
        if not (k > 0.0 and ea > 0.0):
            return self.fail(
                f"{why} at {pull:.2f} N, but the pull fell with the stretch "
                f"({k:.0f} N/m): no strain can be measured"
            )
        strain = pull / ea
        self.write_output("strain", strain)
        self.write_output("pull_n", pull)
        self.write_output("axial_stiffness_n", ea)
        self.feedback_message = (
            f"{why}: strain {strain * 100:.2f} % at {pull:.2f} N after {x * 1000:.1f} mm "
            f"(k {k:.0f} N/m, EA {ea:.1f} N)"
        )
        return Status.SUCCESS

    def end(self, new_status: Status) -> None:
        """Cancel the arm if pre-empted while it moves."""
        if new_status is Status.INVALID and self._moving and self._robot is not None:
            self._moving = False
            self._robot.arm.cancel()
