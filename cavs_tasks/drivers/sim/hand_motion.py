"""A simulated person's hand motion of the arm: timing, placement error and one correction.

Operator mode (Sec. V-C: "the other operations were conducted by manually
controlling the robotic arm") on the simulator needs somebody to move the
arm. This module is that person's motion as pure math, no clock and no I/O:

- **Speed profile.** A stroke follows the planned waypoints with the
  minimum-jerk profile of human point-to-point movements (Flash and Hogan,
  1985): progress u(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, zero speed and
  acceleration at both ends, peak speed 1.875 times the mean.
- **Placement error.** Where the stroke ends is off the target by a Gaussian
  error per axis (x, y, z of the base frame, and a rotation about each),
  truncated at ``truncate_sigmas``; it grows in with the progress, so the
  stroke starts where the arm is.
- **One correction.** The person then holds still for ``readout_pause_s``,
  reads the distance readout and makes one corrective stroke that leaves
  ``correction_residual`` of the error on each axis.

:func:`hand_path` builds the timed path a :class:`~cavs_tasks.drivers.sim.arm.SimArm`
follows (:meth:`~cavs_tasks.drivers.sim.arm.SimArm.follow`). Metres, radians, seconds.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cavs_tasks.control.controller import check_config_number
from cavs_tasks.drivers.base import Pose
from cavs_tasks.errors import ConfigError
from cavs_tasks.kinematics.transforms import slerp

__all__ = [
    "HandPath",
    "PersonSettings",
    "Placement",
    "Stroke",
    "hand_path",
    "min_jerk",
    "quaternion_angle",
    "rotation_quaternion",
    "truncated_normal",
]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

#: Peak over mean speed of a minimum-jerk stroke: du/dtau at tau = 1/2 is 30/16.
MIN_JERK_PEAK_RATIO = 1.875


@dataclass(frozen=True)
class PersonSettings:
    """How the simulated person moves the arm. Defaults: the issue's where it gives them.

    Args:
        position_sigma_m: Standard deviation of the placement error on each
            base axis, m. 1 mm: the issue's default (not in the paper).
        angle_sigma_rad: Standard deviation of the rotation error about each
            base axis, rad. 1.5 deg: the issue's default.
        truncate_sigmas: The errors are truncated at this many standard
            deviations (redrawn beyond it). 3: the issue's default.
        correction_residual: The part of each axis's error the one correction
            leaves, fraction in [0, 1]. Assumed, not measured: a person who
            reads "1.4 mm off" and moves the tool back undershoots; 0.25
            (three quarters of the gap closed) is a guess of that
            undershoot, and it leaves 0.25 mm and 0.4 deg of residual
            standard deviation at the defaults, above a 0.1 mm readout's
            resolution. 0 makes the correction exact, 1 turns it off.
        speed_factor: The person's mean speed over the planned motion's speed
            (the scene's ``speeds``, which the scene describes as "slow,
            quasi-static, like the paper's hand-guided motions"). 1: as
            planned; the peak is then 1.875 times it (minimum jerk).
        min_stroke_s: Shortest stroke, s. Assumed: a deliberate hand-guided
            placement of a 20 kg arm in freedrive rarely takes under a second.
        readout_pause_s: How long the person holds still to read the
            readout before correcting, s. Assumed: one glance and a decision,
            about a choice reaction time.
        correction_s: Duration of the corrective stroke, s. Assumed: a short
            aimed movement of a few mm (Fitts' law puts such movements at a
            few tenths of a second; slower here, with a heavy arm in hand).
        rotation_radius_m: Hand travel per radian of tool turn, m, to time a
            turn together with a translation. Assumed: a hand on the tool
            about 5 cm from its axis.
    """

    position_sigma_m: float = 0.001
    angle_sigma_rad: float = math.radians(1.5)
    truncate_sigmas: float = 3.0
    correction_residual: float = 0.25
    speed_factor: float = 1.0
    min_stroke_s: float = 1.0
    readout_pause_s: float = 0.5
    correction_s: float = 0.6
    rotation_radius_m: float = 0.05

    def __post_init__(self) -> None:
        for name in ("position_sigma_m", "angle_sigma_rad", "readout_pause_s"):
            check_config_number(
                f"PersonSettings.{name}",
                getattr(self, name),
                lambda v: v >= 0.0,
                "a finite number >= 0",
            )
        for name in (
            "truncate_sigmas",
            "speed_factor",
            "min_stroke_s",
            "correction_s",
            "rotation_radius_m",
        ):
            check_config_number(
                f"PersonSettings.{name}",
                getattr(self, name),
                lambda v: v > 0.0,
                "a positive finite number",
            )
        check_config_number(
            "PersonSettings.correction_residual",
            self.correction_residual,
            lambda v: 0.0 <= v <= 1.0,
            "a fraction in [0, 1]",
        )

    def scaled(self, k: float) -> PersonSettings:
        """These settings with both error sigmas times ``k`` (>= 0)."""
        if not (math.isfinite(k) and k >= 0.0):
            raise ConfigError("PersonSettings.scaled.k", "a finite number >= 0", k)
        return dataclasses.replace(
            self,
            position_sigma_m=self.position_sigma_m * k,
            angle_sigma_rad=self.angle_sigma_rad * k,
        )


def min_jerk(tau: float) -> float:
    """Minimum-jerk progress at normalised time ``tau`` (clamped to [0, 1]), in [0, 1]."""
    t = min(1.0, max(0.0, tau))
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


def truncated_normal(
    rng: np.random.Generator, sigma: float, limit_sigmas: float, n: int
) -> tuple[float, ...]:
    """``n`` draws of N(0, sigma^2) truncated at ``limit_sigmas`` sigma (by redrawing)."""
    if sigma == 0.0:
        return (0.0,) * n
    out: list[float] = []
    bound = limit_sigmas * sigma
    while len(out) < n:
        value = float(rng.normal(0.0, sigma))
        if abs(value) <= bound:
            out.append(value)
    return tuple(out)


def rotation_quaternion(rotvec: Sequence[float]) -> Quat:
    """The unit quaternion (x, y, z, w) of a rotation vector (axis times angle, rad)."""
    x, y, z = rotvec
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return (0.0, 0.0, 0.0, 1.0)
    s = math.sin(angle / 2.0) / angle
    return (x * s, y * s, z * s, math.cos(angle / 2.0))


def _multiply(a: Quat, b: Quat) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quaternion_angle(a: Quat, b: Quat) -> float:
    """The angle of the rotation from ``a`` to ``b``, rad, in [0, pi]."""
    dot = abs(sum(p * q for p, q in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, dot))


@dataclass(frozen=True)
class Placement:
    """Where a person's motion ends against its target.

    Args:
        error_m: The first stroke's position error per base axis, m.
        error_rad: Its rotation error about each base axis (a rotation vector), rad.
        residual_m: The position error the correction leaves, m.
        residual_rad: The rotation error it leaves, rad.
    """

    error_m: Vec3
    error_rad: Vec3
    residual_m: Vec3
    residual_rad: Vec3

    @property
    def before_correction(self) -> tuple[float, float]:
        """The first stroke's distance from the target: (m, rad)."""
        return math.hypot(*self.error_m), math.hypot(*self.error_rad)

    @property
    def after_correction(self) -> tuple[float, float]:
        """The distance left after the correction: (m, rad)."""
        return math.hypot(*self.residual_m), math.hypot(*self.residual_rad)


@dataclass(frozen=True)
class Stroke:
    """One movement of the hand: along a polyline of poses, with an offset that ramps.

    The pose at progress u is the polyline's pose at u of its weighted length,
    moved by the position offset and turned by the rotation offset, both
    interpolated from ``offset_from`` to ``offset_to`` with u.

    Args:
        start_s: When it starts, s from the path's start.
        duration_s: How long it takes, s (0 for none).
        positions: The polyline's vertices, m.
        orientations: The tool's orientation at each vertex.
        offset_from: (position m, rotation vector rad) offset at u = 0.
        offset_to: The offset at u = 1.
        hold: Stay at the start (a pause), whatever the time.
        weights: Cumulative weighted length at each vertex (filled in), m.
    """

    start_s: float
    duration_s: float
    positions: tuple[Vec3, ...]
    orientations: tuple[Quat, ...]
    offset_from: tuple[Vec3, Vec3]
    offset_to: tuple[Vec3, Vec3]
    rotation_radius_m: float
    hold: bool = False
    weights: tuple[float, ...] = field(default=(), init=False)

    def __post_init__(self) -> None:
        cum = [0.0]
        for i in range(1, len(self.positions)):
            d = math.dist(self.positions[i - 1], self.positions[i])
            turn = quaternion_angle(self.orientations[i - 1], self.orientations[i])
            cum.append(cum[-1] + max(d, turn * self.rotation_radius_m))
        object.__setattr__(self, "weights", tuple(cum))

    @property
    def length_m(self) -> float:
        """The polyline's weighted length, m (a turn counts ``rotation_radius_m`` per rad)."""
        return self.weights[-1]

    def rates(self) -> tuple[float, float]:
        """The largest linear (m/m) and angular (rad/m) motion per metre of weighted length."""
        lin, ang = 0.0, 0.0
        for i in range(1, len(self.positions)):
            w = self.weights[i] - self.weights[i - 1]
            if w > 0.0:
                lin = max(lin, math.dist(self.positions[i - 1], self.positions[i]) / w)
                turn = quaternion_angle(self.orientations[i - 1], self.orientations[i])
                ang = max(ang, turn / w)
        return lin, ang

    def pose_at(self, u: float) -> tuple[Vec3, Quat]:
        """The hand's pose at progress ``u`` in [0, 1]."""
        u = 0.0 if self.hold else min(1.0, max(0.0, u))
        p, q = self._base(u * self.length_m)
        (p0, r0), (p1, r1) = self.offset_from, self.offset_to
        off = tuple(a + (b - a) * u for a, b in zip(p0, p1, strict=True))
        rot = tuple(a + (b - a) * u for a, b in zip(r0, r1, strict=True))
        position = (p[0] + off[0], p[1] + off[1], p[2] + off[2])
        return position, _multiply(rotation_quaternion(rot), q)

    def _base(self, s: float) -> tuple[Vec3, Quat]:
        w = self.weights
        if len(w) == 1 or s <= 0.0:
            return self.positions[0], self.orientations[0]
        i = min(len(w) - 1, max(1, bisect.bisect_left(w, s)))
        seg = w[i] - w[i - 1]
        k = 1.0 if seg <= 0.0 else min(1.0, (s - w[i - 1]) / seg)
        a, b = self.positions[i - 1], self.positions[i]
        position = (a[0] + (b[0] - a[0]) * k, a[1] + (b[1] - a[1]) * k, a[2] + (b[2] - a[2]) * k)
        return position, slerp(self.orientations[i - 1], self.orientations[i], k)


@dataclass(frozen=True)
class HandPath:
    """A person's whole motion of the arm: strokes in time, and where it ends.

    Args:
        strokes: In time order; the first starts at 0 s.
        placement: The errors drawn for it.
        target: The motion's target (its last planned waypoint).
        box: (lower, upper) corners the hand keeps the tool within, m: a UR
            in freedrive is held at its safety planes, so a placement error
            never pushes the tool through the plate. None: no bound.
    """

    strokes: tuple[Stroke, ...]
    placement: Placement
    target: Pose
    box: tuple[Vec3, Vec3] | None = None

    @property
    def duration_s(self) -> float:
        """When the last stroke ends, s."""
        last = self.strokes[-1]
        return last.start_s + last.duration_s

    def pose_at(self, t: float) -> tuple[Vec3, Quat]:
        """The hand's pose ``t`` seconds after the start (the end pose after it)."""
        pose = self.strokes[0].pose_at(0.0)
        for stroke in reversed(self.strokes):
            if t >= stroke.start_s:
                tau = 1.0 if stroke.duration_s <= 0.0 else (t - stroke.start_s) / stroke.duration_s
                pose = stroke.pose_at(min_jerk(tau))
                break
        return self._inside(pose[0]), pose[1]

    def _inside(self, p: Vec3) -> Vec3:
        if self.box is None:
            return p
        lo, hi = self.box
        return (
            min(hi[0], max(lo[0], p[0])),
            min(hi[1], max(lo[1], p[1])),
            min(hi[2], max(lo[2], p[2])),
        )

    def vertices(self) -> list[Vec3]:
        """Every polyline vertex with the offsets at both ends (for a workspace check), m."""
        out: list[Vec3] = []
        for stroke in self.strokes:
            out += [stroke.pose_at(0.0)[0], *stroke.positions[1:-1], stroke.pose_at(1.0)[0]]
        return [self._inside(p) for p in out]


def _descends(a: Pose, b: Pose) -> bool:
    """Whether going from ``a`` to ``b`` is a pure vertical descent (same x, y and orientation)."""
    (ax, ay, az), (bx, by, bz) = a.position, b.position
    return (
        math.hypot(bx - ax, by - ay) <= 1e-6
        and az > bz
        and quaternion_angle(a.orientation, b.orientation) <= 1e-6
    )


def _duration(
    stroke: Stroke, speed_m_s: float, s: PersonSettings, max_speed: float, max_turn: float
) -> float:
    """A stroke's duration, s: its mean speed, at least ``min_stroke_s``, peaks in the limits."""
    length = stroke.length_m
    lin, ang = stroke.rates()
    return max(
        s.min_stroke_s,
        length / (speed_m_s * s.speed_factor),
        MIN_JERK_PEAK_RATIO * length * lin / max_speed,
        MIN_JERK_PEAK_RATIO * length * ang / max_turn,
    )


def hand_path(
    start: Pose,
    waypoints: Sequence[Pose],
    speed_m_s: float,
    settings: PersonSettings,
    rng: np.random.Generator,
    max_speed_m_s: float,
    max_angular_speed_rad_s: float,
    box: tuple[Vec3, Vec3] | None = None,
) -> HandPath:
    """The person's motion from ``start`` through ``waypoints``: a stroke, a pause, a correction.

    The person aims at the target, or, when the motion ends in a vertical
    descent (hook B lowered onto its pin, the fingers onto the tube), at
    the top of that descent, as one aligns a hook over a pin before lowering
    it: the stroke there ends off by the drawn error; the person holds still
    for ``readout_pause_s``, reads the readout and corrects, leaving
    ``correction_residual`` of it; then lowers (the residual kept).

    Args:
        start: Where the arm is.
        waypoints: The planned motion (the last is the target).
        speed_m_s: The planned motion's speed; the stroke's mean speed is
            ``speed_factor`` times it.
        settings: The person.
        rng: The person's random stream (seeded by the run).
        max_speed_m_s: The arm's linear speed limit: the stroke's peak
            (minimum jerk: 1.875 times its mean) stays within it.
        max_angular_speed_rad_s: The arm's angular limit, likewise.
        box: The workspace's corners, m: the hand keeps the tool inside (see
            :class:`HandPath`).

    Raises:
        ConfigError: For no waypoints or a speed that is not positive and finite.
    """
    if not waypoints:
        raise ConfigError("waypoints", "at least one waypoint", [])
    if not (math.isfinite(speed_m_s) and speed_m_s > 0.0):
        raise ConfigError("speed", "a positive finite speed in m/s", speed_m_s)
    s = settings
    error_m = _per_axis(rng, s.position_sigma_m, s.truncate_sigmas)
    error_rad = _per_axis(rng, s.angle_sigma_rad, s.truncate_sigmas)
    k = s.correction_residual
    residual_m = (error_m[0] * k, error_m[1] * k, error_m[2] * k)
    residual_rad = (error_rad[0] * k, error_rad[1] * k, error_rad[2] * k)
    placement = Placement(error_m, error_rad, residual_m, residual_rad)
    points = [start, *waypoints]
    aim = len(points) - 2 if _descends(points[-2], points[-1]) else len(points) - 1
    zero = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    held, left = (error_m, error_rad), (residual_m, residual_rad)
    r = s.rotation_radius_m

    def stroke(
        start_s: float, part: list[Pose], a: tuple[Vec3, Vec3], b: tuple[Vec3, Vec3]
    ) -> Stroke:
        return Stroke(
            start_s,
            0.0,
            tuple(p.position for p in part),
            tuple(p.orientation for p in part),
            a,
            b,
            r,
        )

    limits = (max_speed_m_s, max_angular_speed_rad_s)
    first = stroke(0.0, points[: aim + 1], zero, held)
    first = dataclasses.replace(first, duration_s=_duration(first, speed_m_s, s, *limits))
    t = first.duration_s
    at_aim = [points[aim]]
    pause = dataclasses.replace(
        stroke(t, at_aim, held, held), duration_s=s.readout_pause_s, hold=True
    )
    t += s.readout_pause_s
    correction = dataclasses.replace(stroke(t, at_aim, held, left), duration_s=s.correction_s)
    strokes = [first, pause, correction]
    if aim < len(points) - 1:
        t += s.correction_s
        lower = stroke(t, points[aim:], left, left)
        strokes.append(
            dataclasses.replace(lower, duration_s=_duration(lower, speed_m_s, s, *limits))
        )
    return HandPath(tuple(strokes), placement, waypoints[-1], box)


def _per_axis(rng: np.random.Generator, sigma: float, limit_sigmas: float) -> Vec3:
    x, y, z = truncated_normal(rng, sigma, limit_sigmas, 3)
    return (x, y, z)
