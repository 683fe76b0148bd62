"""The whole ROS 2 path over real DDS, against ``sim-node`` running as another process.

Each test has its own domain and its own sim-node, always ended by its fixture. Most
use sim-node's ``--time-scale 2`` (sim time on /clock) to keep the module short; the
fault test also runs in real time on the system clock. A faster scale shrinks every
wall-time margin by the same factor (a frame is stale after 0.2 s of sim time: 0.1 s
of wall time at scale 2). The whole routine end to end runs in sim time at the robot's
pace (``--sim-time --time-scale 1``): at scale 2, under load, frames reached the
client up to 0.3 s of sim time late (``benchmarks/bench_frame_gaps.py``, README), so
the test measured the machine's load rather than the robot path.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
import pytest

pytest.importorskip("rclpy")

from mcap_check import expected_topics, read_all
from ros2_helpers import (
    FaultWatch,
    clean_zombie_shared_memory,
    isolate_domain,
    observer,
    record,
    sim_node,
    wait_for,
    write_config,
)
from std_msgs.msg import Float64, Float64MultiArray, String
from trajectory_msgs.msg import JointTrajectory

from cavs_tasks.drivers.base import FINGERS, MotionState, Pose
from cavs_tasks.drivers.ros2.backend import Ros2Backend
from cavs_tasks.drivers.ros2.config import load_config
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.errors import StaleDataError
from cavs_tasks.model import DEFAULT_OVERLOAD
from cavs_tasks.recording import RecordingOptions
from cavs_tasks.runtime.session import ros2_runner
from cavs_tasks.task.scene import load_scene

pytestmark = [pytest.mark.ros2, pytest.mark.slow, pytest.mark.timeout(150)]

SCALE = "2"
"""sim-node's time scale for these tests (sim seconds per wall second)."""


@pytest.fixture(autouse=True)
def _domain(monkeypatch: pytest.MonkeyPatch) -> int:
    return isolate_domain(monkeypatch)


def config_file(tmp_path: Path, sim_time: bool, **settings: Any) -> Path:
    return write_config(tmp_path / "ros.yaml", {"clock": {"use_sim_time": sim_time}, **settings})


def test_the_tube_routine_succeeds_end_to_end_over_ros2(tmp_path: Path) -> None:
    cfg = config_file(tmp_path, True)
    with (
        sim_node(tmp_path, "--sim-time", "--time-scale", "1", "--config", str(cfg)) as sim,
        observer() as peer,
    ):
        r_img = record(peer, Float64, "/fingertip/left/r_img", depth=5000)
        modes = record(peer, String, "/fingertip/right/friction_mode")
        trees = record(peer, String, "/cavs_tasks/tree", depth=1000)
        wall0 = time.monotonic()
        run_dir = tmp_path / "run"
        runner, backend = ros2_runner(
            config_file=str(cfg),
            record=True,
            recording=RecordingOptions(),
            run_dir=run_dir,
        )
        try:
            result = runner.run()
            stats = {f: backend.cameras.stats(f) for f in FINGERS}
        finally:
            backend.close()
        wall = time.monotonic() - wall0
        assert sim.terminate() == 0  # SIGTERM: a clean exit
    assert "Traceback" not in sim.output()
    print(
        f"\nend to end: {result.outcome} in {result.sim_time_s:.1f} s sim, "
        f"{result.wall_time_s:.1f} s wall run, {wall:.1f} s wall with start-up; "
        f"{result.frames} frames used, {runner.loop.frames_skipped} skipped; accepted "
        + ", ".join(f"{f.value} {s.accepted}" for f, s in stats.items())
    )
    assert result.outcome == "success", result.reasons
    assert result.verdict is not None and result.verdict.success
    assert result.verdict.wrap_deg >= 120.0
    assert result.verdict.refused_commands == 0
    assert result.tree_status == "SUCCESS"
    assert result.stopped == ""
    # The loop used most frames (keep-last-1: the rest were overtaken, never queued).
    sent = 2 * 30.0 * result.sim_time_s
    assert result.frames > 0.5 * sent
    # Published for other nodes: r_img per frame, the modes the routine went through, the tree.
    values = [m.data for m in r_img.all()]
    assert len(values) > 100
    assert all(0.0 <= v <= 1.5 for v in values)
    assert max(values) > 0.9 and min(values) < 0.5
    seen = [m.data for m in modes.all()]
    assert "SC" in seen and "LC" in seen[seen.index("SC") :]
    snapshots = [m.data for m in trees.all()]
    assert len(snapshots) > 5
    assert "TubeRoutine" in snapshots[-1]
    assert runner.recorder is not None
    # The same recording as on the simulator, of what the robot published.
    runner.recorder.write(run_dir, result.summary())
    schemas, messages, metadata = read_all(run_dir / "run.mcap")
    expected = expected_topics("jpeg")  # the wrench too: sim-node publishes its sensor
    assert {t: schemas.get(t) for t in expected} == expected
    assert all(messages.get(t) for t in expected), sorted(set(expected) - set(messages))
    assert len(messages["/fingertip/left/image_raw/compressed"]) > 0.5 * 30.0 * result.sim_time_s
    assert "cavs_tasks.summary" in metadata


@pytest.mark.timeout(200)
def test_the_closed_routine_succeeds_over_ros2_with_the_wrist_wrench(tmp_path: Path) -> None:
    # TareWrist, the pull-limited slides, PullReaction and HookWithSearch read the
    # WrenchStamped that sim-node publishes for its simulated wrist sensor.
    cfg = config_file(tmp_path, True)
    with sim_node(tmp_path, "--sim-time", "--time-scale", "1", "--config", str(cfg)) as sim:
        runner, backend = ros2_runner(task="tube-routine-closed", config_file=str(cfg))
        try:
            assert backend.robot.wrench is not None
            result = runner.run()
        finally:
            backend.close()
        assert sim.terminate() == 0
    assert result.outcome == "success", result.reasons
    assert result.verdict is not None and result.verdict.success
    kinds = [e.kind for e in result.verdict.events]
    assert kinds.count("hook_b_on") == 1 and "hook_b_off" not in kinds


@pytest.mark.timeout(200)
def test_frames_two_periods_late_over_dds_neither_overload_nor_stop_the_loop(
    tmp_path: Path,
) -> None:
    # Issue 16, item 2: sim-node publishes each frame 67 ms (two camera periods) after its
    # capture, stamped with the capture, on top of DDS's own delay. The loop steps each
    # frame from the finger position at its capture, so the dead-beat SC steps land where
    # r_img will be, not past it: the task succeeds with no overload stop.
    cfg = config_file(tmp_path, True)
    latency = 2 / 30.0
    with (
        sim_node(
            tmp_path,
            "--sim-time",
            "--time-scale",
            "1",
            "--config",
            str(cfg),
            "--camera-latency",
            f"{latency:.4f}",
        ) as sim,
        observer() as peer,
    ):
        r_img = {
            f: record(peer, Float64, f"/fingertip/{f.value}/r_img", depth=5000) for f in FINGERS
        }
        runner, backend = ros2_runner(task="slide-to-regrasp", config_file=str(cfg))
        try:
            result = runner.run()
        finally:
            backend.close()
        assert sim.terminate() == 0
    assert result.outcome == "success", result.reasons
    assert result.stopped == ""
    limit = DEFAULT_OVERLOAD.hold_r_img  # the loop stops a run above it
    peaks = {f: max(m.data for m in rec.all()) for f, rec in r_img.items()}
    print(f"\nlate frames: peak r_img {peaks}, hold limit {limit:.3f}, {result.frames} frames used")
    assert all(p < limit for p in peaks.values()), (peaks, limit)
    assert all(p > 0.9 for p in peaks.values()), peaks  # SC was reached (r_img about 1)


def test_the_loop_steps_on_red_areas_measured_by_sim_node_camera_side(tmp_path: Path) -> None:
    # Wired as a robot with camera-node: sim-node measures each frame it renders and
    # publishes its red area; the backend reads only those (cameras.measure: camera),
    # takes the SC references from /cavs_sim/calibration and never decodes an image.
    cfg = config_file(tmp_path, True, cameras={"measure": "camera"})
    args = ("--sim-time", "--time-scale", "1", "--config", str(cfg), "--camera-side")
    with sim_node(tmp_path, *args) as sim, observer() as peer:
        r_img = {
            f: record(peer, Float64, f"/fingertip/{f.value}/r_img", depth=5000) for f in FINGERS
        }
        run_dir = tmp_path / "run"
        runner, backend = ros2_runner(
            task="slide-to-regrasp",
            config_file=str(cfg),
            record=True,
            recording=RecordingOptions(),
            run_dir=run_dir,
        )
        try:
            assert backend.cameras.topic(FINGERS[0]) == "/fingertip/left/red_area"
            result = runner.run()
            frames = {f: backend.cameras.latest(f) for f in FINGERS}
        finally:
            backend.close()
        assert sim.terminate() == 0
    assert "Traceback" not in sim.output()
    assert result.outcome == "success", result.reasons
    assert result.stopped == ""
    assert all(
        f is not None and f.image is None and f.red_area_px is not None for f in frames.values()
    )
    sent = 2 * 30.0 * result.sim_time_s
    print(f"\ncamera side: {result.frames} frames used of about {sent:.0f} sent")
    assert result.frames > 0.5 * sent
    peaks = {f: max(m.data for m in rec.all()) for f, rec in r_img.items()}
    assert all(0.9 < p < DEFAULT_OVERLOAD.hold_r_img for p in peaks.values()), peaks
    # The recording holds what exists: the areas as they came, r_img and the states, no frames.
    assert runner.recorder is not None
    runner.recorder.write(run_dir, result.summary())
    schemas, messages, _ = read_all(run_dir / "run.mcap")
    assert not any("image" in t for t in messages), sorted(messages)
    assert len(messages["/fingertip/left/r_img"]) > 0.5 * 30.0 * result.sim_time_s
    for f in FINGERS:
        areas = messages[f"/fingertip/{f.value}/red_area"]
        assert schemas[f"/fingertip/{f.value}/red_area"] == "geometry_msgs/Vector3Stamped"
        assert len(areas) > 0.5 * 30.0 * result.sim_time_s
        assert all(m.vector.y >= 0.0 and math.isnan(m.vector.x) for _, m in areas)


def _running(root: py_trees.behaviour.Behaviour, name: str) -> bool:
    return any(
        n.name == name and n.status is py_trees.common.Status.RUNNING for n in root.iterate()
    )


@pytest.mark.parametrize("scale", ["1", SCALE], ids=["system-time", "sim-time"])
def test_killing_sim_node_mid_run_is_seen_within_half_a_second_and_stops_safely(
    tmp_path: Path, scale: str
) -> None:
    sim_time = scale != "1"
    cfg = config_file(tmp_path, sim_time)
    config = load_config(cfg)
    marks: dict[str, Any] = {}
    with (
        sim_node(tmp_path, "--time-scale", scale, "--config", str(cfg)) as sim,
        observer() as peer,
    ):
        fingers_sent = record(peer, Float64MultiArray, config.topics.finger_commands, 5000)
        arm_sent = record(peer, JointTrajectory, config.topics.joint_trajectory)

        def on_tick(t: float, tick: int, root: py_trees.behaviour.Behaviour) -> None:
            if "fingers" not in marks and _running(root, "Grasp/Lift"):
                marks["fingers"] = dict(backend.gripper.positions())
                watch.mark(sim.kill)  # SIGKILL, mid-motion: no goodbye on DDS
                marks["killed"] = watch.marked

        runner, backend = ros2_runner(
            config_file=str(cfg),
            on_tick=on_tick,
        )
        watch = FaultWatch(runner, threading.get_ident())
        try:
            result = runner.run()
            watch.stop()
            assert "killed" in marks, f"the run ended before Lift: {result.reasons}"
            arm_status = backend.arm.status()
            measured_joints = backend.arm.joint_positions()
            measured_fingers = dict(backend.gripper.positions())
            assert wait_for(lambda: bool(fingers_sent.since(marks["killed"])), 5.0)
            assert wait_for(lambda: bool(arm_sent.since(marks["killed"])), 5.0)
        finally:
            backend.close()
            clean_zombie_shared_memory()
    latency = watch.latency_s
    clock = "sim" if sim_time else "system"
    print(
        f"\nstale frames seen {latency * 1000:.0f} ms after SIGKILL ({clock} time), of which "
        f"{watch.withheld_s * 1000:.0f} ms the machine did not let the process run"
    )
    # Half a second of the time the process was given: a host that takes the cores away
    # for seconds (seen once in CI: 3.2 s) delays every process alike.
    assert latency - watch.withheld_s < 0.5, watch.stack
    assert result.outcome == "failure"
    assert result.stopped.split(" camera stale")[0] in ("left", "right")
    assert result.reasons[0] == f"stopped: {result.stopped}"
    assert "camera stale" in result.reasons[0]
    assert result.verdict is None  # no referee any more
    # The arm was moving (Lift) and got a protective stop: a hold at the measured joints.
    assert arm_status.state is MotionState.FAILED and arm_status.reason == "protective stop"
    hold = arm_sent.since(marks["killed"])[-1]
    assert len(hold.points) == 1
    np.testing.assert_allclose(hold.points[0].positions, measured_joints, atol=1e-12)
    # The fingers were held where they were measured, never opened.
    assert measured_fingers == marks["fingers"]  # no state arrived after the kill
    after = fingers_sent.since(marks["killed"])
    for msg in after:
        for finger, value in zip(FINGERS, msg.data, strict=True):
            assert value <= marks["fingers"][finger] + 1e-12
    assert list(after[-1].data) == [measured_fingers[f] for f in FINGERS]


def test_a_missing_camera_topic_is_named_after_the_start_up_timeout(tmp_path: Path) -> None:
    # 8 s: a new participant's discovery and first messages took over 3 s when another
    # ROS 2 run shared the machine; the test is about naming what is missing, not speed.
    cfg = config_file(tmp_path, True, startup_timeout_s=8.0)
    with (
        sim_node(tmp_path, "--time-scale", SCALE, "--config", str(cfg), "--no-camera", "right"),
        observer() as peer,
    ):
        # Time the start-up wait from a running sim-node, not from its imports.
        assert wait_for(lambda: peer.node.count_publishers("/fingertip/left/image_raw") > 0, 60.0)
        started = time.monotonic()
        with pytest.raises(StaleDataError) as caught:
            ros2_runner(
                config_file=str(cfg),
            )
        waited = time.monotonic() - started
    assert caught.value.field == "/fingertip/right/image_raw"
    assert "within 8 s" in str(caught.value)
    assert "/fingertip/right/image_raw: 0" in str(caught.value)  # no publisher at all
    assert waited >= 8.0


def test_sim_node_follows_cartesian_targets_and_survives_a_bad_finger_command(
    tmp_path: Path,
) -> None:
    cfg = config_file(tmp_path, True, arm={"command": "cartesian"})
    config = load_config(cfg)
    with (
        sim_node(tmp_path, "--time-scale", SCALE, "--config", str(cfg)) as sim,
        observer() as peer,
        Ros2Backend(config, load_scene().workspace) as backend,
    ):
        backend.wait_ready()
        arm = backend.arm
        start = arm.pose()
        x, y, z = start.position
        target = Pose((x + 0.04, y - 0.03, z - 0.02), start.orientation)
        arm.move_to(target, 0.1)
        assert wait_for(lambda: arm.status().state is not MotionState.RUNNING, 10.0)
        assert arm.status().state is MotionState.SUCCEEDED, arm.status().reason
        assert math.dist(arm.pose().position, target.position) <= config.arm.position_tolerance_m

        # A finger command beyond the travel reaches sim-node: refused and counted, no crash.
        pub = peer.node.create_publisher(
            Float64MultiArray, config.topics.finger_commands, qos_profile("reliable")
        )
        assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
        pub.publish(Float64MultiArray(data=[0.5, 0.5]))

        def refused() -> bool:
            verdict = backend.verdict()
            return verdict is not None and verdict.refused_commands == 1

        assert wait_for(refused, 10.0, poll_s=0.1)
        assert sim.process.poll() is None
        frames = backend.cameras.stats(FINGERS[0]).accepted
        assert wait_for(lambda: backend.cameras.stats(FINGERS[0]).accepted > frames + 5, 5.0)
        assert backend.gripper.positions() == {f: 0.012 for f in FINGERS}  # nothing moved
        assert sim.terminate(signal.SIGINT) == 0
    assert "refused: finger.left" in sim.output()
    assert "Traceback" not in sim.output()
