"""A Cartesian arm that tracks waypoints within speed, acceleration and workspace limits.

The simulator needs no inverse kinematics (the ROS 2 backend does, in
:mod:`cavs_tasks.kinematics.ur5`): the TCP moves along straight segments
through the waypoints with a trapezoidal speed profile, and the tool's
orientation turns with the progress along each segment (slerp), or at the
angular-speed limit where a segment is a pure rotation.

Positions and quaternions are plain float tuples: the arm steps once per
physics step, and tuple arithmetic on three or four numbers costs a fraction
of numpy's per-call overhead.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Protocol

from cavs_tasks.drivers.base import MotionState, MotionStatus, Pose, Workspace
from cavs_tasks.drivers.sim.config import ArmLimits
from cavs_tasks.errors import SafetyLimitError
from cavs_tasks.kinematics.transforms import slerp

__all__ = ["SimArm"]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

#: Distance under which the TCP counts as at its waypoint, m.
ARRIVAL_TOLERANCE_M = 1e-6


class TimedPath(Protocol):
    """A pose for every time since its start: a hand's motion of the arm (:meth:`SimArm.follow`)."""

    @property
    def duration_s(self) -> float:
        """How long it lasts, s."""
        ...

    def pose_at(self, t: float) -> tuple[Vec3, Quat]:
        """The pose (position m, quaternion x, y, z, w) ``t`` s after the start."""
        ...

    def vertices(self) -> list[Vec3]:
        """The corners of the path, m (checked against the workspace before it starts)."""
        ...


def _angle(q0: Quat, q1: Quat) -> float:
    dot = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]
    return 2.0 * math.acos(min(1.0, abs(dot)))


class SimArm:
    """The simulated arm. Implements :class:`cavs_tasks.drivers.base.Arm`.

    Args:
        start: Initial TCP pose.
        workspace: Box the TCP must stay in.
        limits: Speed and acceleration limits.
        on_refused: Called with the error each time a command is refused, so the
            referee can count it.
    """

    def __init__(
        self,
        start: Pose,
        workspace: Workspace,
        limits: ArmLimits,
        on_refused: Callable[[SafetyLimitError], None] = lambda e: None,
    ) -> None:
        self._p: Vec3 = start.position
        self._q: Quat = start.orientation
        self._workspace = workspace
        self._limits = limits
        self._on_refused = on_refused
        self._path: list[tuple[Vec3, Quat]] = []
        self._beyond: list[float] = []
        self._seg_start: tuple[Vec3, Quat] = (self._p, self._q)
        self._speed = 0.0
        self._v = 0.0
        self._status = MotionStatus(MotionState.IDLE)
        self._stopping = False
        self._guided: TimedPath | None = None
        self._guided_t = 0.0

    # -- Arm protocol -------------------------------------------------------------

    @property
    def workspace(self) -> Workspace:
        """The box the TCP is allowed in."""
        return self._workspace

    @property
    def position(self) -> Vec3:
        """The TCP position (x, y, z), m."""
        return self._p

    @property
    def quaternion(self) -> Quat:
        """The TCP orientation (x, y, z, w)."""
        return self._q

    def pose(self) -> Pose:
        """The current TCP pose."""
        return Pose(self._p, self._q)

    def move_to(self, target: Pose, speed: float) -> None:
        """Start a straight-line motion to ``target`` at ``speed`` m/s."""
        self.move_along([target], speed)

    def check_motion(self, waypoints: Sequence[Pose], speed: float) -> None:
        """Refuse a motion outside the limits, as :meth:`move_along` does; nothing moves.

        Raises:
            SafetyLimitError: For no waypoints, a speed outside (0, max] or a
                waypoint outside the workspace (counted by the referee).
        """
        if not waypoints:
            self._refuse(SafetyLimitError("waypoints", "at least one waypoint", []))
        if not (math.isfinite(speed) and 0.0 < speed <= self._limits.max_speed_m_s):
            self._refuse(
                SafetyLimitError(
                    "speed", f"a speed in (0, {self._limits.max_speed_m_s}] m/s", speed
                )
            )
        for i, wp in enumerate(waypoints):
            if not self._workspace.contains(wp.position):
                self._refuse(
                    SafetyLimitError(
                        f"waypoints[{i}]",
                        f"a position inside the workspace {self._workspace.lower}.."
                        f"{self._workspace.upper} m",
                        wp.position,
                    )
                )

    def move_along(self, waypoints: Sequence[Pose], speed: float) -> None:
        """Start a motion through ``waypoints``; refuses (and moves nothing) outside the limits."""
        self.check_motion(waypoints, speed)
        self._path = [(wp.position, wp.orientation) for wp in waypoints]
        # _beyond[k]: path length from the k-th waypoint from the end to the last one.
        lengths = [math.dist(a.position, b.position) for a, b in itertools.pairwise(waypoints)]
        self._beyond = [sum(lengths[len(lengths) - k :]) for k in range(len(waypoints))]
        self._seg_start = (self._p, self._q)
        self._speed = speed
        self._stopping = False
        self._guided = None
        self._status = MotionStatus(MotionState.RUNNING)

    def follow(self, path: TimedPath) -> None:
        """Start moving along ``path`` in time: the arm in freedrive, moved by a hand.

        The TCP takes the path's pose at each step (a person's hand sets the
        speed, not the arm's planner); ``status`` is RUNNING until the path
        ends (SUCCEEDED), :meth:`cancel` (the hand stops where it is,
        CANCELLED) or a pose outside the workspace (a protective stop, FAILED).

        Raises:
            SafetyLimitError: If a corner of the path is outside the workspace.
                Nothing moves.
        """
        for i, p in enumerate(path.vertices()):
            if not self._workspace.contains(p):
                self._refuse(
                    SafetyLimitError(
                        f"path[{i}]",
                        f"a position inside the workspace {self._workspace.lower}.."
                        f"{self._workspace.upper} m",
                        p,
                    )
                )
        self._path = []
        self._v = 0.0
        self._stopping = False
        self._guided, self._guided_t = path, 0.0
        self._status = MotionStatus(MotionState.RUNNING)

    def status(self) -> MotionStatus:
        """The state of the current or last motion."""
        return self._status

    def cancel(self) -> None:
        """Decelerate to a stop; the motion ends CANCELLED (a hand's motion stops at once)."""
        if self._status.state is not MotionState.RUNNING:
            return
        if self._guided is not None:
            self._guided = None
            self._status = MotionStatus(MotionState.CANCELLED, "cancelled")
            return
        self._stopping = True

    def stop(self) -> None:
        """Halt at once (protective stop)."""
        self._path = []
        self._v = 0.0
        self._stopping = False
        self._guided = None
        if self._status.state is MotionState.RUNNING:
            self._status = MotionStatus(MotionState.FAILED, "protective stop")

    # -- simulation -----------------------------------------------------------------

    def _refuse(self, error: SafetyLimitError) -> None:
        self._on_refused(error)
        raise error

    def step(self, dt: float) -> None:
        """Advance the TCP by ``dt`` seconds."""
        if self._status.state is not MotionState.RUNNING:
            return
        if self._guided is not None:
            self._step_guided(dt)
            return
        a = self._limits.max_accel_m_s2
        if self._stopping:
            self._v = max(0.0, self._v - a * dt)
            if self._v == 0.0:
                self._path = []
                self._status = MotionStatus(MotionState.CANCELLED, "cancelled")
                return
            self._advance(self._v * dt, dt)
            return
        remaining = self._remaining()
        v_brake = math.sqrt(2.0 * a * remaining)
        self._v = min(self._speed, self._v + a * dt, max(v_brake, a * dt))
        self._advance(self._v * dt, dt)
        if not self._path:
            self._v = 0.0
            self._status = MotionStatus(MotionState.SUCCEEDED)

    def _step_guided(self, dt: float) -> None:
        """Take the hand's pose ``dt`` later; a pose outside the workspace is a protective stop."""
        path = self._guided
        assert path is not None
        self._guided_t += dt
        p, q = path.pose_at(min(self._guided_t, path.duration_s))
        if not self._workspace.contains(p):
            self._guided = None
            self._status = MotionStatus(
                MotionState.FAILED,
                f"protective stop: the hand-guided TCP {tuple(round(v, 4) for v in p)} m "
                f"left the workspace {self._workspace.lower}..{self._workspace.upper} m",
            )
            return
        self._p, self._q = p, q
        if self._guided_t + 1e-9 >= path.duration_s:
            self._guided = None
            self._status = MotionStatus(MotionState.SUCCEEDED)

    def _remaining(self) -> float:
        """Path length left to the last waypoint, m."""
        if not self._path:
            return 0.0
        first = self._path[0][0]
        return math.dist(self._p, first) + self._beyond[len(self._path) - 1]

    def _advance(self, budget: float, dt: float) -> None:
        """Move ``budget`` metres along the path in ``dt``, turning the tool with the progress.

        Where a segment turns the tool faster than the angular limit allows at
        this speed, the linear progress is slowed to keep within it.
        """
        w_max = self._limits.max_angular_speed_rad_s
        while self._path and budget >= 0.0:
            target_p, target_q = self._path[0]
            start_p, start_q = self._seg_start
            seg = math.dist(target_p, start_p)
            dist = math.dist(target_p, self._p)
            turn = _angle(self._q, target_q)
            if seg <= ARRIVAL_TOLERANCE_M:
                # A pure rotation: turn at the angular limit.
                step = w_max * dt
                if turn <= step:
                    self._q = target_q
                    self._arrive()
                    continue
                self._q = slerp(self._q, target_q, step / turn)
                return
            seg_turn = _angle(start_q, target_q)
            if seg_turn > 0.0:
                budget = min(budget, w_max * dt * seg / seg_turn)
            if dist <= budget + ARRIVAL_TOLERANCE_M:
                budget -= dist
                self._p, self._q = target_p, target_q
                self._arrive()
                continue
            k = budget / dist
            (x, y, z), (gx, gy, gz) = self._p, target_p
            self._p = (x + (gx - x) * k, y + (gy - y) * k, z + (gz - z) * k)
            progress = 1.0 - math.dist(target_p, self._p) / seg
            self._q = slerp(start_q, target_q, progress)
            return

    def _arrive(self) -> None:
        self._path.pop(0)
        self._seg_start = (self._p, self._q)
