"""Scripted fake drivers implementing :mod:`cavs_tasks.drivers.base`, for tree tests.

They do what a script says, one step per :meth:`ManualClock.advance
<cavs_tasks.testing.clock.ManualClock.advance>` when subscribed to a clock
(:func:`~cavs_tasks.testing.rig.make_robot` wires them), and record what they
were asked. They check their inputs like the real backends do (workspace,
finger limits, positive speed), raising the same typed errors.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from cavs_tasks.control.convergence import ConvergenceRule, ConvergenceWindow
from cavs_tasks.drivers.base import (
    FINGERS,
    Finger,
    FingerLimits,
    FingerState,
    Frame,
    MotionState,
    MotionStatus,
    Pose,
    Workspace,
    Wrench,
)
from cavs_tasks.errors import CalibrationError, ConfigError, SafetyLimitError
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode, ModeThresholds
from cavs_tasks.perception.sensor import DEFAULT_CONTACT_R, in_contact

__all__ = [
    "DEFAULT_FINGER_LIMITS",
    "DEFAULT_WORKSPACE",
    "FakeArm",
    "FakeCameras",
    "FakeGripper",
    "FakeOperator",
    "FakeWrench",
    "MotionCall",
    "MotionOutcome",
    "ScriptedFrictionLoop",
]

DEFAULT_WORKSPACE = Workspace((-1.0, -1.0, 0.0), (1.0, 1.0, 1.0))
"""A generous box, m; pass the scene's workspace to test limits."""

DEFAULT_FINGER_LIMITS = FingerLimits(-0.004, 0.020)
"""-4 to 20 mm from the centre plane, the simulator's gripper
(:class:`~cavs_tasks.drivers.sim.config.GripperSettings`): open 16 mm clear of
the 8 mm tube (contact at 4 mm), and room to press by d_SC = 3.5 mm beyond
contact."""


# -- arm -------------------------------------------------------------------------


@dataclass(frozen=True)
class MotionOutcome:
    """What the fake arm does with the next motion.

    Use :meth:`succeed`, :meth:`fail` or :meth:`never`.

    Args:
        state: The final state (SUCCEEDED or FAILED), or RUNNING to never finish.
        after: Clock advances until it ends; 0 ends it within ``move_along``.
        reason: Failure reason.
    """

    state: MotionState
    after: int
    reason: str = ""

    @classmethod
    def succeed(cls, after: int = 3) -> MotionOutcome:
        """Reach the last waypoint after ``after`` advances."""
        return cls(MotionState.SUCCEEDED, after)

    @classmethod
    def fail(cls, reason: str, after: int = 1) -> MotionOutcome:
        """Fail with ``reason`` after ``after`` advances, where it is."""
        return cls(MotionState.FAILED, after, reason)

    @classmethod
    def never(cls) -> MotionOutcome:
        """Keep RUNNING until cancelled."""
        return cls(MotionState.RUNNING, -1)


@dataclass(frozen=True)
class MotionCall:
    """One ``move_along`` the fake arm accepted: waypoints (m) and speed (m/s)."""

    waypoints: tuple[Pose, ...]
    speed: float


class FakeArm:
    """An :class:`~cavs_tasks.drivers.base.Arm` whose motions end as scripted.

    Args:
        start: Initial TCP pose.
        workspace: Box the TCP must stay in (default :data:`DEFAULT_WORKSPACE`).
        default: Outcome of motions beyond the script (default: succeed after 3).
        max_speed: Highest accepted speed, m/s.
        moves: Whether the pose travels along the waypoints while a motion
            runs, at its speed on the clock (for leaves that watch the arm's
            travel); otherwise it jumps to the last waypoint when the motion
            succeeds.
    """

    def __init__(
        self,
        start: Pose | None = None,
        workspace: Workspace = DEFAULT_WORKSPACE,
        default: MotionOutcome | None = None,
        max_speed: float = 0.5,
        moves: bool = False,
    ) -> None:
        self._moves = moves
        self._last_now: float | None = None
        self._travelled = 0.0
        self._pose = start or Pose((0.4, 0.0, 0.2))
        self._start_pose = self._pose
        self._workspace = workspace
        self._default = default or MotionOutcome.succeed()
        self._max_speed = max_speed
        self._script: deque[MotionOutcome] = deque()
        self._status = MotionStatus(MotionState.IDLE)
        self._current: MotionCall | None = None
        self._outcome = self._default
        self._remaining = 0
        self.calls: list[MotionCall] = []
        """Every accepted motion, in order."""
        self.cancels = 0
        """How many times :meth:`cancel` was called while a motion ran."""
        self.stopped = False
        """Whether :meth:`stop` was called."""

    def script(self, *outcomes: MotionOutcome) -> None:
        """Queue the outcomes of the next motions, in order."""
        self._script.extend(outcomes)

    @property
    def workspace(self) -> Workspace:
        """The box the TCP is allowed in."""
        return self._workspace

    def pose(self) -> Pose:
        """The current TCP pose (the last waypoint of the last successful motion)."""
        return self._pose

    def move_to(self, target: Pose, speed: float) -> None:
        """Start a motion to ``target``."""
        self.move_along([target], speed)

    def place(self, pose: Pose) -> None:
        """Put the TCP at ``pose`` as a person's hands would (freedrive): no motion, no call."""
        self._pose = pose

    def move_along(self, waypoints: Sequence[Pose], speed: float) -> None:
        """Start a motion through ``waypoints``.

        Raises:
            SafetyLimitError: For a waypoint outside the workspace or a speed
                outside (0, max_speed]; nothing moves.
        """
        if self.stopped:
            raise SafetyLimitError("arm", "no motion after a protective stop", "move_along")
        if not (math.isfinite(speed) and 0.0 < speed <= self._max_speed):
            raise SafetyLimitError("arm.speed", f"a speed in (0, {self._max_speed:g}] m/s", speed)
        if not waypoints:
            raise SafetyLimitError("arm.waypoints", "at least one waypoint", 0)
        for i, wp in enumerate(waypoints):
            if not self._workspace.contains(wp.position):
                raise SafetyLimitError(
                    f"arm.waypoints[{i}]", "a position inside the workspace", wp.position
                )
        self._current = MotionCall(tuple(waypoints), speed)
        self._start_pose = self._pose
        self._travelled = 0.0
        self.calls.append(self._current)
        self._outcome = self._script.popleft() if self._script else self._default
        self._remaining = self._outcome.after
        self._status = MotionStatus(MotionState.RUNNING)
        if self._remaining == 0:
            self._finish()

    def status(self) -> MotionStatus:
        """The state of the current or last motion."""
        return self._status

    def cancel(self) -> None:
        """Cancel the running motion (CANCELLED), where it is."""
        if self._status.state is MotionState.RUNNING:
            self.cancels += 1
            self._status = MotionStatus(MotionState.CANCELLED, "cancelled")

    def stop(self) -> None:
        """Protective stop: halt, and refuse later motions."""
        self.stopped = True
        if self._status.state is MotionState.RUNNING:
            self._status = MotionStatus(MotionState.CANCELLED, "protective stop")

    def step(self, now: float = 0.0) -> None:
        """One control step: move (if ``moves``) and count down the running motion."""
        dt = 0.0 if self._last_now is None else max(0.0, now - self._last_now)
        self._last_now = now
        if self._moves and self._status.state is MotionState.RUNNING:
            self._advance_along(dt)
        if self._status.state is MotionState.RUNNING and self._remaining > 0:
            self._remaining -= 1
            if self._remaining == 0:
                self._finish()

    def _advance_along(self, dt: float) -> None:
        """Move the pose ``speed * dt`` further along the current motion's path."""
        assert self._current is not None
        self._travelled += self._current.speed * dt
        left = self._travelled
        here = self._start_pose
        for wp in self._current.waypoints:
            leg = math.dist(here.position, wp.position)
            if left <= leg and leg > 0.0:
                f = left / leg
                (x0, y0, z0), (x1, y1, z1) = here.position, wp.position
                xyz = (x0 + f * (x1 - x0), y0 + f * (y1 - y0), z0 + f * (z1 - z0))
                self._pose = Pose(xyz, wp.orientation)
                return
            left -= leg
            here = wp
        self._pose = here

    def _finish(self) -> None:
        assert self._current is not None
        if self._outcome.state is MotionState.SUCCEEDED:
            self._pose = self._current.waypoints[-1]
            self._status = MotionStatus(MotionState.SUCCEEDED)
        else:
            self._status = MotionStatus(MotionState.FAILED, self._outcome.reason)


# -- gripper and cameras ---------------------------------------------------------


class FakeGripper:
    """A :class:`~cavs_tasks.drivers.base.Gripper` with two position-controlled fingers.

    Args:
        positions: Initial finger positions, m (default 10 mm each, open).
        limits: Travel of each finger (default :data:`DEFAULT_FINGER_LIMITS`).
        slew: Largest move per step, m; None reaches a command at once.
    """

    def __init__(
        self,
        positions: Mapping[Finger, float] | None = None,
        limits: Mapping[Finger, FingerLimits] | None = None,
        slew: float | None = None,
    ) -> None:
        self._limits = dict(limits or {f: DEFAULT_FINGER_LIMITS for f in FINGERS})
        self._positions = dict(positions or {f: 0.010 for f in FINGERS})
        self._targets = dict(self._positions)
        self._slew = slew
        self.commands: list[dict[Finger, float]] = []
        """Every accepted command, in order, m."""
        self.holds = 0
        """How many times :meth:`hold` was called."""

    @property
    def limits(self) -> Mapping[Finger, FingerLimits]:
        """Travel of each finger, m."""
        return self._limits

    def positions(self) -> Mapping[Finger, float]:
        """The finger positions, m."""
        return dict(self._positions)

    def command_positions(self, targets: Mapping[Finger, float]) -> None:
        """Command absolute positions for the given fingers.

        Raises:
            SafetyLimitError: If a target is outside its limits; no finger moves.
        """
        for finger, target in targets.items():
            lim = self._limits[finger]
            if not (math.isfinite(target) and lim.contains(target)):
                raise SafetyLimitError(
                    f"gripper.{finger}", f"a position in [{lim.min_m}, {lim.max_m}] m", target
                )
        self.commands.append(dict(targets))
        self._targets.update(targets)
        if self._slew is None:
            self._positions.update(targets)

    def hold(self) -> None:
        """Hold every finger where it is."""
        self.holds += 1
        self._targets = dict(self._positions)

    def step(self, now: float = 0.0) -> None:
        """One control step: move each finger toward its command by at most ``slew``."""
        if self._slew is None:
            return
        for finger, target in self._targets.items():
            here = self._positions[finger]
            self._positions[finger] = here + max(-self._slew, min(self._slew, target - here))


class FakeCameras:
    """:class:`~cavs_tasks.drivers.base.FingertipCameras` sending one frame per finger a step.

    Each frame shows ``red_px`` pure red pixels (BGR 0, 0, 255; the rest
    black), which the red-area detector measures exactly, so a test sets a
    finger's r_img as ``red_px / reference``. Blank frames by default.

    Args:
        rate_hz: Nominal rate reported, Hz.
        shape: Image height and width, px.
        red_px: Red pixels per finger (0 for a finger not named).

    Raises:
        ConfigError: If a red area is negative or does not fit the image.
    """

    def __init__(
        self,
        rate_hz: float = 30.0,
        shape: tuple[int, int] = (8, 8),
        red_px: Mapping[Finger, int] | None = None,
    ) -> None:
        self._rate = rate_hz
        self._shape = shape
        self._images: dict[Finger, npt.NDArray[np.uint8]] = {}
        for finger in FINGERS:
            self.serve(finger, (red_px or {}).get(finger, 0))
        self._frames: dict[Finger, Frame] = {}
        self._seq = 0
        self.paused: set[Finger] = set()
        """Fingers whose camera captures nothing at :meth:`step` (their newest frame ages)."""

    @property
    def rate_hz(self) -> float:
        """Nominal frame rate, Hz."""
        return self._rate

    def serve(self, finger: Finger, red_px: int) -> None:
        """Show ``red_px`` red pixels in ``finger``'s next frames.

        Raises:
            ConfigError: If the area is negative or larger than the image.
        """
        height, width = self._shape
        if (
            isinstance(red_px, bool)
            or not isinstance(red_px, int)
            or not (0 <= red_px <= height * width)
        ):
            raise ConfigError(
                f"FakeCameras.red_px.{finger.value}",
                f"a whole number of pixels in [0, {height * width}]",
                red_px,
            )
        image = np.zeros((height, width, 3), dtype=np.uint8)
        image.reshape(-1, 3)[:red_px] = (0, 0, 255)
        self._images[finger] = image

    def latest(self, finger: Finger) -> Frame | None:
        """The newest frame, or None before the first step."""
        return self._frames.get(finger)

    def step(self, now: float) -> None:
        """Capture one frame per finger (but the paused ones), stamped ``now``."""
        self._seq += 1
        for finger in FINGERS:
            if finger not in self.paused:
                self._frames[finger] = Frame(self._images[finger], now, self._seq)


class FakeWrench:
    """A :class:`~cavs_tasks.drivers.base.WristWrench` reading a scripted force, one per step.

    Each step publishes the next scripted force (N, base frame), or, once
    the script is used up, the last value set. Torques are zero unless given.

    Args:
        force: The force read when nothing is scripted, N.
        rate_hz: Nominal rate reported, Hz.
    """

    def __init__(
        self, force: tuple[float, float, float] = (0.0, 0.0, 0.0), rate_hz: float = 30.0
    ) -> None:
        self._rate = rate_hz
        self._hold = _force(force)
        self._script: deque[tuple[float, float, float]] = deque()
        self._torque = (0.0, 0.0, 0.0)
        self._latest: Wrench | None = None

    @property
    def rate_hz(self) -> float:
        """Nominal sample rate, Hz."""
        return self._rate

    def latest(self) -> Wrench | None:
        """The newest reading, or None before the first step."""
        return self._latest

    def set(
        self,
        force: tuple[float, float, float],
        torque: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        """Read ``force`` (N) and ``torque`` (N m) from the next step on, until changed."""
        self._hold = _force(force)
        self._torque = _force(torque)

    def script(self, *forces: tuple[float, float, float]) -> None:
        """Queue forces (N) to read, one a step, before the held one."""
        self._script.extend(_force(f) for f in forces)

    def step(self, now: float) -> None:
        """Publish one reading, stamped ``now``."""
        if self._script:
            self._hold = self._script.popleft()
        self._latest = Wrench(self._hold, self._torque, now)


def _force(value: Sequence[float]) -> tuple[float, float, float]:
    if len(value) != 3 or not all(isinstance(v, int | float) and math.isfinite(v) for v in value):
        raise ConfigError("wrench", "three finite numbers (x, y, z)", value)
    return (float(value[0]), float(value[1]), float(value[2]))


# -- operator ------------------------------------------------------------------


class FakeOperator:
    """An :class:`~cavs_tasks.drivers.base.Operator` who confirms after some steps.

    Args:
        confirm_after: Steps after a request until it is confirmed; None
            waits for :meth:`confirm`.
    """

    def __init__(self, confirm_after: int | None = 1) -> None:
        self._after = confirm_after
        self._countdown: int | None = None
        self._confirmed = False
        self.prompts: list[str] = []
        """Every request, in order."""

    def request(self, prompt: str) -> None:
        """Record the request and start counting."""
        self.prompts.append(prompt)
        self._confirmed = False
        self._countdown = self._after
        if self._countdown == 0:
            self._confirmed = True

    def confirmed(self) -> bool:
        """Whether the last request is confirmed."""
        return self._confirmed

    def confirm(self) -> None:
        """Confirm the last request now."""
        self._confirmed = True

    def step(self, now: float = 0.0) -> None:
        """Count down to the confirmation."""
        if self._countdown is not None and not self._confirmed:
            self._countdown -= 1
            if self._countdown <= 0:
                self._confirmed = True


# -- friction loop ---------------------------------------------------------------


class ScriptedFrictionLoop:
    """A :class:`~cavs_tasks.drivers.base.FrictionLoop` whose r_img follows a script.

    Every step is one new frame per finger, stamped with the step's time. Its
    r_img is the next queued value (see :meth:`queue`, or ``script``); when a
    finger's queue is empty it follows the target set with ``set_target`` by
    at most ``slew`` per frame (then alternates ``+-ripple`` about it, like
    eq. (12)'s limit cycle), or stays where it is when ``follow`` is false or
    the loop is held. It reports convergence by the friction loop's own rule
    (:class:`~cavs_tasks.control.ConvergenceRule`), judged from each
    ``set_target`` on.

    Args:
        script: Initial queue of r_img values per finger, fractions.
        contact: Contact flags matching ``script``; by default a frame is in
            contact when its r_img is above ``contact_r_img``.
        initial: r_img before any value is queued (0.0: open, no contact).
        follow: Follow the target when the queue is empty.
        slew: Largest change of r_img per frame while following.
        ripple: Amplitude of the alternation about the target.
        contact_r_img: Contact threshold on r_img for the default flags (the
            loop's, :data:`~cavs_tasks.perception.sensor.DEFAULT_CONTACT_R`).
        area_px: Raw red area of a finger, px, for calibration; default
            r_img times its reference (1000 px before :meth:`set_reference`).
        thresholds: Mode thresholds for the targets and the reported mode.
        convergence: The convergence rule (the default rule over ``thresholds``).
    """

    def __init__(
        self,
        script: Mapping[Finger, Sequence[float]] | None = None,
        contact: Mapping[Finger, Sequence[bool]] | None = None,
        initial: float = 0.0,
        follow: bool = True,
        slew: float = 0.25,
        ripple: float = 0.0,
        contact_r_img: float = DEFAULT_CONTACT_R,
        area_px: Callable[[Finger], float] | None = None,
        thresholds: ModeThresholds = DEFAULT_THRESHOLDS,
        convergence: ConvergenceRule | None = None,
    ) -> None:
        if not (math.isfinite(slew) and slew > 0.0):
            raise ConfigError("ScriptedFrictionLoop.slew", "a positive r_img step", slew)
        self._th = thresholds
        self._rule = convergence or ConvergenceRule(thresholds=thresholds)
        self._windows: dict[Finger, ConvergenceWindow | None] = dict.fromkeys(FINGERS)
        self._follow = follow
        self._slew = slew
        self._ripple = ripple
        self._contact_r = contact_r_img
        self._area_px = area_px
        self._queues: dict[Finger, deque[tuple[float, bool | None]]] = {f: deque() for f in FINGERS}
        self._r = dict.fromkeys(FINGERS, initial)
        self._target: dict[Finger, FrictionMode | None] = dict.fromkeys(FINGERS)
        self._goal: dict[Finger, float | None] = dict.fromkeys(FINGERS)
        unseen = FingerState(
            r_img=math.nan,
            mode=FrictionMode.LC,
            target=None,
            converged=False,
            contact=False,
            stamp=math.nan,
            frame_age=0.0,
        )
        self._states = dict.fromkeys(FINGERS, unseen)
        self._areas: dict[Finger, tuple[float, float]] = {f: (math.nan, math.nan) for f in FINGERS}
        self._phase = 1.0
        self.held = False
        """Whether the loop is held (after :meth:`hold`, until :meth:`set_target`)."""
        self.targets: list[tuple[FrictionMode, tuple[Finger, ...]]] = []
        """Every ``set_target`` call: (mode, fingers)."""
        self.references: dict[Finger, float] = {}
        """SC reference areas recorded by ``set_reference``, px."""
        self.holds = 0
        """How many times :meth:`hold` was called."""
        self.squeezes: list[tuple[float, tuple[Finger, ...]]] = []
        """Every SC squeeze asked of ``set_target``: (r_target, fingers)."""
        for finger, values in (script or {}).items():
            flags = list((contact or {}).get(finger, [None] * len(values)))
            self.queue(finger, values, flags)

    def queue(
        self,
        finger: Finger | Sequence[Finger],
        values: Sequence[float],
        contact: bool | Sequence[bool | None] | None = None,
    ) -> None:
        """Play ``values`` as the next frames' r_img of ``finger`` (or several fingers).

        Args:
            finger: One finger or several.
            values: r_img per frame, fractions.
            contact: One flag for all frames, one per frame, or None for the
                default (r_img above ``contact_r_img``).
        """
        fingers = (finger,) if isinstance(finger, Finger) else tuple(finger)
        if contact is None or isinstance(contact, bool):
            flags: list[bool | None] = [contact] * len(values)
        else:
            flags = list(contact)
        if len(flags) != len(values):
            raise ConfigError("queue.contact", f"{len(values)} flags", len(flags))
        for f in fingers:
            self._queues[f].extend(zip(values, flags, strict=True))

    # -- FrictionLoop ----------------------------------------------------------

    def set_target(
        self,
        mode: FrictionMode,
        fingers: Sequence[Finger] = FINGERS,
        r_target: float | None = None,
    ) -> None:
        """Drive ``fingers`` to ``mode`` (``r_target``: an SC squeeze, recorded); ends a hold."""
        self._th.target(mode)
        if r_target is not None:
            if mode is not FrictionMode.SC or not self._th.sc_target <= r_target < 1.5:
                raise ConfigError("r_target", "an SC squeeze at or above the SC target", r_target)
            self.squeezes.append((r_target, tuple(fingers)))
        self.targets.append((mode, tuple(fingers)))
        for finger in fingers:
            self._goal[finger] = r_target
        for finger in fingers:
            self._target[finger] = mode
            self._windows[finger] = self._rule.window(mode, r_target)
        self.held = False

    def state(self, finger: Finger) -> FingerState:
        """The state after the finger's last frame."""
        return self._states[finger]

    def hold(self) -> None:
        """Stop following; hold r_img where it is."""
        self.held = True
        self.holds += 1

    def red_area(self, finger: Finger) -> tuple[float, float]:
        """The last frame's raw red area and stamp (px, s); (nan, nan) before any frame."""
        return self._areas[finger]

    def set_reference(self, finger: Finger, sc_area_px: float) -> None:
        """Record the SC reference.

        Raises:
            CalibrationError: If it is not positive and finite.
        """
        if not (math.isfinite(sc_area_px) and sc_area_px > 0.0):
            raise CalibrationError(f"reference.{finger}", "a positive area in px", sc_area_px)
        self.references[finger] = sc_area_px

    # -- stepping --------------------------------------------------------------

    def step(self, now: float) -> None:
        """One frame per finger, stamped ``now``."""
        self._phase = -self._phase
        for finger in FINGERS:
            flag: bool | None = None
            if self._queues[finger]:
                r, flag = self._queues[finger].popleft()
            else:
                r = self._follow_target(finger)
            self._r[finger] = r
            target = self._target[finger]
            contact = flag if flag is not None else in_contact(r, self._contact_r)
            mode = self._th.classify(r) if math.isfinite(r) and r >= 0.0 else FrictionMode.LC
            window = self._windows[finger]
            converged = window is not None and target is not None and window.add(r)
            self._states[finger] = FingerState(
                r_img=r,
                mode=mode,
                target=target,
                converged=converged,
                contact=contact,
                stamp=now,
                frame_age=0.0,
            )
            if self._area_px is not None:
                area = self._area_px(finger)
            else:
                area = r * self.references.get(finger, 1000.0)
            self._areas[finger] = (area, now)

    def _follow_target(self, finger: Finger) -> float:
        r = self._r[finger]
        target = self._target[finger]
        if not self._follow or self.held or target is None:
            return r
        goal = self._goal.get(finger) or self._th.target(target)
        if abs(goal - r) <= self._slew:
            return goal + self._ripple * self._phase
        return r + math.copysign(self._slew, goal - r)
