"""The friction-mode loop of Sec. V-C: camera frame -> red area -> r_img -> finger step.

Once per camera period the loop takes the newest frame of each fingertip
camera (keep-last-1: frames it missed are skipped, never queued), reads it
through that finger's :class:`~cavs_tasks.perception.sensor.FingertipSensor`
(red area over the SC reference, eq. (11): r_img = w_img / w_SCimg, and the
one contact rule), and lets
:class:`~cavs_tasks.control.FrictionModeControl` step the finger toward the
target mode the tree asked for. A frame measured at the camera (its
``red_area_px`` set, no image: ``cameras.measure: camera`` over ROS 2) skips
the detector; its area goes through the same ``from_area`` and the loop's own
SC reference. A frame the loop cannot read (an image of the wrong size, an
area that is NaN or negative) stops the loop with the reason, like a stale
camera.

Capture-time stepping: every step the loop keeps the gripper's measured
finger positions with their stamps (:class:`~cavs_tasks.runtime.positions.PositionHistory`;
a :class:`~cavs_tasks.drivers.base.StampedGripper` gives its own stamps, any
other gripper is read at the step's clock time). Each frame is paired with
the finger's position at the frame's capture, and the controller steps from
that position, so a frame taken while the finger was still moving never
counts a step twice. A frame newer than every position measurement is kept
for a later step; if a newer frame overtakes it before its position arrives
(keep-last-1), the kept one is used first, so a position stream that lags the
frames delays the loop but never starves it.

Safety: a new frame older than ``late_after_s`` shows the past; the loop
measures it but does not step on it (the fingers hold) until frames come
fresh again. A newest frame older than ``stale_after_s`` (or none at all): the
camera is silent, and the loop stops stepping and holds the fingers where
they are; it never opens a finger because data went stale, and it reports
the fault so the runner can stop the arm.
An r_img above the overload limit (:class:`~cavs_tasks.model.OverloadLimit`)
also holds the fingers; at its warning no closing step is taken. A finger
that loses the contact it had (the object slipped away) is held, not closed
onto nothing; a new target (a new grasp) lets it close again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

from cavs_tasks.control import FrictionModeControl
from cavs_tasks.drivers.base import (
    FINGERS,
    STALE_AFTER_S,
    Finger,
    FingerState,
    Frame,
    Robot,
    StampedGripper,
)
from cavs_tasks.errors import (
    ConfigError,
    FrameError,
    ModelInputError,
    SafetyLimitError,
    StaleDataError,
)
from cavs_tasks.model.modes import FrictionMode, ModeThresholds
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.perception.sensor import DEFAULT_CONTACT_R, FingertipSensor
from cavs_tasks.runtime.positions import PositionHistory

__all__ = ["FrameRecord", "FrictionModeLoop", "LoopFault", "LoopSettings"]

#: Command changes smaller than this are not sent, m (a nanometre: float round-off).
_SAME_COMMAND_M = 1e-9


@dataclass(frozen=True)
class LoopSettings:
    """Settings of the loop.

    Args:
        late_after_s: A new frame older than this is late: measured, not
            stepped on, s. Not in the paper: the camera's own capture-to-delivery
            latency (a USB fingertip camera: up to two frames, the world
            band's range) plus two periods at 30 Hz, four periods in all, so
            the loop steps on every frame a healthy camera delivers and never
            on one that shows the finger two steps beyond that. Each step is
            paired with the finger's position at the frame's capture, so a
            frame's age does not bias the step. Over ROS 2 a frame's age when
            the loop takes it measured p99.9 16 ms, max 35 ms
            (``benchmarks/bench_frame_gaps.py``, README).
        stale_after_s: No new frame from a camera for this long, on the run's
            clock, means the camera is silent: stop, s
            (:data:`~cavs_tasks.drivers.base.STALE_AFTER_S`, argued there).
            Frames that keep arriving, however late, are not silence: they are
            held by ``late_after_s`` (issue 9: a single late frame must not
            decide that a camera is dead).
        max_age_s: A newest frame older than this stops the loop even while
            frames arrive: the camera's pipeline is backed up, not hiccuping, s.
            Not in the paper: 30 periods at 30 Hz, five stale limits, over three
            times the worst age measured over ROS 2 under heavy load (0.30 s,
            issue 9's stress runs).
        contact_r: r_img above which the CAVS touches the object
            (:data:`~cavs_tasks.perception.sensor.DEFAULT_CONTACT_R`, argued there).
    """

    late_after_s: float = 4.0 / 30.0
    stale_after_s: float = STALE_AFTER_S
    max_age_s: float = 1.0
    contact_r: float = DEFAULT_CONTACT_R

    def __post_init__(self) -> None:
        for name in ("late_after_s", "stale_after_s", "max_age_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigError(f"loop.{name}", "a positive number of seconds", value)
        if self.late_after_s > self.stale_after_s:
            raise ConfigError(
                "loop.late_after_s",
                f"at most loop.stale_after_s ({self.stale_after_s:g} s)",
                self.late_after_s,
            )
        if self.max_age_s < self.stale_after_s:
            raise ConfigError(
                "loop.max_age_s",
                f"at least loop.stale_after_s ({self.stale_after_s:g} s)",
                self.max_age_s,
            )


@dataclass(frozen=True)
class LoopFault:
    """Why the loop stopped stepping: which finger and a sentence."""

    finger: Finger
    reason: str


class FrameRecord(NamedTuple):
    """What the loop did with one camera frame of one finger (the per-frame trace)."""

    t: float
    """Clock time of the loop step that used the frame, s."""
    stamp: float
    """The frame's capture stamp, s."""
    finger: Finger
    r_img: float
    """The frame's r_img, fraction."""
    target: FrictionMode | None
    """The mode the finger was driven to."""
    converged: bool
    """The convergence rule is met, this frame included."""
    position_m: float
    """The finger's position at the frame's capture, m."""
    command_m: float
    """The position commanded on this frame, m; NaN if none was sent."""
    saturated: bool
    overload_warning: bool


class FrictionModeLoop:
    """Implements :class:`cavs_tasks.drivers.base.FrictionLoop` over any :class:`Robot`.

    Args:
        robot: The robot whose cameras are read and whose gripper is commanded.
        control: Per-finger controllers and convergence.
        references_px: SC reference red area per finger, px (the 100 % of
            eq. (11)); None until calibrated (see :meth:`set_reference`).
        detector: The red-area detector.
        settings: Staleness and contact thresholds.

    The mode thresholds (for classifying r_img) are the control's
    convergence rule's; the overload limit is the control's.
    """

    def __init__(
        self,
        robot: Robot,
        control: FrictionModeControl,
        references_px: Mapping[Finger, float] | None = None,
        detector: RedAreaDetector | None = None,
        settings: LoopSettings | None = None,
    ) -> None:
        self._robot = robot
        self._control = control
        self._thresholds: ModeThresholds = control.convergence.thresholds
        self._hold_r_img = control.overload.hold_r_img
        self.settings = settings or LoopSettings()
        gripper = robot.gripper
        self._stamped = gripper if isinstance(gripper, StampedGripper) else None
        self._history = PositionHistory()
        self._sent: dict[Finger, float | None] = {f: None for f in FINGERS}
        self._pending: dict[Finger, Frame | None] = {f: None for f in FINGERS}
        self.on_frame: Callable[[FrameRecord], None] | None = None
        """Called with every frame the loop steps on (the recorder's per-frame trace)."""
        shared = detector or RedAreaDetector()
        self._sensors = {
            f: FingertipSensor(f.value, shared, contact_r=self.settings.contact_r) for f in FINGERS
        }
        for f, area in (references_px or {}).items():
            self.set_reference(f, area)
        self._seq: dict[Finger, int] = {f: -1 for f in FINGERS}
        self._seen: dict[Finger, int] = {f: -1 for f in FINGERS}
        self._heard: dict[Finger, float | None] = dict.fromkeys(FINGERS)
        self._area: dict[Finger, tuple[float, float]] = {f: (math.nan, math.nan) for f in FINGERS}
        unseen = FingerState(
            r_img=math.nan,
            mode=FrictionMode.LC,
            target=None,
            converged=False,
            contact=False,
            stamp=math.nan,
            frame_age=math.inf,
        )
        self._state: dict[Finger, FingerState] = {f: unseen for f in FINGERS}
        self.fault: LoopFault | None = None
        self._started: float | None = None
        self._touched: dict[Finger, bool] = {f: False for f in FINGERS}
        self._lost: dict[Finger, bool] = {f: False for f in FINGERS}
        self.frames_used = 0
        self.frames_skipped = 0
        self.frames_late = 0
        self.frames_waiting = 0
        """Times a frame waited for a finger position measured after its capture."""

    # -- FrictionLoop protocol ----------------------------------------------------

    def set_target(
        self,
        mode: FrictionMode,
        fingers: Sequence[Finger] = FINGERS,
        r_target: float | None = None,
    ) -> None:
        """Drive ``fingers`` to ``mode`` (or an SC squeeze ``r_target``); resets convergence."""
        self._control.checked_r_target(mode, r_target)
        positions = self._robot.gripper.positions()
        for f in fingers:
            self._control.sync_position(f, positions[f])
        self._control.set_target(mode, fingers, r_target)
        for f in fingers:
            self._touched[f] = self._lost[f] = False
            self._sent[f] = None
            self._state[f] = self._state[f]._replace(target=mode, converged=False)

    def state(self, finger: Finger) -> FingerState:
        """The latest state of ``finger``."""
        return self._state[finger]

    def hold(self) -> None:
        """Stop stepping and hold both fingers where they are. Never opens."""
        self._control.clear_target()
        self._robot.gripper.hold()
        for f in FINGERS:
            self._sent[f] = None
            self._state[f] = self._state[f]._replace(target=None, converged=False)

    def red_area(self, finger: Finger) -> tuple[float, float]:
        """The latest raw red area and its frame stamp: (px, s)."""
        return self._area[finger]

    def set_reference(self, finger: Finger, sc_area_px: float) -> None:
        """Record ``finger``'s SC reference red area, px.

        Raises:
            CalibrationError: If the area is not a positive finite number.
        """
        self._sensors[finger].set_reference(sc_area_px)

    # -- the loop -------------------------------------------------------------------

    def step(self) -> None:
        """Process the newest frame of each camera, once per camera period."""
        now = self._robot.clock.now()
        if self._started is None:
            self._started = now
        self._measure_positions(now)
        cameras = self._robot.cameras
        settings = self.settings
        commands: dict[Finger, float] = {}
        for f in FINGERS:
            frame = cameras.latest(f)
            if frame is not None and frame.seq != self._seen[f]:
                self._seen[f], self._heard[f] = frame.seq, now
            # Silence counts from the newest frame's arrival (the loop's first step before one).
            heard = self._heard[f]
            silence = now - (self._started if heard is None else heard)
            if silence > settings.stale_after_s:
                what = "no frame yet" if frame is None else f"no new frame for {silence:.2f} s"
                self._stop(f, f"{f.value} camera stale: {what}")
                continue
            age = math.nan if frame is None else now - frame.stamp
            if age > settings.max_age_s:
                self._stop(
                    f,
                    f"{f.value} camera stale: newest frame {age:.2f} s old "
                    f"(frames arrive, but over {settings.max_age_s:g} s late)",
                )
                continue
            last = self._seq[f]
            if frame is None or frame.seq == last:
                continue
            at_capture = self._history.at(f, frame.stamp)
            if at_capture is None:
                self.frames_waiting += 1
                # No position measured since its capture yet: keep it for a later step,
                # and take the one kept before if that one can be paired now.
                kept, self._pending[f] = self._pending[f], frame
                if kept is None or kept.seq <= last or kept.seq == frame.seq:
                    continue
                at_capture = self._history.at(f, kept.stamp)
                if at_capture is None:
                    continue
                frame = kept
                age = now - frame.stamp
            if last >= 0 and frame.seq > last + 1:
                self.frames_skipped += frame.seq - last - 1
            self._seq[f] = frame.seq
            self.frames_used += 1
            sensor = self._sensors[f]
            try:
                area = _red_area(sensor, frame)
                self._area[f] = (area, frame.stamp)
                if sensor.sc_area_px is None:
                    continue
                r, _, contact = sensor.from_area(area)
            except (FrameError, ModelInputError) as exc:
                self._stop(f, f"{f.value} camera frame refused: {exc}")
                continue
            if r > self._hold_r_img:
                limit = self._hold_r_img
                self._stop(f, f"{f} r_img {r:.2f} above the overload limit {limit:.3f}")
                self._set_state(f, r, contact, frame.stamp, age, False, False)
                continue
            if self.fault is not None:
                self._set_state(f, r, contact, frame.stamp, age, False, False)
                continue
            if contact:
                self._touched[f] = True
            elif self._touched[f] and not self._lost[f]:
                # The object left this finger: hold it rather than close onto nothing.
                self._lost[f] = True
                self._control.clear_target([f])
            if age > settings.late_after_s:
                # A late frame shows the past: hold (no step on it) until frames are fresh.
                self.frames_late += 1
                self._set_state(f, r, contact, frame.stamp, age, False, False)
                continue
            try:
                cmd = self._control.update(f, r, at_capture)
            except SafetyLimitError as exc:
                self._stop(f, f"{f} finger outside its travel at capture: {exc}")
                continue
            command = math.nan
            sent = self._sent[f]
            if cmd.r_target is not None and (
                sent is None or abs(cmd.position_m - sent) > _SAME_COMMAND_M
            ):
                command = commands[f] = cmd.position_m
            self._set_state(f, r, contact, frame.stamp, age, cmd.converged, cmd.saturated)
            if self.on_frame is not None:
                self.on_frame(
                    FrameRecord(
                        now,
                        frame.stamp,
                        f,
                        r,
                        self._control.target(f),
                        cmd.converged,
                        at_capture,
                        command,
                        cmd.saturated,
                        cmd.overload_warning,
                    )
                )
        if commands and self.fault is None:  # a fault this step holds the fingers already
            try:
                self._robot.gripper.command_positions(commands)
            except SafetyLimitError as exc:
                self._stop(next(iter(commands)), f"finger command refused: {exc}")
                return
            self._sent.update(commands)

    def _measure_positions(self, now: float) -> None:
        """Keep the gripper's newest measured positions with their stamp."""
        try:
            if self._stamped is not None:
                stamp, positions = self._stamped.stamped_positions()
            else:
                stamp, positions = now, self._robot.gripper.positions()
        except StaleDataError:
            return  # no finger state yet: frames wait (and go stale) until one comes
        self._history.add(stamp, positions)

    def _set_state(
        self,
        f: Finger,
        r: float,
        contact: bool,
        stamp: float,
        age: float,
        converged: bool,
        saturated: bool,
    ) -> None:
        self._state[f] = FingerState(
            r_img=r,
            mode=self._thresholds.classify(r),
            target=self._control.target(f),
            converged=converged,
            contact=contact,
            stamp=stamp,
            frame_age=age,
            saturated=saturated,
        )

    def _stop(self, finger: Finger, reason: str) -> None:
        """Hold the fingers and record the first fault."""
        if self.fault is None:
            self.fault = LoopFault(finger, reason)
            self.hold()


def _red_area(sensor: FingertipSensor, frame: Frame) -> float:
    """The frame's red area, px: the camera's measurement if it has one, else ``sensor``'s.

    Raises:
        FrameError: If an image frame is invalid or not of the calibrated size.
    """
    if frame.red_area_px is not None:
        return frame.red_area_px
    assert frame.image is not None  # a Frame holds an image or a red area
    return sensor.red_area(frame.image)
