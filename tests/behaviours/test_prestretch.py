"""Prestretch: step along the tube, read the wrist, stop at the strain, a slip or a bound.

The fakes model no tube: each test plays an elastic string from pin A to the
fingers by setting the fake wrist's reading from where the fake arm is.
"""

from __future__ import annotations

import pytest
from py_trees.common import Status

from cavs_tasks.behaviours import Prestretch
from cavs_tasks.behaviours.base import tool_axis_in_plane
from cavs_tasks.behaviours.prestretch import pull_slope, slope_error
from cavs_tasks.errors import ConfigError
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import FakePlanner, FakeWrench, make_robot
from cavs_tasks.testing.rig import FakeRobot

DT = 1 / 30
BIAS = (0.3, -0.2)


class String:
    """The straight tube from pin A to the fingers: EA (D - s) / s, up to the grip's capacity.

    Args:
        ea: Axial stiffness, N.
        strain: The strain at the start, fraction.
        capacity: The grip's capacity, N: past it the tube slips and the pull stays there.
        slack: A tube that is not held: the pull stays at zero.
    """

    def __init__(
        self, planner: Planner, robot: FakeRobot, ea: float, strain: float, capacity: float = 99.0
    ) -> None:
        self.planner, self.robot, self.ea, self.capacity = planner, robot, ea, capacity
        self.s = planner.straight_span(robot.arm.pose()) / (1.0 + strain)
        self.u = tool_axis_in_plane(robot.arm.pose().orientation, "x")

    def error(self) -> float:
        """A reading's error, N: none here (see :class:`Jittery`)."""
        return 0.0

    def pull(self) -> float:
        d = self.planner.straight_span(self.robot.arm.pose())
        return min(self.ea * (d - self.s) / self.s, self.capacity)

    def read(self) -> None:
        """The wrist reads the pull toward pin A (against the tool's x axis), plus the bias."""
        p = self.pull() + self.error()
        assert self.robot.wrench is not None
        self.robot.wrench.set((BIAS[0] - p * self.u[0], BIAS[1] - p * self.u[1], 0.0))


class Jittery(String):
    """A string whose readings are 0.04 N high and low on alternate 2 mm steps."""

    def error(self) -> float:
        step = round((self.planner.straight_span(self.robot.arm.pose()) - self.s) / 0.002)
        return 0.04 if step % 2 == 0 else -0.04


def _rig(planner: Planner) -> FakeRobot:
    start = planner.nominal_start("wrap_around_cylinder")
    return make_robot(start=start, wrench=FakeWrench(), arm_moves=True)


def _run(leaf: Prestretch, robot: FakeRobot, world: String | None) -> Status:
    for _ in range(20000):
        if world is not None:
            world.read()
        robot.clock.advance(DT)
        leaf.tick_once()
        if leaf.status is not Status.RUNNING:
            return leaf.status
    return leaf.status


def test_stretches_to_the_target_strain_and_measures_ea(planner: Planner) -> None:
    robot = _rig(planner)
    world = String(planner, robot, ea=20.0, strain=0.047)
    leaf = Prestretch(bias_x=BIAS[0], bias_y=BIAS[1], target_strain=0.10)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _run(leaf, robot, world) is Status.SUCCESS, leaf.feedback_message
    assert leaf.feedback_message.startswith("the strain reached")
    assert leaf.outputs["axial_stiffness_n"] == pytest.approx(20.0, rel=0.01)
    # It stops at the first reading at or past 10 %: within one 2 mm step of it.
    true = planner.straight_span(robot.arm.pose()) / world.s - 1.0
    assert leaf.outputs["strain"] == pytest.approx(true, abs=1e-3)
    assert 0.10 <= true < 0.10 + 0.002 / world.s
    # The reading's mean may hold one sample from before the last step (0.04 N lower).
    assert leaf.outputs["pull_n"] == pytest.approx(world.pull(), abs=0.005)


def test_a_grip_that_slips_ends_the_stretch_at_its_capacity(planner: Planner) -> None:
    robot = _rig(planner)
    world = String(planner, robot, ea=20.0, strain=0.047, capacity=1.5)
    leaf = Prestretch(bias_x=BIAS[0], bias_y=BIAS[1], target_strain=0.10)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _run(leaf, robot, world) is Status.SUCCESS, leaf.feedback_message
    assert leaf.feedback_message.startswith("the grip slipped")
    assert leaf.outputs["pull_n"] == pytest.approx(1.5, abs=1e-6)
    # Slipping starts where EA (D - s) / s = 1.5 N; it is seen within two steps.
    onset = world.s * (1.0 + 1.5 / 20.0)
    travelled = planner.straight_span(robot.arm.pose()) - onset
    assert 0.0 < travelled <= 0.0041
    # EA comes from the steps before the slip, so the strain is the grip's limit.
    assert leaf.outputs["axial_stiffness_n"] == pytest.approx(20.0, rel=0.02)
    assert leaf.outputs["strain"] == pytest.approx(1.5 / 20.0, rel=0.03)


def test_a_pull_that_never_rises_fails_with_the_reason(planner: Planner) -> None:
    robot = _rig(planner)
    world = String(planner, robot, ea=20.0, strain=0.047, capacity=0.9)  # an LC grip at 0.9 N
    leaf = Prestretch(bias_x=BIAS[0], bias_y=BIAS[1])
    leaf.setup(**robot.setup_kwargs(planner))
    assert _run(leaf, robot, world) is Status.FAILURE
    assert "the pull rose 0.00 N over the first 6.0 mm (from 0.90 N)" in leaf.feedback_message
    assert "slipping at once" in leaf.feedback_message
    assert "strain" not in leaf.outputs


def test_the_largest_pull_ends_the_stretch(planner: Planner) -> None:
    robot = _rig(planner)
    world = String(planner, robot, ea=20.0, strain=0.047)
    leaf = Prestretch(bias_x=BIAS[0], bias_y=BIAS[1], target_strain=0.2, max_pull=1.5)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _run(leaf, robot, world) is Status.SUCCESS
    assert leaf.feedback_message.startswith("the largest pull reached")
    assert 1.5 <= leaf.outputs["pull_n"] < 1.5 + 20.0 * 0.002 / world.s


def test_the_largest_travel_ends_the_stretch(planner: Planner) -> None:
    robot = _rig(planner)
    world = String(planner, robot, ea=20.0, strain=0.047)
    start = robot.arm.pose().position
    leaf = Prestretch(bias_x=BIAS[0], bias_y=BIAS[1], target_strain=0.2, max_travel=0.008)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _run(leaf, robot, world) is Status.SUCCESS
    assert leaf.feedback_message.startswith("the largest travel reached")
    moved = sum((a - b) ** 2 for a, b in zip(robot.arm.pose().position, start, strict=True)) ** 0.5
    assert moved == pytest.approx(0.008, abs=1e-6)


def test_the_bias_is_required_and_a_planner_without_spans_refused(planner: Planner) -> None:
    robot = _rig(planner)
    with pytest.raises(ConfigError, match=r"Prestretch\.bias_x: expected a value"):
        Prestretch().setup(**robot.setup_kwargs(planner))
    with pytest.raises(ConfigError, match="planner"):
        Prestretch(bias_x=0.0, bias_y=0.0).setup(**robot.setup_kwargs(FakePlanner()))


def test_pull_slope_is_the_least_squares_slope() -> None:
    assert pull_slope([(0.0, 1.0), (0.002, 1.2), (0.004, 1.4)]) == pytest.approx(100.0)
    assert pull_slope([(0.0, 1.0), (0.0, 2.0)]) == 0.0


def test_slope_error_is_the_least_squares_standard_error() -> None:
    line = [(0.002 * i, 1.0 + 0.1 * i) for i in range(5)]
    assert slope_error(line) == pytest.approx(0.0, abs=1e-9)
    noisy = [(0.0, 1.0), (0.002, 1.12), (0.004, 1.18), (0.006, 1.32)]
    # Residuals about the fit y = 1.002 + 51 x: -0.002, 0.016, -0.026, 0.012 N;
    # sqrt(1.08e-3 / 2 / 2e-5) = 5.2 N/m.
    assert pull_slope(noisy) == pytest.approx(51.0)
    assert slope_error(noisy) == pytest.approx(5.196, abs=1e-3)
    assert slope_error(line[:2]) == float("inf")


def test_a_strain_from_too_few_noisy_readings_is_not_taken_for_the_target(
    planner: Planner,
) -> None:
    # Already at 9 %, the target is passed after two steps; with readings 0.04 N
    # off, the slope of five readings is too uncertain (over 3 %), so the leaf
    # stretches on until its largest pull, where the slope is known.
    robot = _rig(planner)
    world = Jittery(planner, robot, ea=20.0, strain=0.09)
    leaf = Prestretch(bias_x=BIAS[0], bias_y=BIAS[1], target_strain=0.10)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _run(leaf, robot, world) is Status.SUCCESS, leaf.feedback_message
    assert leaf.feedback_message.startswith("the largest pull reached")
    assert leaf.outputs["axial_stiffness_n"] == pytest.approx(20.0, rel=0.05)
