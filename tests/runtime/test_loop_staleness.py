"""The friction loop's staleness rules: a late frame is held, a silent or backed-up camera stops.

Each test drives a real :class:`FrictionModeLoop` (eq. (12) controller, the real red-area
detector) over the testing kit's gripper and clock, with a camera whose frames and stamps the
test chooses. The rules (``LoopSettings``): a new frame older than ``late_after_s`` is
measured but not stepped on; no new frame for ``stale_after_s`` stops the loop; frames that
keep arriving but older than ``max_age_s`` stop it too.
"""

from __future__ import annotations

import numpy as np
import pytest

from cavs_tasks.drivers.base import FINGERS, Finger, Frame, Robot
from cavs_tasks.errors import ConfigError, FrameError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.runtime.friction_loop import FrictionModeLoop, LoopSettings
from cavs_tasks.runtime.session import friction_loop_for
from cavs_tasks.testing import FakeArm, FakeGripper, ManualClock

REFERENCE_PX = 400.0
"""The SC reference red area of both fingers, px: a 20 x 20 red square is r_img 1.0."""


class ChosenFrames:
    """Fingertip cameras whose newest frame (image and stamp) the test sets."""

    rate_hz = 30.0

    def __init__(self) -> None:
        self.frames: dict[Finger, Frame] = {}
        self._seq = 0

    def show(self, red_px: int, stamp: float) -> None:
        """Both cameras: a frame with a ``red_px``-pixel red block, taken at ``stamp``."""
        self._seq += 1
        image = np.zeros((40, 40, 3), dtype=np.uint8)
        image.reshape(-1, 3)[:red_px] = (0, 0, 255)  # bgr red, row by row
        for f in FINGERS:
            self.frames[f] = Frame(image=image, stamp=stamp, seq=self._seq)

    def measured(self, red_px: float, stamp: float) -> None:
        """Both cameras: a frame measured at the camera, ``red_px`` of red, taken at ``stamp``."""
        self._seq += 1
        for f in FINGERS:
            self.frames[f] = Frame(image=None, stamp=stamp, seq=self._seq, red_area_px=red_px)

    def latest(self, finger: Finger) -> Frame | None:
        return self.frames.get(finger)


def make_loop(
    settings: LoopSettings | None = None,
) -> tuple[FrictionModeLoop, ChosenFrames, FakeGripper, ManualClock]:
    clock = ManualClock(start=1.0)
    cameras = ChosenFrames()
    gripper = FakeGripper()
    robot = Robot(arm=FakeArm(), gripper=gripper, cameras=cameras, clock=clock)
    loop = friction_loop_for(
        robot, "eq12", CavsGeometry(), {f: REFERENCE_PX for f in FINGERS}, settings
    )
    loop.set_target(FrictionMode.SC)
    return loop, cameras, gripper, clock


def test_a_fresh_frame_is_stepped_on_and_a_late_one_is_measured_but_not() -> None:
    loop, cameras, gripper, clock = make_loop()
    cameras.show(200, stamp=clock.now())  # r_img 0.5, fresh: eq. (12) closes both fingers
    loop.step()
    assert len(gripper.commands) == 1 and loop.frames_late == 0
    clock.advance(0.2)
    cameras.show(240, stamp=clock.now() - 0.14)  # 0.14 s old: late (limit 4/30 s)
    loop.step()
    assert len(gripper.commands) == 1  # held: no step on a frame that shows the past
    assert loop.frames_late == 2 and loop.fault is None  # one frame of each camera
    assert loop.state(FINGERS[0]).r_img == pytest.approx(0.6)  # measured all the same
    clock.advance(0.03)
    cameras.show(240, stamp=clock.now() - 0.13)  # 0.13 s old: not late
    loop.step()
    assert len(gripper.commands) == 2 and loop.frames_late == 2


def test_a_camera_silent_past_the_stale_limit_stops_the_loop_and_holds() -> None:
    loop, cameras, gripper, clock = make_loop()
    cameras.show(200, stamp=clock.now())
    loop.step()
    clock.advance(0.2)  # silent for exactly the limit: still running
    loop.step()
    assert loop.fault is None and gripper.holds == 0
    clock.advance(0.01)
    loop.step()
    assert loop.fault is not None
    assert loop.fault.reason == "left camera stale: no new frame for 0.21 s"
    assert gripper.holds == 1
    commands = len(gripper.commands)
    cameras.show(200, stamp=clock.now())  # frames again: the stop stands, nothing moves
    loop.step()
    assert len(gripper.commands) == commands


def test_frames_that_keep_arriving_late_are_held_not_a_silent_camera() -> None:
    # Issue 9: frames delayed past the stale limit (0.27 s here) but still arriving are
    # a backed-up stream, not a dead camera: the loop holds (no step on them) and goes on.
    loop, cameras, gripper, clock = make_loop()
    cameras.show(200, stamp=clock.now())
    loop.step()
    commands = len(gripper.commands)
    for _ in range(30):  # one second of frames, each 0.27 s old when it arrives
        clock.advance(1 / 30)
        cameras.show(200, stamp=clock.now() - 0.27)
        loop.step()
    assert loop.fault is None and gripper.holds == 0
    assert len(gripper.commands) == commands  # held: none was stepped on
    assert loop.frames_late == 60
    clock.advance(1 / 30)
    cameras.show(200, stamp=clock.now())  # fresh again: stepped on
    loop.step()
    assert len(gripper.commands) == commands + 1


def test_frames_that_arrive_over_max_age_late_stop_the_loop() -> None:
    loop, cameras, gripper, clock = make_loop()
    cameras.show(200, stamp=clock.now())
    loop.step()
    clock.advance(1 / 30)
    cameras.show(200, stamp=clock.now() - 0.99)  # under the 1 s limit: held
    loop.step()
    assert loop.fault is None
    clock.advance(1 / 30)
    cameras.show(200, stamp=clock.now() - 1.01)
    loop.step()
    assert loop.fault is not None and gripper.holds == 1
    assert loop.fault.reason == (
        "left camera stale: newest frame 1.01 s old (frames arrive, but over 1 s late)"
    )


def test_a_frame_measured_at_the_camera_steps_as_its_image_would() -> None:
    # One path in the loop: the camera's red area goes through the same from_area, the
    # loop's SC reference and the controller, so the same area gives the same step.
    commands = []
    for measured in (False, True):
        loop, cameras, gripper, clock = make_loop()
        if measured:
            cameras.measured(200.0, stamp=clock.now())
        else:
            cameras.show(200, stamp=clock.now())
        loop.step()
        assert loop.fault is None and loop.frames_used == 2
        assert loop.state(Finger.LEFT).r_img == pytest.approx(0.5)
        commands.append(gripper.commands)
    assert commands[0] == commands[1] and len(commands[0]) == 1


@pytest.mark.parametrize("area", [float("nan"), -1.0, float("inf")])
def test_a_bad_camera_area_stops_the_loop_by_name_and_holds(area: float) -> None:
    loop, cameras, gripper, clock = make_loop()
    cameras.measured(200.0, stamp=clock.now())
    loop.step()
    commands = len(gripper.commands)
    clock.advance(1 / 30)
    cameras.measured(area, stamp=clock.now())
    loop.step()  # never a crash
    assert loop.fault is not None and gripper.holds == 1
    assert loop.fault.reason.startswith("left camera frame refused: red_area_px")
    assert len(gripper.commands) == commands  # held where they were, not opened


def test_an_image_the_detector_refuses_stops_the_loop_by_name_and_holds() -> None:
    loop, cameras, gripper, clock = make_loop()
    cameras.show(200, stamp=clock.now())
    loop.step()
    clock.advance(1 / 30)
    image = np.zeros((40, 40, 4), dtype=np.uint8)  # four channels: not BGR
    cameras.frames = {f: Frame(image=image, stamp=clock.now(), seq=9) for f in FINGERS}
    loop.step()  # never a crash
    assert loop.fault is not None and gripper.holds == 1
    assert loop.fault.reason.startswith("left camera frame refused: frame.")


def test_a_frame_holds_an_image_or_a_red_area() -> None:
    with pytest.raises(FrameError, match="frame"):
        Frame(image=None, stamp=0.0, seq=1)


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        ({"max_age_s": 0.1}, "loop.max_age_s"),
        ({"max_age_s": float("inf")}, "loop.max_age_s"),
        ({"late_after_s": 0.0}, "loop.late_after_s"),
        ({"stale_after_s": float("nan")}, "loop.stale_after_s"),
        ({"late_after_s": 0.3, "stale_after_s": 0.2}, "loop.late_after_s"),
    ],
)
def test_bad_staleness_settings_name_their_field(settings: dict[str, float], field: str) -> None:
    with pytest.raises(ConfigError) as caught:
        LoopSettings(**settings)
    assert caught.value.field == field
