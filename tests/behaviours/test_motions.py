"""The arm motions: goal in initialise, polled in update, cancelled when pre-empted.

Status legend in the comments: S success, F failure, R running, I invalid.
"""

from __future__ import annotations

import numpy as np
import pytest
from py_trees.behaviours import Success
from py_trees.common import Status
from py_trees.composites import Selector
from py_trees.trees import setup

from cavs_tasks.behaviours import (
    HookOnPin,
    Motion,
    MoveTo,
    Release,
    Retreat,
    SlideAlongTube,
    WrapAroundCylinder,
)
from cavs_tasks.drivers.base import MotionState, Pose, Workspace
from cavs_tasks.errors import ConfigError
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import FakePlanner, MotionOutcome, make_robot, tick_n

S, F, R, I = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID  # noqa: E741
DT = 1 / 30


def cases(planner: Planner) -> list[tuple[Motion, Pose, list[Pose], float]]:
    """Each motion, a start pose it is planned from, its waypoints and speed from the planner."""
    lift = planner.resolve_pose("lift")
    at_wrap = planner.nominal_start("wrap_around_cylinder")
    at_hook = planner.nominal_start("hook_on_pin")
    hooked = planner.nominal_start("release")
    home = planner.resolve_pose("home")
    return [
        (MoveTo("grasp"), home, planner.move_to(home, "grasp"), planner.speed("move")),
        (
            SlideAlongTube("wrap"),
            lift,
            planner.slide_along_tube(lift, "wrap"),
            planner.speed("slide"),
        ),
        (
            WrapAroundCylinder(),
            at_wrap,
            planner.wrap_around_cylinder(at_wrap),
            planner.speed("wrap"),
        ),
        (HookOnPin(), at_hook, planner.hook_on_pin(at_hook), planner.speed("hook")),
        (Release(), hooked, planner.release(hooked), planner.speed("release")),
        (Retreat(), hooked, planner.retreat(hooked, "home"), planner.speed("retreat")),
    ]


@pytest.mark.parametrize("index", range(6))
def test_each_motion_sends_its_plan_polls_and_succeeds(planner: Planner, index: int) -> None:
    motion, start, waypoints, speed = cases(planner)[index]
    robot = make_robot(start=start, motion=MotionOutcome.succeed(after=2))
    setup(motion, **robot.setup_kwargs(planner))
    records = tick_n(motion, 3, clock=robot.clock, dt=DT)
    assert [r.status for r in records] == [R, R, S]  # goal sent on 1; done after 2 steps
    assert len(robot.arm.calls) == 1  # sent once, in initialise, not again while polling
    assert list(robot.arm.calls[0].waypoints) == waypoints
    assert robot.arm.calls[0].speed == speed
    assert robot.arm.pose() == waypoints[-1]
    assert motion.feedback_message.endswith("done")


def test_arm_failure_is_a_failure_with_its_reason(planner: Planner) -> None:
    robot = make_robot(motion=MotionOutcome.fail("joint 3 torque limit", after=2))
    node = MoveTo("grasp")
    setup(node, **robot.setup_kwargs(planner))
    records = tick_n(node, 3, clock=robot.clock, dt=DT)
    assert [r.status for r in records] == [R, R, F]
    assert node.feedback_message == "move failed: joint 3 torque limit"


def test_pre_empted_motion_cancels_the_arm(planner: Planner) -> None:
    robot = make_robot(motion=MotionOutcome.never())
    motion = SlideAlongTube("wrap", name="Slide")
    interrupt = Success(name="Interrupt")
    root = Selector("Root", memory=False, children=[motion, interrupt])
    setup(root, **robot.setup_kwargs(planner))
    records = tick_n(root, 2, clock=robot.clock, dt=DT)
    assert [(r.nodes["Root"], r.nodes["Slide"], r.nodes["Interrupt"]) for r in records] == [
        (R, R, I),  # 1. sliding
        (R, R, I),  # 2. still sliding
    ]
    assert robot.arm.cancels == 0
    root.stop(I)  # the tree is halted (e.g. a higher-priority branch took over)
    assert (root.status, motion.status) == (I, I)
    assert robot.arm.cancels == 1
    assert robot.arm.status().state is MotionState.CANCELLED
    assert motion.feedback_message == "slide: cancelled (pre-empted)"


def test_a_finished_motion_is_not_cancelled_when_reset(planner: Planner) -> None:
    robot = make_robot(motion=MotionOutcome.succeed(after=1))
    node = MoveTo("grasp")
    setup(node, **robot.setup_kwargs(planner))
    assert [r.status for r in tick_n(node, 2, clock=robot.clock, dt=DT)] == [R, S]
    node.stop(I)
    assert robot.arm.cancels == 0


def test_a_target_outside_the_workspace_fails_before_anything_moves(planner: Planner) -> None:
    robot = make_robot()
    node = MoveTo("0.9,0.0,0.2")  # x = 0.9 m > 0.75 m, the scene's workspace
    setup(node, **robot.setup_kwargs(planner))
    node.tick_once()
    assert node.status is F  # 1. F
    assert robot.arm.calls == []
    assert "move_to.waypoint[0]" in node.feedback_message
    assert "workspace" in node.feedback_message


def test_the_arm_refusing_the_goal_is_a_failure_before_anything_moves(planner: Planner) -> None:
    robot = make_robot(workspace=Workspace((0.0, -1.0, 0.1), (1.0, 1.0, 1.0)))  # z >= 0.1 m
    node = MoveTo("grasp")  # at the tube's height, 4 mm
    setup(node, **robot.setup_kwargs(planner))
    node.tick_once()
    assert node.status is F  # 1. F
    assert robot.arm.calls == []
    assert "arm.waypoints[0]" in node.feedback_message


def test_an_unknown_pose_name_fails_and_lists_the_names(planner: Planner) -> None:
    robot = make_robot()
    node = MoveTo("nowhere")
    setup(node, **robot.setup_kwargs(planner))
    node.tick_once()
    assert node.status is F  # 1. F
    assert "home" in node.feedback_message and "'nowhere'" in node.feedback_message


def test_cancelled_outside_the_tree_is_a_failure(planner: Planner) -> None:
    robot = make_robot(motion=MotionOutcome.never())
    node = MoveTo("grasp")
    setup(node, **robot.setup_kwargs(planner))
    node.tick_once()
    robot.arm.stop()  # e.g. a protective stop from the pendant
    records = tick_n(node, 1, clock=robot.clock, dt=DT)
    assert [r.status for r in records] == [F]
    assert node.feedback_message == "move was cancelled outside the tree"


class NoPlan(Planner):
    """The planner, with nothing left to do for move_to (already there)."""

    def move_to(self, start: Pose, target: str) -> list[Pose]:
        return []


def test_an_empty_plan_succeeds_without_moving(planner: Planner) -> None:
    robot = make_robot()
    node = MoveTo("grasp")
    setup(node, **robot.setup_kwargs(NoPlan(planner.scene)))
    node.tick_once()
    assert node.status is S  # 1. S
    assert robot.arm.calls == []


def test_setup_needs_robot_and_planner(planner: Planner) -> None:
    node = MoveTo("grasp", name="ToGrasp")
    with pytest.raises(ConfigError, match=r"ToGrasp\.setup\(planner=\.\.\.\)"):
        node.setup(robot=make_robot())
    with pytest.raises(ConfigError, match=r"ToGrasp\.setup\(robot=\.\.\.\)"):
        node.setup(planner=planner)


def test_motion_ports_are_checked_at_construction() -> None:
    with pytest.raises(ConfigError, match=r"MoveTo\.target"):
        MoveTo("0.1,0.2")  # two coordinates
    with pytest.raises(ConfigError, match=r"MoveTo\.target"):
        MoveTo("0.1,0.2,nan")
    with pytest.raises(ConfigError, match=r"SlideAlongTube\.grip_point"):
        SlideAlongTube("  ")


def test_an_operator_instruction_replaces_each_motion() -> None:
    assert MoveTo.instruction({"target": "grasp"}) == "Move the gripper to grasp, then confirm"
    assert Retreat.instruction({}) == "Move the gripper clear, to home, then confirm"
    assert "wrap point" in SlideAlongTube.instruction({"grip_point": "wrap"})


def test_nominal_plan_starts_where_the_routine_would(planner: Planner) -> None:
    node = SlideAlongTube("hook")
    start = planner.nominal_start("slide_along_tube", "hook")
    assert node.nominal_plan(planner) == planner.slide_along_tube(start, "hook")


def test_a_wrap_given_the_measured_strain_keeps_the_route_as_long_as_it_is(
    planner: Planner,
) -> None:
    # The tube stretched 10 % by feel (Prestretch) at the wrap's start: the wrap
    # carries the held point round on the locus of the same route length, rather
    # than re-stretching from the plan's slide strain to its wrap strain.
    at_wrap = planner.nominal_start("wrap_around_cylinder")
    span = planner.straight_span(at_wrap)
    end = planner.wrap_around_cylinder(at_wrap, strain=0.10)[-1]
    d_start, u, at = planner._departure()
    along = float((end.xyz[:2] - planner._origin[:2] - d_start) @ u)
    assert at + along == pytest.approx(span, abs=1e-9)
    # Without it, the plan's strains: the route grows by (1 + wrap) / (1 + slide).
    planned = planner.wrap_around_cylinder(at_wrap)[-1]
    along = float((planned.xyz[:2] - planner._origin[:2] - d_start) @ u)
    strains = planner.scene.strains
    assert at + along == pytest.approx(span * (1 + strains.wrap) / (1 + strains.slide), abs=1e-9)


def test_the_wrap_passes_its_strain_port_to_the_planner(planner: Planner) -> None:
    fake = FakePlanner()
    robot = make_robot(start=fake.poses["home"])
    for leaf, call in (
        (WrapAroundCylinder(strain=0.1), ("wrap_around_cylinder", "0.1")),
        (WrapAroundCylinder(), ("wrap_around_cylinder",)),
    ):
        setup(leaf, **robot.setup_kwargs(fake))
        tick_n(leaf, 5, clock=robot.clock, dt=DT)
        assert fake.calls[-1] == call
    with pytest.raises(ConfigError, match="strain"):
        WrapAroundCylinder(strain=-0.1)


def test_an_anchor_laid_at_a_higher_strain_puts_hook_b_further_along(planner: Planner) -> None:
    # Less tube in the anchor piece leaves more beyond the fingers: hook B lies
    # further from the cylinder, so the plan lowers the tool closer to it.
    at_hook = planner.nominal_start("hook_on_pin")
    strain = planner.scene.strains.wrap
    _, u, at = planner._departure()
    more = at / (1 + strain) - at / (1 + strain + 0.01)
    base = planner.hook_on_pin(at_hook)[-1].xyz
    moved = planner.hook_on_pin(at_hook, anchor_strain=strain + 0.01)[-1].xyz
    assert float((moved - base)[:2] @ u) == pytest.approx(-more, abs=1e-9)
    # The held piece is the same tube, so it needs that much less stretch.
    assert planner.hook_stretch(at_hook, anchor_strain=strain + 0.01) == pytest.approx(
        planner.hook_stretch(at_hook) - more, abs=1e-9
    )


def test_a_slide_short_of_its_grip_point_stops_that_much_tube_before_it(planner: Planner) -> None:
    lift = planner.resolve_pose("lift")
    full = planner.slide_along_tube(lift, "wrap")[-1].xyz
    short = planner.slide_along_tube(lift, "wrap", short_of=0.008)[-1].xyz
    # 8 mm of tube at the plan's slide strain, back toward pin A along the straight route.
    back = 0.008 * (1 + planner.scene.strains.slide)
    assert float(np.hypot(*(full - short)[:2])) == pytest.approx(back, abs=1e-9)
    assert planner.held_point(Pose(tuple(short)), "straight") == pytest.approx(
        planner.scene.grip_point("wrap").s - 0.008, abs=1e-9
    )
    fake = FakePlanner()
    robot = make_robot(start=fake.poses["home"])
    for leaf, call in (
        (SlideAlongTube("wrap", short_of_m=0.008), ("slide_along_tube", "wrap", "0.008")),
        (SlideAlongTube("wrap"), ("slide_along_tube", "wrap")),
    ):
        setup(leaf, **robot.setup_kwargs(fake))
        tick_n(leaf, 5, clock=robot.clock, dt=DT)
        assert fake.calls[-1] == call
    with pytest.raises(ConfigError, match="short_of_m"):
        SlideAlongTube("wrap", short_of_m=-0.001)
