"""Operator mode over ROS 2 (Sec. V-C): sim-node's simulated person moves the arm.

The client's operator steps announce their motions; ``sim-node --operator-hands``
has the planar simulator's person (the same seeded placement error and one
correction) move sim-node's arm there, and reports when it lets go; the client
(``operator_auto``) confirms then, and the step's distance gate decides. The runs
go over real DDS against a real sim-node process, in sim time at the robot's pace
(``--sim-time --time-scale 1``, as the end-to-end test in test_ros2_sim_node.py,
which says why).
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from geometry_msgs.msg import PoseStamped
from ros2_helpers import isolate_domain, observer, record, sim_node, wait_for, write_config
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

from cavs_tasks.behaviours import MoveTo, OperatorStep
from cavs_tasks.drivers.base import Pose
from cavs_tasks.drivers.ros2.config import load_config
from cavs_tasks.drivers.ros2.operator_targets import (
    ANNOUNCEMENT_QOS,
    PersonOperator,
    Ros2OperatorTargets,
)
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.drivers.ros2.services import TriggerOperator
from cavs_tasks.drivers.sim.hand_motion import PersonSettings
from cavs_tasks.drivers.sim.person import AutoOperator
from cavs_tasks.errors import ConfigError, StaleDataError
from cavs_tasks.nodes.commands import add_sim_node_arguments
from cavs_tasks.nodes.sim_node import main as sim_node_main
from cavs_tasks.nodes.sim_node import options_from_args
from cavs_tasks.runtime.runner import RunSettings
from cavs_tasks.runtime.session import ros2_runner, sim_runner
from cavs_tasks.testing.clock import ManualClock

DISTANCE = re.compile(r"(\d+\.\d+) mm and (\d+\.\d+) deg from the target")


@pytest.fixture
def _domain(monkeypatch: pytest.MonkeyPatch) -> int:
    return isolate_domain(monkeypatch)


def _sim_node_args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_sim_node_arguments(parser)
    return parser.parse_args(list(argv))


# -- sim-node's person options, and the auto operator (no DDS) ----------------------------


def test_sim_node_gives_its_person_the_asked_error_and_correction() -> None:
    assert options_from_args(_sim_node_args()).person is None
    person = options_from_args(
        _sim_node_args("--operator-hands", "--person-error-scale", "2", "--person-residual", "1")
    ).person
    assert person == PersonSettings(correction_residual=1.0).scaled(2.0)
    assert options_from_args(_sim_node_args("--operator-hands")).person == PersonSettings()


@pytest.mark.parametrize("flag", ["--person-residual", "--person-error-scale"])
def test_a_person_option_without_the_hands_exits_2_naming_it(
    flag: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert sim_node_main([flag, "1"]) == 2
    assert f"{flag}: expected --operator-hands as well" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("flag", "value"), [("--person-residual", "1.5"), ("--person-error-scale", "-1")]
)
def test_a_person_option_out_of_range_is_refused_by_the_parser(
    flag: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_:
        sim_node_main(["--operator-hands", flag, value])
    assert exit_.value.code == 2
    assert flag in capsys.readouterr().err


class _Targets:
    pending = False


def test_the_auto_operator_confirms_an_announced_step_only_through_the_trigger() -> None:
    trigger, targets = TriggerOperator(), _Targets()
    operator = PersonOperator(trigger, targets)  # type: ignore[arg-type]
    operator.request("move")
    assert operator.confirmed()  # nothing announced: nothing for the person to do
    targets.pending = True
    assert not operator.confirmed()  # announced: wait for the person to let go
    assert trigger.confirm()[0]
    assert operator.confirmed()
    operator.request("move -- not confirmed")  # a refusal asks again
    assert not operator.confirmed()


def test_operator_auto_without_manual_is_refused_naming_it() -> None:
    with pytest.raises(ConfigError, match="operator_auto: expected manual as well"):
        ros2_runner(operator_auto=True)


@pytest.mark.ros2
@pytest.mark.usefixtures("_domain")
def test_with_no_simulated_person_the_auto_operator_refuses_to_start_naming_the_topic() -> None:
    # sim-node without --operator-hands (or a real robot): nobody would ever let go
    config = load_config(None)
    with observer("cavs_test_client") as session:
        targets = Ros2OperatorTargets(
            session,
            ManualClock(),
            config.topics.operator_target,
            config.topics.operator_done,
            config.base_frame,
            config.arm.max_angular_speed_rad_s,
            qos_profile("reliable"),
            TriggerOperator(),
            auto_confirm=True,
        )
        with pytest.raises(StaleDataError, match=r"/cavs_sim/person/done: expected a simulated"):
            targets.wait_for_person(0.3)


@pytest.mark.ros2
@pytest.mark.usefixtures("_domain")
def test_a_person_that_matches_late_still_gets_the_standing_motion() -> None:
    # Announcements are latched: a person (or viewer) that joins after the step asked
    # still sees what to do; a volatile subscriber would not.
    config = load_config(None)
    topic = config.topics.operator_target
    with observer("cavs_test_client") as client, observer("cavs_test_person") as person:
        targets = Ros2OperatorTargets(
            client,
            ManualClock(),
            topic,
            config.topics.operator_done,
            config.base_frame,
            config.arm.max_angular_speed_rad_s,
            qos_profile("reliable"),
            TriggerOperator(),
            auto_confirm=False,
        )
        start = Pose((0.4, 0.0, 0.3), (1.0, 0.0, 0.0, 0.0))
        targets.announce(start, [Pose((0.4, 0.05, 0.3), start.orientation)], 0.05)
        late: list[MultiDOFJointTrajectory] = []
        person.node.create_subscription(
            MultiDOFJointTrajectory, topic, late.append, ANNOUNCEMENT_QOS
        )
        assert wait_for(lambda: bool(late), 10.0)
        assert late[0].points[-1].transforms[0].translation.y == pytest.approx(0.05)


# -- over DDS, against sim-node ----------------------------------------------------------


def _config(tmp_path: Path) -> Path:
    return write_config(tmp_path / "ros.yaml", {"clock": {"use_sim_time": True}})


def _distances(text: str) -> tuple[float, float]:
    found = DISTANCE.search(text)
    assert found is not None, text
    return float(found.group(1)), float(found.group(2))


@pytest.mark.ros2
@pytest.mark.slow
@pytest.mark.timeout(300)
@pytest.mark.usefixtures("_domain")
def test_the_routine_in_operator_mode_succeeds_over_ros2_moved_by_sim_nodes_person(
    tmp_path: Path,
) -> None:
    cfg = _config(tmp_path)
    topics = load_config(str(cfg)).topics
    # The planar simulator's person, same seed: where each of its motions ended.
    planar, _ = sim_runner(task="tube-routine", seed=0, manual=True, operator=AutoOperator())
    assert planar.run().outcome == "success"
    planar_ends = [_distances(s.feedback_message) for s in planar.operator_steps]
    with (
        sim_node(
            tmp_path, "--sim-time", "--time-scale", "1", "--config", str(cfg), "--operator-hands"
        ) as sim,
        observer() as peer,
    ):
        commands = record(peer, JointTrajectory, topics.joint_trajectory)
        targets = record(peer, PoseStamped, topics.cartesian_target)
        # As a viewer subscribes: latched, so it gets the standing motion however late
        # the client's writer matches it. A volatile reader missed one of the 9 twice in
        # about 15 runs: what a writer sends before it has matched a reader never
        # reaches a volatile one.
        announced = record(
            peer, MultiDOFJointTrajectory, topics.operator_target, qos=ANNOUNCEMENT_QOS
        )
        done = record(peer, Header, topics.operator_done)
        wall0 = time.monotonic()
        runner, backend = ros2_runner(config_file=str(cfg), manual=True, operator_auto=True)
        try:
            assert wait_for(lambda: done.subscription.get_publisher_count() > 0, 10.0)
            result = runner.run()
        finally:
            backend.close()
        wall = time.monotonic() - wall0
        assert sim.terminate() == 0
    assert "Traceback" not in sim.output()
    print(
        f"\noperator mode over ROS 2: {result.outcome} in {result.sim_time_s:.1f} s sim, "
        f"{wall:.1f} s wall with start-up; operator waits {result.extra['operator_wait_s']} s"
    )
    assert result.outcome == "success", result.reasons
    ends = [_distances(s.feedback_message) for s in runner.operator_steps]
    print(f"ends (mm, deg) {ends}, on the planar simulator {planar_ends}")
    assert result.verdict is not None and result.verdict.success
    assert result.verdict.refused_commands == 0
    # The person moved the arm, the client never did.
    assert commands.all() == [] and targets.all() == []
    # 9 motions announced, and 9 let-gos, each confirming the motion then standing.
    assert backend.operator_targets.announced == len(runner.operator_steps) == 9
    assert backend.operator_targets.confirmations == 9
    motions = [m for m in announced.all() if m.points]
    assert [(h.stamp.sec, h.stamp.nanosec) for h in done.all()] == [
        (m.header.stamp.sec, m.header.stamp.nanosec) for m in motions
    ]
    assert len(motions) == 9
    # Each step passed its gate where the same seeded person with its correction left
    # the arm on the planar simulator (the readout's 0.01 mm and 0.01 deg).
    for (d, a), (pd, pa) in zip(ends, planar_ends, strict=True):
        assert d <= 2.0 and a <= 3.0
        assert d == pytest.approx(pd, abs=0.011) and a == pytest.approx(pa, abs=0.011)


@pytest.mark.ros2
@pytest.mark.slow
@pytest.mark.timeout(200)
@pytest.mark.usefixtures("_domain")
def test_without_the_correction_the_gate_alone_refuses_and_says_how_far_off(
    tmp_path: Path,
) -> None:
    # Seed 0's first stroke ends 2.6 mm and 3.2 deg off: beyond both bounds of the
    # 2 mm and 3 deg tolerance; with no correction the person lets go there.
    cfg = _config(tmp_path)
    uncorrected = PersonSettings(correction_residual=1.0)
    step = OperatorStep(motion=MoveTo("pregrasp", name="ToPregrasp"))
    planar, _ = sim_runner(tree=step, manual=True, operator=AutoOperator(), person=uncorrected)
    planar.run()
    d, a = _distances(step.feedback_message)
    assert d > 2.0 and a > 3.0
    with sim_node(
        tmp_path,
        "--sim-time",
        "--time-scale",
        "1",
        "--config",
        str(cfg),
        "--operator-hands",
        "--person-residual",
        "1",
    ) as sim:
        runner, backend = ros2_runner(
            config_file=str(cfg),
            manual=True,
            operator_auto=True,
            settings=RunSettings(operator_timeout_s=6.0),
        )
        try:
            result = runner.run()
            refusal = backend.operator.pending
            confirmations = backend.operator_targets.confirmations
        finally:
            backend.close()
        assert sim.terminate() == 0
    assert result.outcome == "failure"
    assert any(
        "ToPregrasp" in r and "no confirmation within the operator timeout of 6 s" in r
        for r in result.reasons
    ), result.reasons
    assert confirmations == 1  # the person let go once; the gate refused that confirmation
    assert refusal is not None
    assert (
        f"-- not confirmed: the TCP is {d:.1f} mm and {a:.1f} deg from the target, beyond the "
        "tolerance of 2 mm and 3 deg; move closer, then confirm again"
    ) in refusal
