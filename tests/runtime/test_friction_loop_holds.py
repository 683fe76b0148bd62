"""The friction loop's safety holds, each decided alone: overload, lost contact, stale frames,
a refused command. Real loop, controller, sensor and detector; fake cameras serve a chosen
red area (r_img = red px / the SC reference), a fake gripper stands for the robot's."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from cavs_tasks.control import BangBangController, FrictionModeControl
from cavs_tasks.drivers.base import FINGERS, Finger, FingerLimits, Robot
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.limits import DEFAULT_OVERLOAD
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.runtime.friction_loop import FrictionModeLoop
from cavs_tasks.runtime.session import friction_loop_for
from cavs_tasks.testing import FakeArm, FakeCameras, FakeGripper, ManualClock

L, R = Finger.LEFT, Finger.RIGHT
REFERENCE_PX = 1000  # the SC reference of both fingers: r_img = red px / 1000
PERIOD_S = 1 / 30
LIMIT = DEFAULT_OVERLOAD.hold_r_img  # the one overload limit: Fig. 3's 2.0 N, r_img 1.114


class Rig:
    """A robot of fakes whose cameras serve chosen red areas, and the real loop over it."""

    def __init__(
        self,
        red_px: Mapping[Finger, int],
        loop: FrictionModeLoop | None = None,
        limits: FingerLimits | None = None,
        start_m: float = 0.006,
    ) -> None:
        self.clock = ManualClock()
        self.cameras = FakeCameras(shape=(40, 50), red_px=red_px)
        self.gripper = FakeGripper(
            positions=dict.fromkeys(FINGERS, start_m),
            limits=dict.fromkeys(FINGERS, limits) if limits else None,
        )
        self.robot = Robot(FakeArm(), self.gripper, self.cameras, self.clock)
        self.loop = loop or friction_loop_for(
            self.robot, "eq12", CavsGeometry(), dict.fromkeys(FINGERS, float(REFERENCE_PX))
        )

    def frames(self, n: int = 1) -> None:
        """``n`` camera periods: a frame per (unpaused) camera, then a loop step."""
        for _ in range(n):
            self.cameras.step(self.clock.now())
            self.loop.step()
            self.clock.advance(PERIOD_S)

    def commanded(self, finger: Finger) -> list[float]:
        return [c[finger] for c in self.gripper.commands if finger in c]


def test_the_loop_steps_both_fingers_toward_the_target_when_all_is_well() -> None:
    rig = Rig({L: 300, R: 300})  # r_img 0.30, below SC: both fingers close
    rig.loop.set_target(FrictionMode.SC)
    rig.frames(5)
    assert rig.loop.fault is None
    for f in FINGERS:
        assert rig.loop.state(f).r_img == pytest.approx(0.30)
        assert rig.loop.state(f).contact
        closes = rig.commanded(f)
        assert len(closes) == 5 and closes == sorted(closes, reverse=True)  # closing, each frame


def test_overload_holds_both_fingers_and_reports_the_finger() -> None:
    over = int(REFERENCE_PX * (LIMIT + 0.01))  # r_img just past the overload limit
    rig = Rig({L: 300, R: over})
    rig.loop.set_target(FrictionMode.SC)
    before = rig.gripper.positions()
    rig.frames(4)
    fault = rig.loop.fault
    assert fault is not None and fault.finger is R and "overload" in fault.reason
    assert rig.gripper.holds >= 1
    assert rig.gripper.positions() == before  # held: not opened, not closed
    assert all(rig.loop.state(f).target is None for f in FINGERS)
    assert rig.loop.state(R).r_img == pytest.approx(int(REFERENCE_PX * (LIMIT + 0.01)) / 1000)


def test_r_img_at_the_edge_of_the_range_is_not_overload() -> None:
    rig = Rig({L: 300, R: int(REFERENCE_PX * LIMIT)})  # r_img at the limit (1.114), not above
    rig.loop.set_target(FrictionMode.SC)
    rig.frames(3)
    assert rig.loop.fault is None


def test_lost_contact_holds_that_finger_only_and_never_closes_on_nothing() -> None:
    rig = Rig({L: 300, R: 300})
    rig.loop.set_target(FrictionMode.SC)
    rig.frames(3)
    left_before = len(rig.commanded(L))
    rig.cameras.serve(L, 0)  # the tube left the left finger: r_img 0
    rig.frames(5)
    assert rig.loop.fault is None  # not a fault: the run goes on
    assert not rig.loop.state(L).contact
    assert len(rig.commanded(L)) == left_before  # no command to the left finger since
    assert len(rig.commanded(R)) == 8  # the right finger kept stepping
    assert rig.loop.state(L).target is None and rig.loop.state(R).target is FrictionMode.SC


def test_a_new_target_lets_a_finger_that_lost_contact_close_again() -> None:
    rig = Rig({L: 300, R: 300})
    rig.loop.set_target(FrictionMode.SC)
    rig.frames(2)
    rig.cameras.serve(L, 0)
    rig.frames(2)
    held = len(rig.commanded(L))
    rig.loop.set_target(FrictionMode.SC)  # a new grasp
    rig.frames(2)
    assert len(rig.commanded(L)) == held + 2


def test_a_finger_never_in_contact_is_not_held_for_lost_contact() -> None:
    rig = Rig({L: 0, R: 300})  # the left finger has not reached the tube yet: it closes
    rig.loop.set_target(FrictionMode.SC)
    rig.frames(3)
    assert len(rig.commanded(L)) == 3


def test_stale_frames_hold_the_fingers_and_never_open_them() -> None:
    rig = Rig({L: 300, R: 300})
    rig.loop.set_target(FrictionMode.SC)
    rig.frames(3)
    rig.cameras.paused.add(R)  # the right camera delivers nothing more
    stale_after = rig.loop.settings.stale_after_s
    periods = int(stale_after / PERIOD_S)  # frames while the newest is not yet stale
    rig.frames(periods)
    assert rig.loop.fault is None
    held_at = rig.gripper.positions()
    rig.frames(2)
    fault = rig.loop.fault
    assert fault is not None and fault.finger is R and "stale" in fault.reason
    assert rig.gripper.holds >= 1
    assert rig.gripper.positions() == held_at
    commands = len(rig.gripper.commands)
    rig.frames(5)  # nothing is commanded after the fault, though the left camera is fresh
    assert len(rig.gripper.commands) == commands


def test_no_frame_at_all_is_stale_after_the_limit() -> None:
    rig = Rig({L: 300, R: 300})
    rig.cameras.paused.update(FINGERS)
    rig.frames(int(rig.loop.settings.stale_after_s / PERIOD_S) + 2)
    fault = rig.loop.fault
    assert fault is not None and "no frame yet" in fault.reason
    assert rig.gripper.commands == []


def test_a_refused_finger_command_faults_the_loop_and_holds() -> None:
    # The controller's travel is wider than the gripper's limits (a configuration
    # mismatch): its first closing step falls below the gripper's 0 m and is refused.
    clock = ManualClock()
    gripper = FakeGripper(
        positions=dict.fromkeys(FINGERS, 0.0),
        limits=dict.fromkeys(FINGERS, FingerLimits(0.0, 0.015)),
    )
    cameras = FakeCameras(shape=(40, 50), red_px={L: 300, R: 300})
    robot = Robot(FakeArm(), gripper, cameras, clock)
    control = FrictionModeControl(
        BangBangController(), FingerLimits(-0.005, 0.020), dict.fromkeys(FINGERS, 0.0)
    )
    loop = FrictionModeLoop(robot, control, dict.fromkeys(FINGERS, float(REFERENCE_PX)))
    loop.set_target(FrictionMode.SC)
    cameras.step(clock.now())
    loop.step()
    fault = loop.fault
    assert fault is not None and "finger command refused" in fault.reason
    assert gripper.commands == []  # nothing moved
    assert gripper.holds >= 1
    assert gripper.positions() == dict.fromkeys(FINGERS, 0.0)
