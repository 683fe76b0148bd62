"""The interfaces that behaviours and the runner depend on.

Every backend (the simulator, the ROS 2 robot, the scripted fakes in
:mod:`cavs_tasks.testing`) implements these Protocols. Units are SI (REP-103):
metres, radians, seconds, newtons. The paper's millimetres stay in ``model/``.

Finger positions: each finger moves along the grip axis. Its *position* is the
distance, in metres, from the gripper's centre plane to the finger's undeformed
CAVS surface (the LC edge), opening positive, as in eq. (12). A closed
parallel gripper on an 8 mm tube touches it at 0.004 m.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from cavs_tasks.errors import ConfigError, FrameError
from cavs_tasks.model.fingers import FINGERS, Finger, FingerLimits
from cavs_tasks.model.modes import FrictionMode

__all__ = [
    "FINGERS",
    "STALE_AFTER_S",
    "Arm",
    "Clock",
    "Finger",
    "FingerLimits",
    "FingerState",
    "FingertipCameras",
    "Frame",
    "FrictionLoop",
    "Gripper",
    "MotionState",
    "MotionStatus",
    "Operator",
    "OperatorTargets",
    "Pose",
    "Robot",
    "StampedGripper",
    "Workspace",
    "Wrench",
    "WristWrench",
]


#: A fingertip camera that has sent no new frame for this long is silent, s: the
#: friction loop's default stale limit (``LoopSettings.stale_after_s``, counted
#: from the newest frame's arrival; frames that keep arriving late are held, not
#: stale) and the ROS 2 diagnostics' before a loop is attached. Not in the paper:
#: six periods at 30 Hz. It is a safety number: at least twice the worst age of
#: the loop's frame measured over ROS 2 on a lightly loaded machine (sim-node at
#: time scale 2: 67 ms, one lost frame; ``benchmarks/bench_frame_gaps.py``), and
#: small enough that a dead sim-node is seen within 0.5 s (with the sim-time
#: clock's 0.15 s pause, ``ros2.clock.max_pause_s``).
STALE_AFTER_S = 0.2


@dataclass(frozen=True)
class Pose:
    """A tool (TCP) pose in the robot base frame.

    Args:
        position: (x, y, z) in metres.
        orientation: Unit quaternion (x, y, z, w), ROS order. Normalised on
            construction; a zero or non-finite quaternion is refused.

    Raises:
        ConfigError: If a coordinate is not finite or the quaternion has no direction.
    """

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        if len(self.position) != 3 or not all(math.isfinite(v) for v in self.position):
            raise ConfigError("pose.position", "three finite coordinates in m", self.position)
        q = self.orientation
        norm = math.sqrt(sum(v * v for v in q)) if len(q) == 4 else 0.0
        if not (math.isfinite(norm) and norm > 1e-9):
            raise ConfigError("pose.orientation", "a non-zero quaternion (x, y, z, w)", q)
        object.__setattr__(self, "position", tuple(float(v) for v in self.position))
        object.__setattr__(self, "orientation", tuple(float(v) / norm for v in q))

    @property
    def xyz(self) -> npt.NDArray[np.float64]:
        """The position as a numpy array, m."""
        return np.asarray(self.position, dtype=np.float64)


@dataclass(frozen=True)
class Workspace:
    """An axis-aligned box, in the base frame, that the TCP must stay inside. Metres.

    Raises:
        ConfigError: If a lower bound is not below its upper bound.
    """

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def __post_init__(self) -> None:
        for axis, lo, hi in zip("xyz", self.lower, self.upper, strict=True):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ConfigError(f"workspace.{axis}", "finite lower < upper in m", (lo, hi))

    def contains(self, position: Sequence[float]) -> bool:
        """Whether a point (m) lies inside the box, bounds included."""
        return all(
            lo <= p <= hi for p, lo, hi in zip(position, self.lower, self.upper, strict=True)
        )


class MotionState(Enum):
    """Where an arm motion is in its life."""

    IDLE = "idle"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


@dataclass(frozen=True)
class MotionStatus:
    """The status of the current (or last) arm motion, with a reason on failure."""

    state: MotionState
    reason: str = ""


@dataclass(frozen=True)
class Frame:
    """One fingertip camera frame: its image, or its red area measured at the camera.

    Args:
        image: H x W x 3 uint8 BGR image; None for a frame measured at the
            camera (``red_area_px`` set instead).
        stamp: Capture time on the robot's clock, s.
        seq: Frame counter, increasing by one per captured frame on each camera.
        red_area_px: The frame's red area measured at the camera (the
            detector of :mod:`cavs_tasks.perception` run on the camera side), px;
            None for an image frame, which the friction loop measures itself.

    Raises:
        FrameError: If the frame has neither an image nor a red area.
    """

    image: npt.NDArray[np.uint8] | None = field(repr=False)
    stamp: float
    seq: int
    red_area_px: float | None = None

    def __post_init__(self) -> None:
        if self.image is None and self.red_area_px is None:
            raise FrameError("frame", "an image or a red area measured at the camera", None)


class Wrench(NamedTuple):
    """One reading of the wrist force/torque sensor, in the robot base frame.

    The load the gripper feels from what it holds, as UR controllers report
    the TCP wrench (RTDE ``actual_TCP_force``, base frame). A tuple: one is
    made a physics step.

    Args:
        force: (fx, fy, fz), N.
        torque: (tx, ty, tz) about the sensor, N m.
        stamp: Measurement time on the robot's clock, s.
    """

    force: tuple[float, float, float]
    torque: tuple[float, float, float]
    stamp: float


@runtime_checkable
class Clock(Protocol):
    """The one time source of a run (sim time or ROS time). Seconds."""

    def now(self) -> float:
        """Current time, s."""
        ...


@runtime_checkable
class Arm(Protocol):
    """A Cartesian arm. Motions are non-blocking: start one, then poll :meth:`status`."""

    @property
    def workspace(self) -> Workspace:
        """The box the TCP is allowed in."""
        ...

    def pose(self) -> Pose:
        """The current TCP pose."""
        ...

    def move_to(self, target: Pose, speed: float) -> None:
        """Start a straight-line motion to ``target`` at ``speed`` m/s.

        Raises:
            SafetyLimitError: If the target is outside the workspace or the
                speed is outside (0, max]. Nothing moves.
        """
        ...

    def move_along(self, waypoints: Sequence[Pose], speed: float) -> None:
        """Start a motion through ``waypoints`` in order, at ``speed`` m/s.

        Raises:
            SafetyLimitError: If any waypoint is outside the workspace. Nothing moves.
        """
        ...

    def status(self) -> MotionStatus:
        """The state of the current or last motion."""
        ...

    def cancel(self) -> None:
        """Stop the current motion (decelerating); its status becomes CANCELLED."""
        ...

    def stop(self) -> None:
        """Protective stop: halt at once and refuse nothing later. Safe to call twice."""
        ...


@runtime_checkable
class Gripper(Protocol):
    """Two independently positioned fingers, each with a sensible CAVS."""

    @property
    def limits(self) -> Mapping[Finger, FingerLimits]:
        """Travel of each finger, m."""
        ...

    def positions(self) -> Mapping[Finger, float]:
        """The measured position of each finger, m (opening positive)."""
        ...

    def command_positions(self, targets: Mapping[Finger, float]) -> None:
        """Command absolute finger positions, m.

        Raises:
            SafetyLimitError: If a target is outside its finger's limits. No
                finger moves.
        """
        ...

    def hold(self) -> None:
        """Hold every finger where it is now. Never opens."""
        ...


@runtime_checkable
class StampedGripper(Protocol):
    """A gripper that knows when its finger positions were measured.

    The friction loop pairs each camera frame with the finger positions at
    the frame's capture. A gripper that offers this (the ROS 2 one: its
    JointState's stamp) is read by it; any other is taken as measured at the
    clock's time of the loop's step (exact on the simulator).
    """

    def stamped_positions(self) -> tuple[float, Mapping[Finger, float]]:
        """When the positions were measured (s, the robot's clock) and the positions, m.

        Raises:
            StaleDataError: Before the first measurement.
        """
        ...


@runtime_checkable
class FingertipCameras(Protocol):
    """The camera inside each fingertip."""

    @property
    def rate_hz(self) -> float:
        """Nominal frame rate, Hz."""
        ...

    def latest(self, finger: Finger) -> Frame | None:
        """The newest frame of ``finger``'s camera, or None if none has arrived."""
        ...


class FingerState(NamedTuple):
    """What the friction-mode loop knows about one finger after its last frame.

    A named tuple: the loop makes two a camera frame.

    Args:
        r_img: Normalised red area, fraction (eq. 11); NaN before the first frame.
        mode: Friction mode classified from r_img.
        target: Target friction mode the loop is driving this finger to.
        converged: r_img has been in the target band for the required frames.
        contact: The CAVS touches the object (red area above the contact threshold).
        stamp: Stamp of the frame behind this state, s.
        frame_age: Age of that frame on the run's clock at the last loop step, s.
        saturated: The last command hit a finger limit.
    """

    r_img: float
    mode: FrictionMode
    target: FrictionMode | None
    converged: bool
    contact: bool
    stamp: float
    frame_age: float
    saturated: bool = False


@runtime_checkable
class FrictionLoop(Protocol):
    """The per-finger friction-mode control loop the tree talks to (Sec. V-C).

    It runs at the camera rate, outside the tree. The tree only sets targets
    and reads states.
    """

    def set_target(
        self,
        mode: FrictionMode,
        fingers: Sequence[Finger] = FINGERS,
        r_target: float | None = None,
    ) -> None:
        """Drive ``fingers`` to ``mode`` (LC: r_img 0.40, SC: 1.00). Resets convergence.

        ``r_target``: an SC hold squeezed harder, an r_img from the SC target
        up to the overload warning (a pull reaction); refused otherwise.
        """
        ...

    def state(self, finger: Finger) -> FingerState:
        """The latest state of ``finger``."""
        ...

    def hold(self) -> None:
        """Stop stepping the fingers and hold them where they are (safe stop)."""
        ...

    def red_area(self, finger: Finger) -> tuple[float, float]:
        """The latest raw red area of ``finger``'s camera and its frame stamp: (px, s).

        Used by calibration, before an SC reference exists. (nan, nan) before any frame.
        """
        ...

    def set_reference(self, finger: Finger, sc_area_px: float) -> None:
        """Record ``finger``'s SC reference red area, the 100 % of eq. (11), px.

        Raises:
            CalibrationError: If the area is not a positive finite number.
        """
        ...


@runtime_checkable
class WristWrench(Protocol):
    """The force/torque sensor at the arm's wrist (the UR5e has one)."""

    @property
    def rate_hz(self) -> float:
        """Nominal sample rate, Hz."""
        ...

    def latest(self) -> Wrench | None:
        """The newest reading, or None before the first."""
        ...


@runtime_checkable
class Operator(Protocol):
    """A human who confirms steps: a key press in the CLI or a ROS 2 Trigger."""

    def request(self, prompt: str) -> None:
        """Ask for confirmation of ``prompt``; clears any earlier confirmation."""
        ...

    def confirmed(self) -> bool:
        """Whether the operator has confirmed the last request."""
        ...


@runtime_checkable
class OperatorTargets(Protocol):
    """Where an operator step shows the person the motion to make by hand (the robot's side).

    Over ROS 2 the step announces the motion it stands for on a topic, for a
    viewer or a simulated person (``sim-node --operator-hands``) to act on; the
    arm itself is never commanded by the step.
    """

    def announce(self, start: Pose, waypoints: Sequence[Pose], speed: float) -> None:
        """Show the motion from ``start`` through ``waypoints`` at ``speed`` (m/s)."""
        ...

    def withdraw(self) -> None:
        """The step ended: the announced motion no longer stands."""
        ...


@dataclass
class Robot:
    """A whole robot as the tree and runner see it.

    ``wrench`` is the wrist force/torque sensor, None on a robot without one;
    leaves that need it fail with a reason there.
    """

    arm: Arm
    gripper: Gripper
    cameras: FingertipCameras
    clock: Clock
    wrench: WristWrench | None = field(default=None, kw_only=True)
