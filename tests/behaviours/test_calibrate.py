"""Calibrate: close to contact, press by d_SC, record each finger's SC reference.

The fake's red area is zero until a finger passes 4 mm (the tube's radius)
and rises linearly to 1000 px at 3.5 mm further (pressed_area_model).
Status legend in the comments: S success, F failure, R running, I invalid.
"""

from __future__ import annotations

import itertools

import pytest
from py_trees.common import Status
from py_trees.trees import setup

from cavs_tasks.behaviours import Calibrate
from cavs_tasks.behaviours.base import Limits
from cavs_tasks.drivers.base import FINGERS, Finger, FingerLimits
from cavs_tasks.errors import ConfigError
from cavs_tasks.testing import DEFAULT_WORKSPACE, FakeRobot, make_robot, tick_n, tick_until

S, F, R, I = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID  # noqa: E741
L, RT = Finger.LEFT, Finger.RIGHT
DT = 1 / 30


def area(position: float, contact: float = 0.004) -> float:
    return max(0.0, contact - position) / 0.0035 * 1000.0


def commanded(robot: FakeRobot, finger: Finger) -> list[float]:
    return [c[finger] for c in robot.gripper.commands if finger in c]


def calibrating(robot: FakeRobot, **ports: object) -> Calibrate:
    node = Calibrate(**ports)  # type: ignore[arg-type]
    setup(node, **robot.setup_kwargs())
    return node


def test_calibrate_steps_to_contact_presses_by_d_sc_and_records_the_reference() -> None:
    robot = make_robot(finger_positions={L: 0.0050, RT: 0.0046})
    node = calibrating(robot)
    records = tick_n(node, 4, clock=robot.clock, dt=DT)
    # 1. holds the loop, waits for a frame after the start; 2. first step on each finger;
    # 3. waits for a frame taken after the fingers got there; 4. second step
    assert [r.status for r in records] == [R, R, R, R]
    assert robot.friction.holds == 1
    assert commanded(robot, L) == pytest.approx([0.0049, 0.0048])
    assert commanded(robot, RT) == pytest.approx([0.0045, 0.0044])
    records = tick_until(node, S, 100, clock=robot.clock, dt=DT)
    for finger in FINGERS:
        steps = commanded(robot, finger)
        touched, pressed = steps[-2], steps[-1]
        # contact: the first position whose red area is above 20 px; no step beyond it
        assert area(touched) > 20.0 and area(touched + 0.0001) <= 20.0
        assert pressed == pytest.approx(touched - 0.0035)  # d_SC, Table I
        assert all(b == pytest.approx(a - 0.0001) for a, b in itertools.pairwise(steps[:-1]))
        assert robot.friction.references[finger] == pytest.approx(area(pressed))
        assert node.references[finger] == robot.friction.references[finger]
    assert robot.friction.holds == 1  # the loop is held throughout, never released here
    assert "SC reference: left" in node.feedback_message


def test_both_fingers_touch_before_either_presses() -> None:
    robot = make_robot(finger_positions={L: 0.0042, RT: 0.0060})  # left touches far earlier
    node = calibrating(robot)
    tick_until(node, S, 200, clock=robot.clock, dt=DT)
    left, right = commanded(robot, L), commanded(robot, RT)
    assert left == pytest.approx([0.0041, 0.0040, 0.0039, 0.0004])  # 0.0039: contact; press
    press_index = next(i for i, c in enumerate(robot.gripper.commands) if L in c and RT in c)
    assert press_index == len(robot.gripper.commands) - 1  # one press of both, last
    assert right[-2] == pytest.approx(0.0039)


def test_slow_fingers_are_waited_for_before_the_next_frame_counts() -> None:
    robot = make_robot(finger_positions={L: 0.0045, RT: 0.0045}, finger_slew=0.00002)
    node = calibrating(robot)
    tick_until(node, S, 2000, clock=robot.clock, dt=DT)
    for finger in FINGERS:
        assert commanded(robot, finger)[-2] == pytest.approx(0.0039)
        # recorded once within the settle tolerance (0.05 mm) of the press target
        assert robot.friction.references[finger] == pytest.approx(area(0.0004), abs=14.3)


def test_a_press_beyond_the_finger_limit_fails_before_it_is_sent() -> None:
    limits = dict.fromkeys(FINGERS, FingerLimits(0.002, 0.015))
    robot = make_robot(finger_positions={L: 0.0041, RT: 0.0041}, finger_limits=limits)
    node = calibrating(robot)
    records = tick_until(node, lambda root: root.status is F, 50, clock=robot.clock, dt=DT)
    assert records[-1].status is F
    assert "d_SC press within 0.0020..0.0150 m" in node.feedback_message
    assert all(c >= 0.002 for c in commanded(robot, L) + commanded(robot, RT))
    assert robot.friction.references == {}


def test_no_red_area_before_the_closing_limit_is_a_failure() -> None:
    robot = make_robot(
        finger_positions={L: 0.0003, RT: 0.0003},
        contact_m=-0.001,
        finger_limits=dict.fromkeys(FINGERS, FingerLimits(0.0, 0.015)),
    )
    node = calibrating(robot)
    records = tick_until(node, lambda root: root.status is F, 50, clock=robot.clock, dt=DT)
    assert records[-1].status is F
    assert "no contact above 20 px before the limit" in node.feedback_message
    assert 0.0 <= min(commanded(robot, L)) < 0.0001 + 1e-12  # within a step of the limit


def test_calibration_times_out_on_the_run_clock() -> None:
    robot = make_robot(contact_m=-0.001)  # never touches
    node = calibrating(robot, timeout=0.5)
    records = tick_until(node, lambda root: root.status is F, 100, clock=robot.clock, dt=0.1)
    assert [r.status for r in records] == [R] * 5 + [F]  # started at 0.1 s, over at 0.6 s
    assert node.feedback_message.startswith("calibration timed out after 0.5 s: left approaching")


def test_pre_empted_calibration_holds_the_fingers_where_they_are() -> None:
    robot = make_robot()
    node = calibrating(robot)
    tick_n(node, 5, clock=robot.clock, dt=DT)
    assert node.status is R
    positions = robot.gripper.positions()
    node.stop(I)
    assert node.status is I
    assert robot.gripper.holds == 1
    tick_n(node, 0)
    assert robot.gripper.positions() == positions


def test_calibrate_on_one_finger_moves_only_it() -> None:
    robot = make_robot(finger_positions={L: 0.0042, RT: 0.0042})
    node = calibrating(robot, fingers="right")
    tick_until(node, S, 100, clock=robot.clock, dt=DT)
    assert commanded(robot, L) == []
    assert set(robot.friction.references) == {RT}


def test_limit_problems_for_pre_flight() -> None:
    node = Calibrate(d_sc=0.0035)
    ok = dict.fromkeys(FINGERS, FingerLimits(0.0, 0.015))
    tight = dict.fromkeys(FINGERS, FingerLimits(0.001, 0.015))
    box = DEFAULT_WORKSPACE
    assert node.limit_problems(Limits(None, box, ok, contact_m=0.004)) == []
    problems = node.limit_problems(Limits(None, box, tight, contact_m=0.004))
    assert len(problems) == 2
    assert "would be at 0.0005 m, below its limit 0.0010 m" in problems[0]


@pytest.mark.parametrize(("port", "value"), [("d_sc", 0.0), ("step", 0.01), ("contact_px", -1)])
def test_calibrate_refuses_bad_ports(port: str, value: object) -> None:
    with pytest.raises(ConfigError, match=f"Calibrate.{port}"):
        Calibrate(**{port: value})  # type: ignore[arg-type]
