"""Named tasks, `tree show`, and the pre-flight limit check."""

from __future__ import annotations

import re

import pytest
from py_trees.common import Status
from py_trees.trees import setup

from cavs_tasks.behaviours import Calibrate, MoveTo, SetFrictionMode
from cavs_tasks.drivers.base import FINGERS, FingerLimits, Workspace
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import make_robot, tick_until
from cavs_tasks.trees import (
    LEAF_TAGS,
    TASKS,
    build_task,
    preflight,
    show_tree,
    task_file,
    tube_routine,
)

LC, SC = FrictionMode.LC, FrictionMode.SC
DT = 1 / 30

EXPECTED_MODES = {
    "tube-routine": [SC, LC, SC, LC, SC, LC],
    "tube-routine-sensed": [SC, LC, SC, LC, SC, LC],
    "tube-routine-closed": [SC, LC, SC, LC, SC, LC],
    "slide-to-regrasp": [SC, LC, SC, LC],
    "pull-through": [SC, LC, SC, LC, SC, LC],
}


def test_the_task_names() -> None:
    assert sorted(TASKS) == [
        "pull-through",
        "slide-to-regrasp",
        "tube-routine",
        "tube-routine-closed",
        "tube-routine-sensed",
    ]
    for name, spec in TASKS.items():
        assert spec.name == name and spec.xml.is_file() and spec.summary


def test_an_unknown_task_lists_the_names() -> None:
    with pytest.raises(ConfigError) as err:
        build_task("tube-rotuine")
    assert err.value.field == "task" and "tube-routine" in err.value.expected
    assert "pull-through" in err.value.expected
    with pytest.raises(ConfigError):
        task_file("nope")


#: Tasks whose leaves need a world that answers them: the closed-loop routine's
#: hook seats only when a tug is felt at the wrist, which a FakeWrench reading
#: a constant does not do. It runs whole on the simulator
#: (tests/sim/test_closed_loop_routine.py) and its leaves on fakes
#: (tests/behaviours/test_centre_and_hook_search.py).
NEEDS_A_WORLD = {"tube-routine-closed"}


@pytest.mark.parametrize("name", sorted(set(TASKS) - NEEDS_A_WORLD))
def test_each_task_runs_to_success_on_the_fakes_in_its_modes(planner: Planner, name: str) -> None:
    root = build_task(name, planner)
    robot = make_robot(start=planner.resolve_pose("home"))
    setup(root, **robot.setup_kwargs(planner))
    records = tick_until(root, Status.SUCCESS, 500, clock=robot.clock, dt=DT)
    assert records[-1].status is Status.SUCCESS
    assert [mode for mode, _ in robot.friction.targets] == EXPECTED_MODES[name]
    assert robot.arm.pose() == planner.resolve_pose("home")


@pytest.mark.parametrize("name", list(TASKS))
def test_each_task_passes_pre_flight_on_the_scene(planner: Planner, name: str) -> None:
    robot = make_robot(workspace=planner.scene.workspace)
    assert preflight(build_task(name, planner), planner, robot) == []


def test_the_example_tasks_use_only_library_nodes(planner: Planner) -> None:
    library = {*LEAF_TAGS, "Guarded", "Sequence"}
    for name in ("slide-to-regrasp", "pull-through"):
        used = {type(n).__name__ for n in build_task(name, planner).iterate()}
        assert used <= library, used - library


def test_show_tree_prints_unicode_then_dot(planner: Planner) -> None:
    text = show_tree("tube-routine", planner)
    unicode_part, dot_part = text.split("digraph", 1)
    assert unicode_part.startswith("{-} TubeRoutine\n")
    assert "--> Grasp/SetMode (mode=SC)" in unicode_part
    assert "--> SlideToWrap/Slide (grip_point=wrap)" in unicode_part
    assert "/_/ Grasp/GuardedLift" in unicode_part
    assert "TubeRoutine -> Grasp;" in dot_part
    labels = re.findall(r'label="?([^",]*)', dot_part)
    assert len(labels) == 38 and not any("*" in label for label in labels)  # no '*' suffixes
    assert 'label="SlideToWrap/SetMode (mode=LC)"' in dot_part


def test_show_tree_accepts_a_file_and_the_manual_variant(planner: Planner) -> None:
    path = str(task_file("slide-to-regrasp"))
    assert show_tree(path, planner).startswith("{-} SlideToRegrasp")
    assert "--> Grasp/ToGrasp (prompt=Move the gripper to grasp, then confirm)" in show_tree(
        "tube-routine", planner, manual=True
    )


# -- pre-flight -------------------------------------------------------------------------------


def test_preflight_refuses_a_motion_outside_the_arms_workspace(planner: Planner) -> None:
    small = Workspace((0.2, -0.3, 0.05), (0.7, 0.3, 0.5))  # nothing below 5 cm
    robot = make_robot(workspace=small)
    tree = tube_routine(planner)
    with pytest.raises(SafetyLimitError) as err:
        preflight(tree, planner, robot)
    assert err.value.field == "Grasp/ToGrasp"  # the first motion down to the tube
    problems = preflight(tree, planner, robot, raise_on_problem=False)
    assert problems[0].node == "Grasp/ToGrasp"
    assert "outside the arm's workspace" in problems[0].reason
    assert {p.node for p in problems} >= {
        "Grasp/ToGrasp",
        "Grasp/Lift",
        "SlideToWrap/Slide",
        "SlideToHook/Slide",  # the two slides are told apart by their steps
        "Wrap/WrapTube",
        "Hook/HookTube",
    }
    assert len(robot.arm.calls) == 0  # nothing moved


def test_preflight_reports_what_the_planner_refuses(planner: Planner) -> None:
    tree = MoveTo("0.9,0.0,0.2", name="TooFar")
    problems = preflight(tree, planner, make_robot(), raise_on_problem=False)
    assert [p.node for p in problems] == ["TooFar"]
    assert "move_to.waypoint[0]" in problems[0].reason


def test_preflight_checks_the_fingers_a_calibration_would_command(planner: Planner) -> None:
    tight = dict.fromkeys(FINGERS, FingerLimits(0.001, 0.015))  # cannot press 3.5 mm from 4 mm
    robot = make_robot(finger_limits=tight)
    tree = tube_routine(planner, calibrate=True)
    with pytest.raises(SafetyLimitError) as err:
        preflight(tree, planner, robot)
    assert err.value.field == "Grasp/Calibrate"
    assert "below its limit 0.0010 m" in str(err.value)
    assert robot.gripper.commands == []


def test_preflight_ignores_nodes_that_command_nothing(planner: Planner) -> None:
    assert preflight(SetFrictionMode("SC"), planner, make_robot()) == []
    assert preflight(Calibrate(), planner, make_robot()) == []
