"""Capture-time stepping: each frame is paired with the finger position at its capture.

The simulator's camera latency delays every frame by 0 to 2 frame periods;
neither controller may then overshoot into overload. A control that steps
from its last command instead (the pairing removed, nothing else changed)
does, which shows the pairing alone decides.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest
from scripted_sequence import run_sequence, tube_steps

from cavs_tasks.control import FingerCommand, FrictionModeControl
from cavs_tasks.drivers.base import FINGERS, Finger, Frame, Robot
from cavs_tasks.drivers.sim import SimConfig, SimWorld
from cavs_tasks.drivers.sim.calibration import sim_calibration
from cavs_tasks.drivers.sim.config import CameraSettings
from cavs_tasks.errors import ConfigError, StaleDataError
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.runtime.friction_loop import FrameRecord, FrictionModeLoop
from cavs_tasks.runtime.positions import PositionHistory
from cavs_tasks.runtime.session import friction_loop_for, make_controller
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.scene import load_scene
from cavs_tasks.testing import FakeCameras, FakeGripper, ManualClock
from cavs_tasks.testing.fakes import FakeArm

L, R = Finger.LEFT, Finger.RIGHT
PERIOD_S = 1.0 / 30.0


class _FromLastCommand(FrictionModeControl):
    """The control with the pairing removed: every step starts from the last command."""

    def update(
        self, finger: Finger, r_img: float, position_m: float | None = None
    ) -> FingerCommand:
        return super().update(finger, r_img)


def _grasp_and_hold(
    controller: str, latency_frames: int, pairing: bool = True
) -> tuple[SimWorld, FrictionModeLoop]:
    """Grasp the tube in SC with ``latency_frames`` of camera latency; hold it 3 s."""
    config = SimConfig(camera=CameraSettings(latency_s=latency_frames * PERIOD_S))
    scene = load_scene()
    world = SimWorld(scene, config, trace=True)
    references = sim_calibration(world, RedAreaDetector())
    if pairing:
        loop = friction_loop_for(world.robot, controller, config.geometry, references)
    else:
        control = _FromLastCommand(
            make_controller(controller, config.geometry),
            world.gripper.limits,
            world.gripper.positions(),
        )
        loop = FrictionModeLoop(world.robot, control, references)
    result = run_sequence(world, loop, Planner(scene), tube_steps()[:1])
    assert result.stopped == "" or not pairing, result.stopped
    for _ in range(90):
        world.step()
        loop.step()
    return world, loop


def _peak_force_n(world: SimWorld) -> float:
    return max(max(row.force_n) for row in world.trace or [])


@pytest.mark.parametrize("controller", ["model", "eq12"])
@pytest.mark.parametrize("latency_frames", [0, 1, 2])
def test_late_frames_do_not_overshoot_into_overload(controller: str, latency_frames: int) -> None:
    world, loop = _grasp_and_hold(controller, latency_frames)
    limit = world.config.overload.force_n
    assert world.overloads == []
    assert loop.fault is None
    assert _peak_force_n(world) < limit
    assert world.tube.held


@pytest.mark.parametrize("controller", ["model", "eq12"])
def test_stepping_from_the_last_command_overshoots_on_late_frames(controller: str) -> None:
    world, _ = _grasp_and_hold(controller, 2, pairing=False)
    assert _peak_force_n(world) > world.config.overload.force_n
    assert world.overloads


def test_latency_delays_delivery_and_keeps_the_capture_stamp() -> None:
    config = SimConfig(camera=CameraSettings(latency_s=2 * PERIOD_S))
    world = SimWorld(load_scene(), config)
    world.step()  # t = 1/30: a frame captured, not yet readable
    assert world.cameras.latest(L) is None
    world.step()
    assert world.cameras.latest(L) is None
    world.step()  # t = 3/30: the frame of t = 1/30 arrives
    frame = world.cameras.latest(L)
    assert frame is not None and frame.stamp == pytest.approx(PERIOD_S) and frame.seq == 1


@pytest.mark.parametrize("bad", [-0.01, 1.0, math.nan, math.inf])
def test_bad_latency_is_refused(bad: float) -> None:
    with pytest.raises(ConfigError, match=r"camera\.latency_s"):
        CameraSettings(latency_s=bad)


# -- the position history --------------------------------------------------------------------


def test_history_interpolates_between_measurements() -> None:
    history = PositionHistory()
    history.add(1.0, {L: 0.010, R: 0.012})
    history.add(2.0, {L: 0.008, R: 0.012})
    assert history.at(L, 1.0) == 0.010
    assert history.at(L, 1.5) == pytest.approx(0.009)
    assert history.at(L, 2.0) == 0.008
    assert history.at(R, 1.25) == pytest.approx(0.012)
    assert history.at(L, 0.5) == 0.010  # older than kept: the oldest
    assert history.at(L, 2.01) is None  # not measured yet


def test_history_ignores_old_stamps_and_forgets_beyond_its_span() -> None:
    history = PositionHistory(span_s=1.0)
    history.add(1.0, {L: 0.010, R: 0.0})
    history.add(1.0, {L: 0.005, R: 0.0})  # same stamp: ignored
    history.add(0.5, {L: 0.005, R: 0.0})  # older: ignored
    assert history.at(L, 1.0) == 0.010
    history.add(3.0, {L: 0.004, R: 0.0})  # 1.0 is now 2 s behind: dropped
    assert history.at(L, 1.0) == 0.004


# -- the loop waits for a position measured after the frame ----------------------------------


class _StampedGripper(FakeGripper):
    """A gripper whose positions carry the stamp of their measurement (as over ROS 2)."""

    def __init__(self) -> None:
        super().__init__()
        self.measured: tuple[float, Mapping[Finger, float]] | None = None

    def stamped_positions(self) -> tuple[float, Mapping[Finger, float]]:
        if self.measured is None:
            raise StaleDataError("finger_states", "a finger state", "none yet")
        return self.measured


class _OneFrameCameras(FakeCameras):
    def __init__(self, image: np.ndarray) -> None:
        super().__init__()
        self._image = image
        self.frame: Frame | None = None

    def latest(self, finger: Finger) -> Frame | None:
        return self.frame


def test_a_frame_newer_than_every_measured_position_waits_for_one() -> None:
    image = np.zeros((8, 8, 3), dtype=np.uint8)
    clock = ManualClock()
    gripper = _StampedGripper()
    cameras = _OneFrameCameras(image)
    robot = Robot(arm=FakeArm(), gripper=gripper, cameras=cameras, clock=clock)
    loop = friction_loop_for(robot, "eq12", SimConfig().geometry, {f: 1.0 for f in FINGERS})
    records: list[FrameRecord] = []
    loop.on_frame = records.append
    start = dict(gripper.positions())
    loop.set_target(FrictionMode.SC)
    gripper.measured = (0.9, start)
    clock.advance(1.0)
    cameras.frame = Frame(image=image, stamp=1.0, seq=1)  # captured at 1.0 s
    loop.step()
    assert records == [] and loop.frames_used == 0  # the newest position is from 0.9 s
    gripper.measured = (1.1, {f: p - 0.001 for f, p in start.items()})
    loop.step()
    assert [r.stamp for r in records] == [1.0, 1.0]  # both fingers, once each
    # Paired with the position at 1.0 s, halfway between the two measurements.
    assert records[0].position_m == pytest.approx(start[L] - 0.0005)
    assert records[0].command_m == pytest.approx(start[L] - 0.0005 - 0.0005)  # eq. (12) closes
    assert loop.fault is None


def test_a_kept_frame_is_used_when_a_newer_one_overtakes_it() -> None:
    # Positions lag the frames by a frame period: each frame is overtaken before its
    # position arrives. The kept frame is used then, so the loop is late, not starved.
    image = np.zeros((8, 8, 3), dtype=np.uint8)
    clock = ManualClock()
    gripper = _StampedGripper()
    cameras = _OneFrameCameras(image)
    robot = Robot(arm=FakeArm(), gripper=gripper, cameras=cameras, clock=clock)
    loop = friction_loop_for(robot, "eq12", SimConfig().geometry, {f: 1.0 for f in FINGERS})
    records: list[FrameRecord] = []
    loop.on_frame = records.append
    start = dict(gripper.positions())
    loop.set_target(FrictionMode.SC)
    for k in range(1, 5):
        clock.advance(PERIOD_S)
        cameras.frame = Frame(image=image, stamp=k * PERIOD_S, seq=k)
        gripper.measured = ((k - 0.5) * PERIOD_S, start)  # always half a period behind
        loop.step()
    # Steps 2-4 each use the frame of the step before: frames 1-3, one step late.
    assert sorted({r.stamp for r in records}) == pytest.approx([PERIOD_S * k for k in (1, 2, 3)])
    assert loop.frames_used == 6 and loop.frames_skipped == 0 and loop.fault is None  # 3 a finger
