"""An online estimate of the held tube's axial stiffness: :class:`EstimateAxialStiffness`.

Hold in SC, read the wrist, move the arm a known distance along the tube,
read the wrist again, and move back. The held piece of tube (from its anchor,
hook A or where it leaves the cylinder, to the fingers) is an elastic string
of stiffness k = EA / L, so the pull changes by k times the stretch
(quasi-static, below the grip's capacity):

    k = |F_after - F_before| / stretch,   EA = k L.

Both readings are means of :data:`ESTIMATE_WINDOW` wrist samples taken
standing still, so the sensor's bias cancels and its noise averages down.
The stretch is the arm's measured displacement, not the commanded one.
The result goes to the output ports ``stiffness_n_per_m`` and, when the
piece's unstretched length is given, ``axial_stiffness_n``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    PortCheck,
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
from cavs_tasks.errors import ConfigError

__all__ = ["ESTIMATE_WINDOW", "MIN_PULL_CHANGE_N", "EstimateAxialStiffness"]

ESTIMATE_WINDOW = 60
"""Wrist samples averaged for each reading, 2 s at 30 Hz. Not in the paper:
with the simulated sensor's 0.1 N noise the difference of two such means has
0.018 N sd per axis: 3.4 % of the 0.53 N that the default 8 mm stretch adds
to the default tube held 0.3 m from pin A (EA 20 N), 7 % at 4 mm."""

MIN_PULL_CHANGE_N = 0.15
"""A smaller change of the pull means the tube is slack or not held: eight
standard deviations of the difference of two readings (0.018 N), N."""

_DIRECTIONS = {"+x": 1.0, "-x": -1.0}


def _direction(value: object) -> float:
    if isinstance(value, str) and value.strip() in _DIRECTIONS:
        return _DIRECTIONS[value.strip()]
    raise ValueError(value)


class EstimateAxialStiffness(CavsBehaviour):
    """Stretch the held tube by a known amount in SC, read the pull, and put it back.

    SUCCESS with the estimate on the output ports; FAILURE with a reason if
    the pull barely changes (a slack or lost tube), if a motion fails, or on
    a robot without a wrist sensor.

    Args:
        stretch_m: How far to move along the tube, m (8 mm by default: see
            :data:`ESTIMATE_WINDOW`).
        direction: "+x" or "-x" of the tool: the planner holds the tool's x
            axis along the tube toward hook B, so "+x" stretches the piece
            anchored behind the fingers.
        piece_length_m: Unstretched length of that piece, m (the plan's),
            for ``axial_stiffness_n``; optional.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``robot`` (with ``wrench``), ``planner``.
    """

    PORTS = inputs(
        # Up to 10 mm: 0.67 N more on the default tube held 0.3 m from pin A (EA / L =
        # 67 N/m), 1.3 N on a 0.15 m piece, both within an SC grip (2.8 N) and hook A (4 N).
        stretch_m=(
            PortInformation(float, required=False, default_value=0.008, description="stretch, m"),
            number_check(0.0, 0.01, lo_open=True, unit="m"),
        ),
        direction=(
            PortInformation(
                str, required=False, default_value="+x", description="+x or -x of the tool"
            ),
            PortCheck('"+x" or "-x"', _direction),
        ),
        piece_length_m=(
            PortInformation(
                float, required=False, description="unstretched length of the held piece, m"
            ),
            number_check(0.0, 1.0, lo_open=True, unit="m"),
        ),
    )
    OUTPUT_PORTS = ports(
        stiffness_n_per_m=PortInformation(float, description="k = dF / stretch, N/m"),
        axial_stiffness_n=PortInformation(float, description="EA = k L, N"),
    )

    def __init__(
        self,
        stretch_m: float | None = None,
        direction: str | None = None,
        piece_length_m: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(
            name,
            behaviour_class_name,
            stretch_m=stretch_m,
            direction=direction,
            piece_length_m=piece_length_m,
        )
        self._robot: Robot | None = None
        self._planner: MotionPlanner | None = None
        self._values: dict[str, Any] = {}
        self._phase = ""
        self._filter = PullFilter(ESTIMATE_WINDOW)
        self._before: tuple[float, float] = (0.0, 0.0)
        self._start: Pose | None = None
        self._stretched = 0.0
        self._moving = False

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot`` and ``planner``."""
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._planner = require(self.name, kwargs, "planner", MotionPlanner)

    def _wrench(self) -> WristWrench:
        assert self._robot is not None
        return wrist_of(self.name, self._robot)

    def begin(self) -> None:
        """Read the ports; start the first reading, standing still."""
        assert self._robot is not None
        self._values = self.read_inputs()
        self._wrench()
        self._phase = "before"
        self._filter = PullFilter(ESTIMATE_WINDOW)
        self._start = self._robot.arm.pose()
        self._moving = False

    def _move(self, target: Pose) -> None:
        assert self._robot is not None and self._planner is not None
        send_to_pose(self._robot, self._planner, target)
        self._moving = True

    def _arrived(self) -> bool:
        """True when the motion is done, False while it runs; fails on a failed motion."""
        assert self._robot is not None
        status = self._robot.arm.status()
        if status.state is MotionState.RUNNING:
            return False
        self._moving = False
        if status.state is not MotionState.SUCCEEDED:
            reason = status.reason or status.state.value
            raise ConfigError(f"{self.name}.motion", "a completed motion", reason)
        return True

    def poll(self) -> Status:
        """Read, stretch, read, put back."""
        assert self._robot is not None and self._start is not None
        arm = self._robot.arm
        if self._phase in ("before", "after"):
            self._filter.add(self._wrench(), self.name)
            if not self._filter.full:
                return Status.RUNNING
            if self._phase == "before":
                self._before = self._filter.mean()
                ux, uy = tool_axis_in_plane(self._start.orientation, "x")
                step = self._values["direction"] * self._values["stretch_m"]
                x, y, z = self._start.position
                self._move(Pose((x + step * ux, y + step * uy, z), self._start.orientation))
                self._phase = "out"
                return Status.RUNNING
            return self._estimate()
        if self._phase == "out":
            if not self._arrived():
                return Status.RUNNING
            self._stretched = math.dist(arm.pose().position, self._start.position)
            self._filter = PullFilter(ESTIMATE_WINDOW)
            self._phase = "after"
            return Status.RUNNING
        if not self._arrived():
            return Status.RUNNING
        return Status.SUCCESS

    def _estimate(self) -> Status:
        assert self._start is not None
        fx, fy = self._filter.mean()
        change = math.hypot(fx - self._before[0], fy - self._before[1])
        if change < MIN_PULL_CHANGE_N or self._stretched <= 0.0:
            return self.fail(
                f"the pull changed by {change:.2f} N over {self._stretched * 1000:.1f} mm "
                f"(under {MIN_PULL_CHANGE_N:g} N): the tube is slack or not held"
            )
        k = change / self._stretched
        self.write_output("stiffness_n_per_m", k)
        words = f"k = {k:.0f} N/m ({change:.2f} N over {self._stretched * 1000:.1f} mm)"
        length = self._values["piece_length_m"]
        if length is not None:
            self.write_output("axial_stiffness_n", k * length)
            words += f", EA = {k * length:.1f} N"
        self.feedback_message = words
        self._move(self._start)
        self._phase = "back"
        return Status.RUNNING

    def end(self, new_status: Status) -> None:
        """Cancel the arm if pre-empted while it moves."""
        if new_status is Status.INVALID and self._moving and self._robot is not None:
            self._moving = False
            self._robot.arm.cancel()
