"""SlideUntil: slide until a sensed condition holds, within a travel limit, failing with a reason.

Status legend in the comments: S success, F failure, R running.
"""

from __future__ import annotations

import pytest
from py_trees.blackboard import Blackboard
from py_trees.common import Status
from py_trees.trees import setup

from cavs_tasks.behaviours import SlideCondition, SlideUntil
from cavs_tasks.behaviours.slide_until import WRENCH_WINDOW
from cavs_tasks.drivers.base import Finger, MotionState
from cavs_tasks.errors import ConfigError
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import FakeWrench, MotionOutcome, ScriptedFrictionLoop, make_robot
from cavs_tasks.testing.rig import FakeRobot

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
DT = 1 / 30
PULL = (-0.9, 0.1, 0.0)  # an LC slide's drag, N, plus some bias


def _rig(planner: Planner, motion: MotionOutcome, **kwargs: object) -> FakeRobot:
    wrench = FakeWrench(PULL)
    return make_robot(
        start=planner.resolve_pose("lift"),
        motion=motion,
        wrench=wrench,
        arm_moves=True,
        **kwargs,  # type: ignore[arg-type]
    )


def _tick(leaf: SlideUntil, robot: FakeRobot) -> Status:
    leaf.tick_once()
    robot.clock.advance(DT)
    return leaf.status


def _tare(leaf: SlideUntil, robot: FakeRobot) -> None:
    """The leaf stands still for WRENCH_WINDOW readings, then sends the slide."""
    for _ in range(WRENCH_WINDOW - 1):
        assert _tick(leaf, robot) is R
        assert robot.arm.calls == []  # nothing moves while it takes its reference
    assert _tick(leaf, robot) is R
    assert len(robot.arm.calls) == 1


def _until_done(leaf: SlideUntil, robot: FakeRobot, limit: int = 100) -> list[Status]:
    statuses = [_tick(leaf, robot)]
    while statuses[-1] is R and len(statuses) < limit:
        statuses.append(_tick(leaf, robot))
    return statuses


def test_stops_when_the_pull_rises_and_reports_the_travel(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.never())
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5, max_travel_m=0.2)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)  # a first reading
    _tare(leaf, robot)
    assert [_tick(leaf, robot) for _ in range(5)] == [R] * 5  # pull unchanged
    assert robot.arm.status().state is MotionState.RUNNING
    assert robot.wrench is not None
    robot.wrench.set((-1.5, 0.1, 0.0))  # 0.6 N more: the tube caught on something
    statuses = _until_done(leaf, robot)
    # The new reading arrives at the next step; the mean of the last 8 passes
    # 0.5 N with the 7th of them.
    assert statuses == [R] * 7 + [S]
    assert robot.arm.cancels == 1  # stopped where the condition held
    assert "pull changed by 0.52 N (>= 0.5)" in leaf.feedback_message
    travel = leaf.outputs["travel_m"]
    assert travel == pytest.approx(planner.speed("slide") * 13 * DT, rel=0.05)


def test_a_constant_bias_does_not_trip_it(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.never())
    assert robot.wrench is not None
    robot.wrench.set((-0.9 + 2.0, 0.1 - 2.0, 0.0))  # 2.8 N of bias from the start
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    assert [_tick(leaf, robot) for _ in range(20)] == [R] * 20


def test_pull_drop_reads_the_fall_along_the_starting_pull(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.never())
    leaf = SlideUntil("wrap", until="pull_drop", threshold=0.5)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    assert robot.wrench is not None
    robot.wrench.set((-1.8, 0.1, 0.0))  # a rise is no drop
    assert [_tick(leaf, robot) for _ in range(20)] == [R] * 20
    robot.wrench.set((-0.3, 0.1, 0.0))  # 1.5 N less than the rise, 0.6 N below the start
    statuses = _until_done(leaf, robot)
    assert statuses[-1] is S
    assert "pull fell by" in leaf.feedback_message


def test_r_img_change_on_one_finger(planner: Planner) -> None:
    loop = ScriptedFrictionLoop(initial=0.40, follow=False)
    robot = _rig(planner, MotionOutcome.never(), friction=loop)
    leaf = SlideUntil("wrap", until=SlideCondition.R_IMG_CHANGE, threshold=0.05)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    assert _tick(leaf, robot) == R  # 1. R
    loop.queue(Finger.RIGHT, [0.34])  # the right CAVS relieved by 0.06
    robot.clock.advance(DT)
    assert _tick(leaf, robot) == S  # 2. S
    assert "r_img changed by 0.060" in leaf.feedback_message


def test_fails_at_the_travel_limit(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.never())
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5, max_travel_m=0.01)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    statuses = _until_done(leaf, robot)
    # R while under 10 mm at the slide speed, then F once past it.
    steps = 0.01 / (planner.speed("slide") * DT)
    assert statuses[-1] is F
    assert steps - 1 <= len(statuses) <= steps + 2
    assert "past the 10 mm limit" in leaf.feedback_message
    assert robot.arm.cancels == 1


def test_fails_when_the_grip_point_comes_first(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.succeed(after=3))
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    # The slide ends; the leaf reads 8 more samples at rest before it judges.
    assert _until_done(leaf, robot) == [R] * (2 + WRENCH_WINDOW) + [F]
    assert "reached the wrap point" in leaf.feedback_message
    assert "pull changed by 0.00 N, not 0.5" in leaf.feedback_message


def test_a_pull_condition_without_a_wrist_sensor_fails_with_the_reason(
    planner: Planner,
) -> None:
    robot = make_robot(start=planner.resolve_pose("lift"))
    robot.wrench = None
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5)
    setup(leaf, **robot.setup_kwargs(planner))
    assert _tick(leaf, robot) == F
    assert "wrist wrench sensor" in leaf.feedback_message
    assert robot.arm.calls == []  # nothing moved


def test_as_a_guard_a_felt_pull_fails_and_the_grip_point_succeeds(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.never())
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5, on_felt="fail")
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    assert robot.wrench is not None
    robot.wrench.set((-1.5, 0.1, 0.0))
    assert _until_done(leaf, robot)[-1] is F
    assert leaf.feedback_message.startswith("felt: pull changed by 0.52 N")
    assert robot.arm.cancels == 1
    calm = _rig(planner, MotionOutcome.succeed(after=3))
    guard = SlideUntil("wrap", until="pull_rise", threshold=0.5, on_felt="fail")
    setup(guard, **calm.setup_kwargs(planner))
    calm.clock.advance(DT)
    _tare(guard, calm)
    assert _until_done(guard, calm)[-1] is S
    assert guard.feedback_message.startswith("reached the wrap point")


def test_as_a_guard_a_missing_sensor_is_still_a_failure(planner: Planner) -> None:
    robot = make_robot(start=planner.resolve_pose("lift"))
    robot.wrench = None
    leaf = SlideUntil("wrap", until="pull_rise", threshold=0.5, on_felt="fail")
    setup(leaf, **robot.setup_kwargs(planner))
    assert _tick(leaf, robot) == F


@pytest.mark.parametrize(
    ("port", "value"),
    [
        ("until", "pull_sideways"),
        ("threshold", "-1"),
        ("threshold", "0"),
        ("max_travel_m", "2"),
        ("on_felt", "ignore"),
    ],
)
def test_bad_ports_are_refused_with_the_port_named(port: str, value: str) -> None:
    with pytest.raises(ConfigError, match=f"SlideUntil.{port}"):
        SlideUntil("wrap", **{"until": "pull_rise", "threshold": 0.5, port: value})  # type: ignore[arg-type]


# -- from BT XML -------------------------------------------------------------------

SLIDE_XML = """<root main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Fallback name="SlideOrBack">
      <SlideUntil name="Feel" grip_point="{point}" until="{until}" threshold="0.5"
                  max_travel_m="0.05" travel_m="{{slid}}"/>
      <MoveTo name="Back" target="lift"/>
    </Fallback>
  </BehaviorTree>
</root>
"""


def test_from_xml_with_a_fallback_recovery(planner: Planner) -> None:
    from cavs_tasks.trees import load_tree

    root = load_tree(SLIDE_XML.format(point="wrap", until="pull_rise"), planner)
    feel = root.children[0]
    assert isinstance(feel, SlideUntil)
    robot = _rig(planner, MotionOutcome.never())
    robot.arm.script(MotionOutcome.never(), MotionOutcome.succeed(after=3))
    setup(root, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    statuses = []
    for _ in range(200):
        root.tick_once()
        robot.clock.advance(DT)
        statuses.append(root.status)
        if root.status is not R:
            break
    # The slide found nothing within 50 mm: the Fallback's recovery ran instead.
    assert statuses[-1] is S
    assert "past the 50 mm limit" in feel.feedback_message
    assert robot.arm.cancels == 1  # the slide was stopped at the limit
    assert Blackboard.storage["/slid"] == pytest.approx(0.05, abs=planner.speed("slide") * DT)
    assert len(robot.arm.calls) == 2 and robot.arm.calls[1].waypoints[-1] == planner.resolve_pose(
        "lift"
    )


@pytest.mark.parametrize(
    ("point", "until", "field"),
    [("kitchen", "pull_rise", "grip_point"), ("wrap", "pull_sideways", "until")],
)
def test_xml_faults_name_the_port(planner: Planner, point: str, until: str, field: str) -> None:
    from cavs_tasks.errors import TreeLoadError
    from cavs_tasks.trees import load_tree

    with pytest.raises(TreeLoadError, match=rf":4: SlideUntil\.{field}"):
        load_tree(SLIDE_XML.format(point=point, until=until), planner)


@pytest.mark.parametrize(("bias", "felt"), [((0.0, 0.0), True), ((-0.5, 0.0), False)])
def test_pull_above_reads_the_level_less_the_bias(
    planner: Planner, bias: tuple[float, float], felt: bool
) -> None:
    robot = _rig(planner, MotionOutcome.never())
    leaf = SlideUntil("wrap", until="pull_above", threshold=1.2, bias_x=bias[0], bias_y=bias[1])
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    assert [_tick(leaf, robot) for _ in range(10)] == [R] * 10  # 0.91 N: below 1.2 N
    assert robot.wrench is not None
    robot.wrench.set((-1.3, 0.1, 0.0))  # 1.30 N read; 0.81 N less a -0.5 N x bias
    statuses = _until_done(leaf, robot, limit=30)
    if felt:
        assert statuses[-1] is S and "pull at 1.2" in leaf.feedback_message
    else:
        assert set(statuses) == {R}


def test_pull_above_without_the_wrists_bias_is_refused_with_the_field(planner: Planner) -> None:
    robot = _rig(planner, MotionOutcome.never())
    leaf = SlideUntil("wrap", until="pull_above", threshold=1.2)
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    assert _tick(leaf, robot) is F
    assert "bias_x" in leaf.feedback_message and "TareWrist" in leaf.feedback_message
    assert robot.arm.calls == []  # nothing moved


def test_the_measured_strains_place_the_grip_point_on_the_tube(planner: Planner) -> None:
    # Before the slide the wrist reads 0.5 N (less its bias): over EA 20 N the held
    # piece is at 2.5 %, not the plan's 4.7 %; the anchor was laid at 10 %.
    start = planner.nominal_start("slide_along_tube", "hook")
    robot = make_robot(
        start=start,
        motion=MotionOutcome.never(),
        wrench=FakeWrench((0.3, 0.5, 0.0)),
        arm_moves=True,
    )
    leaf = SlideUntil(
        "hook",
        until="pull_above",
        threshold=1.6,
        on_felt="fail",
        bias_x=0.3,
        bias_y=0.0,
        anchor_strain=0.10,
        axial_stiffness_n=20.0,
    )
    setup(leaf, **robot.setup_kwargs(planner))
    robot.clock.advance(DT)
    _tare(leaf, robot)
    (call,) = robot.arm.calls
    measured = planner.slide_along_tube(start, "hook", anchor_strain=0.10, held_strain=0.025)
    assert call.waypoints[-1].position == pytest.approx(measured[-1].position, abs=1e-12)
    planned = planner.slide_along_tube(start, "hook")[-1].position
    assert abs(call.waypoints[-1].position[0] - planned[0]) > 1e-3
    # Held at the plan's hook point's material: the grip point on the real tube.
    pose = call.waypoints[-1]
    held = planner.held_point(pose, "wrapped", 0.025, 0.10)
    assert held == pytest.approx(planner.scene.grip_point("hook").s, abs=1e-9)
