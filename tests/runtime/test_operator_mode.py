"""Operator mode on the simulator (Sec. V-C): the wait at wall pace, the robot's time budget,
the operator timeout, the step's motion with a simulated person's hands, pre-flight.

Status legend in the comments: S success, F failure, R running, I invalid.
"""

from __future__ import annotations

import math
import re
import time
from pathlib import Path
from typing import Any

import pytest
from py_trees.behaviours import Running
from py_trees.common import Status
from py_trees.trees import setup

from cavs_tasks.behaviours import MoveTo, OperatorStep
from cavs_tasks.drivers.base import Clock, Pose
from cavs_tasks.drivers.sim import SimBackend, SimWorld
from cavs_tasks.drivers.sim.person import AutoOperator
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.runtime.runner import RunSettings
from cavs_tasks.runtime.session import sim_runner
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.scene import load_scene
from cavs_tasks.testing import make_robot, tick_n
from cavs_tasks.trees import load_tree, task_file
from cavs_tasks.trees.standard import Sequence

S, F, R, I = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID  # noqa: E741
DT = 0.1


class ConfirmsAt:
    """An operator who confirms once the run's clock reads ``at_s``."""

    def __init__(self, clock: Clock, at_s: float) -> None:
        self.clock, self.at_s = clock, at_s
        self.prompts: list[str] = []

    def request(self, prompt: str) -> None:
        self.prompts.append(prompt)

    def confirmed(self) -> bool:
        return self.clock.now() >= self.at_s


class FakeWall:
    """A wall clock that moves only when slept on."""

    def __init__(self) -> None:
        self.t = 100.0
        self.sleeps: list[float] = []

    def now(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        self.sleeps.append(dt)
        self.t += dt


# -- the wait at wall pace ---------------------------------------------------------------


def test_sim_time_runs_at_wall_pace_only_while_paced() -> None:
    wall = FakeWall()
    world = SimWorld(load_scene())
    backend = SimBackend(world, wall=wall.now, sleep=wall.sleep)
    backend.advance_to(1.0)
    assert wall.sleeps == []  # free: as fast as the physics steps
    backend.pace_to_wall(True)
    backend.advance_to(1.5)
    backend.advance_to(2.0)
    assert wall.sleeps == pytest.approx([0.5, 0.5])  # the wall caught up each time
    assert world.clock.t == pytest.approx(2.0)
    backend.pace_to_wall(False)
    backend.advance_to(3.0)
    assert len(wall.sleeps) == 2


def test_the_runner_paces_the_simulator_to_the_wall_while_a_step_waits() -> None:
    root = OperatorStep("Hold on", name="Ask")
    calls: list[bool] = []
    runner, world = sim_runner(tree=root, manual=True, operator=AutoOperator())
    paced = runner.backend.pace_to_wall  # type: ignore[attr-defined]

    def spy(on: bool) -> None:
        calls.append(on)
        paced(on)

    runner.backend.pace_to_wall = spy  # type: ignore[attr-defined]
    runner.operator = ConfirmsAt(world.clock, 0.3)
    runner.setup()
    wall0 = time.perf_counter()
    result = runner.run()
    wall = time.perf_counter() - wall0
    assert result.outcome == "failure"  # the referee: no tube routine was done
    assert calls == [True, False]  # on for the wait, off once confirmed
    assert result.extra["operator_wait_s"] == pytest.approx(0.3, abs=0.11)
    assert wall >= 0.25  # 0.3 s of sim time waited took the wall's 0.3 s


def test_the_time_limit_counts_the_robots_time_not_the_persons_wait() -> None:
    step = OperatorStep("Hold on", name="Ask")
    root = Sequence("Main", children=[step, Running(name="Forever")])
    runner, world = sim_runner(
        tree=root, manual=True, operator=AutoOperator(), settings=RunSettings(max_time_s=0.5)
    )
    runner.operator = ConfirmsAt(world.clock, 0.8)  # the person waits past the limit
    runner.setup()
    result = runner.run()
    assert re.fullmatch(
        r"time limit of 0.5 s reached \(robot time; 0\.[89] s of operator waits not counted\)",
        result.stopped,
    )
    # it stopped 0.5 s of robot time after the wait, not at 0.5 s on the clock
    assert result.sim_time_s == pytest.approx(0.8 + 0.5, abs=0.15)
    assert result.extra["operator_wait_s"] == pytest.approx(0.8, abs=0.11)


def test_a_nominal_run_has_no_operator_wait_in_its_summary() -> None:
    runner, _ = sim_runner(task="slide-to-regrasp")
    assert runner.operator_steps == []
    assert "operator_wait_s" not in runner.run().summary()


# -- the operator timeout ----------------------------------------------------------------


def test_the_operator_timeout_fails_the_step_with_its_reason() -> None:
    robot = make_robot(confirm_after=None)
    node = OperatorStep("Move the arm", name="Ask")
    setup(node, **robot.setup_kwargs(), operator_timeout_s=0.25)
    records = tick_n(node, 4, clock=robot.clock, dt=DT)
    assert [r.status for r in records] == [R, R, R, F]  # 0, 0.1, 0.2 s waited; 0.3 >= 0.25
    assert node.feedback_message == (
        "operator: no confirmation within the operator timeout of 0.25 s"
    )
    assert not node.awaiting_operator


def test_without_a_timeout_the_step_waits_on() -> None:
    robot = make_robot(confirm_after=None)
    node = OperatorStep("Move the arm", name="Ask")
    setup(node, **robot.setup_kwargs())
    assert [r.status for r in tick_n(node, 50, clock=robot.clock, dt=DT)] == [R] * 50
    assert node.awaiting_operator


def test_the_operator_timeout_setting_is_checked() -> None:
    with pytest.raises(ConfigError, match=r"RunSettings\.operator_timeout_s: expected"):
        RunSettings(operator_timeout_s=0.0)
    node = OperatorStep("Move the arm", name="Ask")
    with pytest.raises(ConfigError, match=r"Ask\.setup\(operator_timeout_s=\.\.\.\)"):
        node.setup(**make_robot().setup_kwargs(), operator_timeout_s=-1.0)
    with pytest.raises(ConfigError, match=r"RunSettings\.operator_tolerance: expected"):
        RunSettings(operator_tolerance=(0.002, 0.0))
    with pytest.raises(ConfigError, match=r"RunSettings\.operator_timeout_s: expected"):
        RunSettings(operator_timeout_s=True)  # a bool is not a time


def test_the_runner_hands_its_operator_timeout_to_the_steps() -> None:
    root = OperatorStep("Hold on", name="Ask")
    runner, world = sim_runner(
        tree=root,
        manual=True,
        operator=AutoOperator(),
        settings=RunSettings(operator_timeout_s=0.2),
    )
    runner.operator = ConfirmsAt(world.clock, math.inf)
    runner.setup()
    result = runner.run()
    assert result.outcome == "failure"
    assert "Ask: operator: no confirmation within the operator timeout of 0.2 s" in " ".join(
        result.reasons
    )


# -- the step's motion -------------------------------------------------------------------


def test_a_confirmed_step_has_the_simulated_person_move_the_arm_to_its_target() -> None:
    planner = Planner(load_scene())
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    runner, world = sim_runner(tree=step, manual=True, operator=AutoOperator())
    prompt_pose = world.arm.pose()
    result = runner.run()
    assert result.outcome == "failure"  # the referee wants the routine; the step itself:
    assert step.status is S
    target = planner.resolve_pose("pregrasp")
    assert step.target == target
    placement = runner.hands.last_placement  # type: ignore[union-attr]
    assert placement is not None
    # the arm ends off the target by the correction's residual, nothing else
    offset = [a - b for a, b in zip(world.arm.position, target.position, strict=True)]
    assert offset == pytest.approx(list(placement.residual_m), abs=1e-9)
    (prompt,) = runner.operator.prompts  # type: ignore[union-attr]
    away = math.dist(prompt_pose.position, target.position) * 1000
    assert prompt == (
        f"Move the gripper to pregrasp, then confirm [target (0.479, -0.071, 0.060) m: "
        f"{away:.1f} mm and 0.0 deg away]"
    )
    assert re.fullmatch(
        r"operator: done, \d\.\d\d mm and \d\.\d\d deg from the target", step.feedback_message
    )


def _robot_step() -> tuple[Any, OperatorStep]:
    """A step whose person moves the arm (no simulated hands), as on the robot."""
    robot = make_robot(confirm_after=1)
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    setup(step, **robot.setup_kwargs(Planner(load_scene())))
    return robot, step


def test_without_hands_a_confirmation_at_the_target_ends_the_step_and_nothing_moves() -> None:
    # the real robot: the person moved the arm (freedrive) before confirming
    robot, step = _robot_step()
    assert [r.status for r in tick_n(step, 1, clock=robot.clock, dt=DT)] == [R]
    assert step.target is not None
    robot.arm.place(step.target)
    assert [r.status for r in tick_n(step, 1, clock=robot.clock, dt=DT)] == [S]
    assert robot.arm.calls == []
    assert step.feedback_message == "operator: confirmed, 0.00 mm and 0.00 deg from the target"


class Board:
    """An OperatorTargets that keeps what it was shown."""

    def __init__(self) -> None:
        self.shown: list[tuple[Pose, list[Pose], float] | None] = []

    def announce(self, start: Pose, waypoints: Any, speed: float) -> None:
        self.shown.append((start, list(waypoints), speed))

    def withdraw(self) -> None:
        self.shown.append(None)


def test_without_hands_the_step_announces_its_motion_and_withdraws_it_when_it_ends() -> None:
    # over ROS 2: the motion is shown (for a viewer, or sim-node's simulated person)
    robot = make_robot(confirm_after=None)
    planner = Planner(load_scene())
    board = Board()
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    setup(step, **robot.setup_kwargs(planner), operator_targets=board)
    start = robot.arm.pose()
    tick_n(step, 2, clock=robot.clock, dt=DT)
    assert board.shown == [(start, planner.move_to(start, "pregrasp"), planner.speed("move"))]
    assert step.target == planner.move_to(start, "pregrasp")[-1]
    step.stop(I)  # pre-empted, e.g. by its guard
    assert board.shown[1:] == [None]
    assert robot.arm.calls == []  # the arm itself is never commanded


def test_an_operator_targets_that_is_none_of_the_kind_is_refused_at_setup() -> None:
    robot = make_robot()
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    with pytest.raises(ConfigError, match=r"ToPregrasp\.setup\(operator_targets=\.\.\.\)"):
        setup(step, **robot.setup_kwargs(Planner(load_scene())), operator_targets="a topic")


def test_a_confirmation_away_from_the_target_is_refused_with_the_distance() -> None:
    robot, step = _robot_step()
    tick_n(step, 1, clock=robot.clock, dt=DT)
    assert step.target is not None
    away = math.dist(robot.arm.pose().position, step.target.position) * 1000
    # confirmed (after one step) with the TCP where it started: refused, asked again
    assert [r.status for r in tick_n(step, 3, clock=robot.clock, dt=DT)] == [R, R, R]
    assert re.search(
        rf"not confirmed: the TCP is {away:.1f} mm and 180.0 deg from the target, beyond the "
        r"tolerance of 2 mm and 3 deg; move closer, then confirm again$",
        robot.operator.prompts[-1],
    )
    assert len(robot.operator.prompts) >= 2
    # 1.5 mm off along x: inside the 2 mm tolerance, so the next confirmation passes
    target = step.target
    robot.arm.place(Pose((target.position[0] + 0.0015, *target.position[1:]), target.orientation))
    assert [r.status for r in tick_n(step, 1, clock=robot.clock, dt=DT)] == [S]


@pytest.mark.parametrize(
    ("dx_m", "turn_deg", "passes", "readout"),
    [
        (0.003, 0.0, False, "3.0 mm and 0.0 deg"),  # the position alone refuses
        (0.0, 5.0, False, "0.0 mm and 5.0 deg"),  # the angle alone refuses
        (0.0019, 2.9, True, ""),  # both inside
    ],
)
def test_each_bound_of_the_tolerance_alone_decides(
    dx_m: float, turn_deg: float, passes: bool, readout: str
) -> None:
    robot, step = _robot_step()
    tick_n(step, 1, clock=robot.clock, dt=DT)
    assert step.target is not None
    half = math.radians(turn_deg) / 2  # a turn about z, (w, x, y, z) quaternions
    w, x, y, z = step.target.orientation
    c, s = math.cos(half), math.sin(half)
    turned = (c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w)
    p = step.target.position
    robot.arm.place(Pose((p[0] + dx_m, p[1], p[2]), turned))
    status = tick_n(step, 1, clock=robot.clock, dt=DT)[0].status
    assert status is (S if passes else R)
    if not passes:
        assert f"not confirmed: the TCP is {readout} from the target" in robot.operator.prompts[-1]


def test_the_live_distance_follows_the_arm_while_the_step_waits() -> None:
    robot = make_robot(confirm_after=None)
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    setup(step, **robot.setup_kwargs(Planner(load_scene())))
    tick_n(step, 2, clock=robot.clock, dt=DT)
    assert step.target is not None
    far = step.feedback_message
    robot.arm.place(step.target)
    tick_n(step, 1, clock=robot.clock, dt=DT)
    assert far != step.feedback_message
    assert step.feedback_message.endswith("(now 0.0 mm and 0.0 deg from the target)")


@pytest.mark.parametrize("bad", [(0.0, 0.1), (0.002,), (float("nan"), 0.1), "2 mm"])
def test_the_operator_tolerance_is_checked(bad: Any) -> None:
    robot = make_robot()
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    with pytest.raises(ConfigError, match=r"ToPregrasp\.setup\(operator_tolerance=\.\.\.\)"):
        setup(step, **{**robot.setup_kwargs(Planner(load_scene())), "operator_tolerance": bad})


def test_an_operator_steps_target_outside_the_workspace_is_refused_at_preflight() -> None:
    xml = """<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">
      <Sequence name="Main"><MoveTo name="Far" target="0.9,0.0,0.2"/></Sequence>
    </BehaviorTree></root>"""
    assert isinstance(load_tree(xml, Planner(load_scene()), manual=True).children[0], OperatorStep)
    with pytest.raises(
        SafetyLimitError,
        match=r"Far: .*move_to.waypoint\[0\]: expected a position inside the workspace",
    ):
        sim_runner(
            tree=load_tree(xml, Planner(load_scene()), manual=True),
            manual=True,
            operator=AutoOperator(),
        )


def test_the_manual_routine_succeeds_with_the_simulated_person() -> None:
    runner, _ = sim_runner(task="tube-routine", seed=0, manual=True, operator=AutoOperator())
    result = runner.run()
    assert result.outcome == "success", result.reasons
    assert len(runner.operator.prompts) == 9  # type: ignore[union-attr]
    assert len(runner.hands.paths) == 9  # type: ignore[union-attr]
    assert result.extra["operator_wait_s"] == 0.0  # auto: nobody waited


def test_a_sensing_slide_watches_its_condition_while_the_person_moves(tmp_path: Path) -> None:
    """tube-routine-sensed with the slide to the wrap in SC: the person's slide drags the
    tube, and the leaf, not replaced, feels it and stops the person (Sec. V-C, by hand)."""
    text = task_file("tube-routine-sensed").read_text(encoding="utf-8")
    at = text.index('mode="LC"')  # the first LC step: the slide to the wrap
    path = tmp_path / "swapped.xml"
    path.write_text(text[:at] + 'mode="SC"' + text[at + 9 :], encoding="utf-8")
    runner, _ = sim_runner(tree_file=path, manual=True, operator=AutoOperator())
    result = runner.run()
    assert result.outcome == "failure"
    text = " ".join(result.reasons)
    assert "operator's motion:" in text and "pull changed by" in text, result.reasons
    travel = re.search(r"after (\d+\.\d) mm", text)
    assert travel is not None and float(travel.group(1)) < 40.0
    assert "drop" not in {e.kind for e in result.verdict.events}  # type: ignore[union-attr]
