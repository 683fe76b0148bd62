"""The silicone tube in the plate's plane: an elastic string between hooks, fingers and cylinder.

Quasi-static, in the plate frame, metres and newtons (Sec. V-B, V-C):

- The tube is an elastic string of length L and axial stiffness EA. Material
  points are named by their unstretched arc length s from hook A (0) to hook
  B (L).
- Hook A starts on pin A. The fingers hold material point ``s_g``. Between
  pin A and the fingers the tube is a taut string (:mod:`cavs_tasks.task.route`):
  straight, or wrapped round the cylinder. A string shorter than its
  material is slack and carries no tension.
- Once wrapped, the tube is two pieces: the anchor piece (pin A up to where
  it leaves the cylinder, material ``a``) and the finger piece (from there to
  the fingers, ``s_g - a``). Newly laid tube passes from the finger piece to
  the anchor piece. The pieces exchange material only when the capstan
  friction of the cylinder (Euler-Eytelwein, T1 <= T2 exp(mu theta)) lets them.
- The two fingers hold the tube with the friction capacity of
  :mod:`cavs_tasks.model.mechanics` for their deformations and the pull's
  direction (eq. (1), Fig. 4). When the net tension on the held point
  exceeds it, the tube slips through them until it equals it.
- The tail beyond the fingers is free (dragged on the plate with friction)
  until hook B is on pin B; then it is a third elastic piece.
- A hook comes off its pin when the in-plane pull exceeds its holding force,
  or when the fingers lift the tube harder than the hook's lift force.
- Hook B goes on pin B when it is lowered past the pin's top within the
  tolerance of the pin's axis.

Events (hooks on and off, slips out of the fingers, drops) are recorded with
their time for the referee.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from cavs_tasks.drivers.sim.config import TubePhysics
from cavs_tasks.task.route import Circle, taut_route
from cavs_tasks.task.scene import Scene
from cavs_tasks.task.verdict import TubeEvent

__all__ = ["TUBE_OFFSET_BEND_M", "GripLoad", "TubeModel"]

#: A point or direction in the plate's plane, m (plain floats: the update runs every step).
Vec = tuple[float, float]

#: A tube let go no higher than this above where it lies is set down, not dropped, m.
SET_DOWN_HEIGHT_M = 0.003
#: A tube laid off its nominal line bends to its offset within this length
#: from hook A, m (hook A on pin A fixes its first point); then it lies
#: parallel to the nominal line.
TUBE_OFFSET_BEND_M = 0.05
#: Smallest piece of material a segment may keep, m (avoids dividing by zero).
MIN_PIECE_M = 1e-4
#: Bisection steps of the slip and capstan solves: 2^-36 of the tube's 0.32 m
#: is 5 pm, far below anything the model resolves.
_BISECT = 36


class GripLoad(NamedTuple):
    """What the fingers can resist, as the tube model needs it (a tuple: one is made a step).

    Args:
        in_plane_n: Two-finger capacity against a pull along the tube, N.
        vertical_n: Two-finger capacity against a pull along the finger axis, N.
    """

    in_plane_n: float
    vertical_n: float


@dataclass
class TubeModel:
    """The tube's state and its quasi-static update.

    Args:
        scene: The task plate.
        physics: The tube's and hooks' parameters.
        circle: The cylinder as the tube's centre line sees it.
        start_offset_m: How far sideways of the scene's line (to the left
            of its direction) the tube lies at the start, m.
    """

    scene: Scene
    physics: TubePhysics
    circle: Circle
    start_offset_m: float = 0.0
    hook_a_on: bool = True
    hook_b_on: bool = False
    held: bool = False
    s_g: float = 0.0
    a: float = 0.0
    sigma: int = 0
    theta: float = 0.0
    v_offset: float = 0.0
    lateral_offset: float = 0.0
    tension_grip: float = 0.0
    tension_anchor: float = 0.0
    tension_tail: float = 0.0
    hook_b_xyz: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    events: list[TubeEvent] = field(default_factory=list)
    _lying: list[tuple[Vec, float]] = field(default_factory=list)
    _grip: Vec = (0.0, 0.0)
    _eye: float = 0.0  # _eye_span of _grip, m
    _z: float = 0.0
    _end_dir: Vec = (1.0, 0.0)
    _lift_b: float = 0.0  # upward travel of the held tube since hook B went on, m

    def __post_init__(self) -> None:
        self.length = self.scene.tube.length
        self.radius = self.scene.tube.diameter / 2
        self.pin_a: Vec = self.scene.pin_a.center
        self.pin_b: Vec = self.scene.pin_b.center
        ang = math.radians(self.scene.tube.initial_direction_deg)
        u0 = (math.cos(ang), math.sin(ang))
        self._lying = [(self.pin_a, 0.0), (_along(self.pin_a, self.length, u0), self.length)]
        if self.start_offset_m != 0.0:
            off = self.start_offset_m
            shifted = (self.pin_a[0] - off * u0[1], self.pin_a[1] + off * u0[0])
            self._lying = [
                (self.pin_a, 0.0),
                (_along(shifted, TUBE_OFFSET_BEND_M, u0), TUBE_OFFSET_BEND_M),
                (_along(shifted, self.length, u0), self.length),
            ]
        self._end_dir = u0
        self._z = self.scene.heights.tube

    # -- where the tube is -------------------------------------------------------

    @property
    def end_direction(self) -> tuple[float, float]:
        """Unit direction of the tube where it passes the fingers, toward hook B (plate frame)."""
        return self._end_dir

    @property
    def grip_xy(self) -> Vec:
        """Where the fingers hold the tube (or last held it), plate frame, m."""
        return self._grip

    @property
    def lying_points(self) -> tuple[Vec, ...]:
        """The corners of the tube as it lies on the plate when not held, plate frame, m."""
        return tuple(p for p, _ in self._lying)

    @property
    def lying_z(self) -> float:
        """Height of the tube's centre line where it lies on the plate, m."""
        return self.scene.heights.tube

    def pull_on_fingers(self) -> Vec:
        """The force the held tube exerts on the fingers, in the plate's plane, N.

        The piece toward hook A pulls back along the route (against
        :attr:`end_direction`) with its tension; the tail pulls toward pin B
        once hook B is on it, and otherwise along the tube with its drag on
        the plate. Zero when the tube is not held.
        """
        if not self.held:
            return (0.0, 0.0)
        ux, uy = self._end_dir
        fx, fy = -self.tension_grip * ux, -self.tension_grip * uy
        tail = self.tension_tail
        if tail > 0.0:
            if self.hook_b_on:
                dx, dy = self.pin_b[0] - self._grip[0], self.pin_b[1] - self._grip[1]
                n = math.hypot(dx, dy)
                if n > 0.0:
                    ux, uy = dx / n, dy / n
            fx, fy = fx + tail * ux, fy + tail * uy
        return (fx, fy)

    def nearest(self, xy: Vec) -> tuple[float, Vec, float]:
        """The lying tube's material point nearest ``xy``.

        Returns:
            (s in m, that point's xy, its distance to ``xy`` in m).
        """
        best = (math.inf, 0.0, self._lying[0][0])
        x, y = xy
        for ((x0, y0), s0), ((x1, y1), s1) in zip(self._lying, self._lying[1:], strict=False):
            sx, sy = x1 - x0, y1 - y0
            n2 = sx * sx + sy * sy
            t = 0.0 if n2 == 0 else min(1.0, max(0.0, ((x - x0) * sx + (y - y0) * sy) / n2))
            q = (x0 + t * sx, y0 + t * sy)
            dist = math.hypot(x - q[0], y - q[1])
            if dist < best[0]:
                best = (dist, s0 + t * (s1 - s0), q)
        return best[1], best[2], best[0]

    # -- the update --------------------------------------------------------------------

    def grasp(self, t: float, s: float, lateral: float, vertical: float) -> None:
        """Both fingers have just closed on material point ``s``."""
        self.held = True
        self.s_g = min(max(s, MIN_PIECE_M), self.length - MIN_PIECE_M)
        self.lateral_offset = lateral
        self.v_offset = vertical
        self.sigma, self.theta, self.a = 0, 0.0, self.s_g
        self.events.append(TubeEvent(t, "grasp", f"grasped at s = {self.s_g * 1000:.1f} mm"))

    def release(self, t: float, reason: str, slipped: bool = False) -> None:
        """The fingers have lost the tube.

        With hook B on its pin this is the routine's release. Otherwise a tube
        let go above the plate falls: it is dropped. One that leaves the
        fingers while lying on the plate (opened on purpose, or slipped out
        under tension) stays where it lies: it is set down.
        """
        if not self.held:
            return
        self.held = False
        self._lay_down()
        on_plate = self._z + self.v_offset <= self.lying_z + SET_DOWN_HEIGHT_M
        if self.hook_b_on:
            self.events.append(TubeEvent(t, "release", f"released ({reason})"))
            self._settle_hooked(t)
        elif on_plate:
            kind = "slip_out" if slipped else "set_down"
            self.events.append(TubeEvent(t, kind, f"left on the plate: {reason}"))
        else:
            height = (self._z + self.v_offset) * 1000
            self.events.append(
                TubeEvent(t, "drop", f"tube dropped {height:.0f} mm above the plate: {reason}")
            )

    def step_held(self, t: float, grip_xy: Vec, z: float, load: GripLoad) -> None:
        """Advance the held tube to the fingers' new position (plate frame, m)."""
        moved = (grip_xy[0] - self._grip[0], grip_xy[1] - self._grip[1])
        dz = z - self._z
        self._grip, self._z = grip_xy, z
        self._eye = self._eye_span(grip_xy)
        ph = self.physics
        ea = ph.axial_stiffness_n
        if self.hook_a_on:
            self._update_route(grip_xy)
        else:
            self.sigma, self.theta = 0, 0.0
        tail_drag = self._tail_drag(moved)
        for _ in range(3):
            self._slip_grip(t, load.in_plane_n, ea, tail_drag)
            if not self.held:
                return
            if self.sigma != 0:
                self._capstan(ea)
        self._tensions(ea, tail_drag)
        if self.hook_a_on and self.tension_anchor > ph.hook_hold_n:
            self.hook_a_on = False
            self.events.append(
                TubeEvent(
                    t,
                    "hook_a_off",
                    f"hook A pulled off pin A ({self.tension_anchor:.2f} N > "
                    f"{ph.hook_hold_n:.2f} N)",
                )
            )
            self.sigma, self.theta = 0, 0.0
            self._tensions(ea, tail_drag)
        if self.hook_b_on and self.tension_tail > ph.hook_hold_n:
            self.hook_b_on = False
            self.events.append(
                TubeEvent(
                    t,
                    "hook_b_off",
                    f"hook B pulled off pin B ({self.tension_tail:.2f} N > {ph.hook_hold_n:.2f} N)",
                )
            )
        self._vertical(t, dz, load.vertical_n)
        self._hook_b(t)

    def _update_route(self, grip_xy: Vec) -> None:
        rt = taut_route(self.pin_a, grip_xy, self.circle, self.sigma, self.theta)
        r = self.circle.radius
        if rt.sigma != 0 and self.sigma == 0:
            # The string catches on the cylinder: split the material where it touches.
            t_a = rt.anchor_side - r * rt.theta / 2
            self.a = self.s_g * t_a / max(rt.length, 1e-9)
        elif rt.sigma == 0 and self.sigma != 0:
            self.a = self.s_g
        elif rt.sigma != 0:
            d_theta = rt.theta - self.theta
            # Tube laid on (or lifted off) the cylinder moves between the pieces at the
            # strain of the piece it comes from.
            src_strain = self._strain_finger() if d_theta > 0 else self._strain_anchor()
            self.a += r * d_theta / (1.0 + src_strain)
            self.a = min(max(self.a, MIN_PIECE_M), self.s_g - MIN_PIECE_M)
        self.sigma, self.theta = rt.sigma, rt.theta
        self._route_len = rt.length
        self._anchor_len = rt.length - self._free_tangent(grip_xy) if rt.sigma else rt.length
        self._end_dir = rt.end_direction

    def _free_tangent(self, xy: Vec) -> float:
        """Length of the straight piece from the cylinder to ``xy``, m."""
        (cx, cy), r = self.circle.center, self.circle.radius
        return math.sqrt(max(0.0, (xy[0] - cx) ** 2 + (xy[1] - cy) ** 2 - r * r))

    def _strain_anchor(self) -> float:
        return max(0.0, self._anchor_len - self.a) / self.a

    def _strain_finger(self) -> float:
        b = self.s_g - self.a
        return max(0.0, (self._route_len - self._anchor_len) - b) / b

    def _tail_drag(self, moved: Vec) -> float:
        """Plate friction on the free tail when the fingers drag it behind them, N."""
        if self.hook_b_on or moved[0] * self._end_dir[0] + moved[1] * self._end_dir[1] >= 0.0:
            return 0.0
        ph = self.physics
        return ph.plate_friction * ph.linear_weight_n_per_m * (self.length - self.s_g)

    def _finger_tension(self, s_g: float, ea: float) -> float:
        if not self.hook_a_on:
            return 0.0
        if self.sigma == 0:
            return ea * max(0.0, self._route_len - s_g) / s_g
        b = s_g - self.a
        return ea * max(0.0, (self._route_len - self._anchor_len) - b) / b

    def _tail_tension(self, s_g: float, ea: float, drag: float) -> float:
        if not self.hook_b_on:
            return drag
        m = self.length - s_g
        return ea * max(0.0, self._eye - m) / m

    def _eye_span(self, xy: Vec) -> float:
        """Distance from ``xy`` to where hook B's eye bears on pin B, m.

        The eye lets the tube's end come up to the hook tolerance closer
        than the pin's axis before the tail is loaded.
        """
        span = math.hypot(self.pin_b[0] - xy[0], self.pin_b[1] - xy[1])
        return max(0.0, span - self.physics.hook_tolerance_m)

    def _net(self, s: float, ea: float, drag: float) -> float:
        """Net pull on the held point if the fingers held material point ``s``, N (toward A > 0)."""
        return self._finger_tension(s, ea) - self._tail_tension(s, ea, drag)

    def _slip_grip(self, t: float, capacity: float, ea: float, drag: float) -> None:
        """Let the tube slip through the fingers until the net pull is within their capacity."""
        now = self._net(self.s_g, ea, drag)
        if abs(now) <= capacity:
            return
        lo_bound = (self.a if self.sigma else 0.0) + MIN_PIECE_M
        hi_bound = self.length - MIN_PIECE_M
        if now > capacity and not self.hook_b_on:
            # Free tail: EA (span - m) / m = capacity + drag has a closed form.
            span = self._route_len - (self._anchor_len if self.sigma else 0.0)
            m = span * ea / (ea + capacity + drag)
            s_new = m + (self.a if self.sigma else 0.0)
            if s_new >= hi_bound:
                self.s_g = hi_bound
                self.release(t, "the tube slipped out of the fingers toward hook A", slipped=True)
            else:
                self.s_g = s_new
            return
        if now > capacity:
            lo, hi, target = self.s_g, hi_bound, capacity
            if self._net(hi, ea, drag) > capacity:
                self.s_g = hi
                self.release(t, "the tube slipped out of the fingers toward hook A", slipped=True)
                return
        else:
            lo, hi, target = lo_bound, self.s_g, -capacity
            if self._net(lo, ea, drag) < target:
                self.s_g = lo
                return
        for _ in range(_BISECT):
            mid = 0.5 * (lo + hi)
            if self._net(mid, ea, drag) > target:
                lo = mid
            else:
                hi = mid
        self.s_g = 0.5 * (lo + hi)

    def _capstan(self, ea: float) -> None:
        """Move material round the cylinder where the tension ratio exceeds exp(mu theta)."""
        self.a = self._balanced_anchor(
            ea, self._anchor_len, self._route_len - self._anchor_len, self.s_g, self.a
        )

    def _balanced_anchor(
        self, ea: float, anchor_len: float, other_len: float, total: float, a0: float
    ) -> float:
        """Material of the anchor piece after capstan slip (Euler-Eytelwein), m.

        The anchor piece spans ``anchor_len`` of route and the other piece
        ``other_len``; together they hold ``total`` of material. Where one
        tension exceeds the other times exp(mu theta), material moves until the
        ratio is exactly that.
        """
        g = math.exp(self.physics.cylinder_friction * self.theta)

        def t_anchor(a: float) -> float:
            return ea * max(0.0, anchor_len - a) / a

        def t_other(a: float) -> float:
            return ea * max(0.0, other_len - (total - a)) / (total - a)

        lo, hi = MIN_PIECE_M, total - MIN_PIECE_M
        a0 = min(max(a0, lo), hi)
        anchor0, other0 = t_anchor(a0), t_other(a0)
        if other0 > g * anchor0:
            # The anchor piece gives material up: a falls until t_other = g t_anchor.
            lo, hi = lo, a0
            for _ in range(_BISECT):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if t_other(mid) > g * t_anchor(mid) else (mid, hi)
            return 0.5 * (lo + hi)
        if anchor0 > g * other0:
            lo, hi = a0, hi
            for _ in range(_BISECT):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if t_anchor(mid) > g * t_other(mid) else (lo, mid)
            return 0.5 * (lo + hi)
        return a0

    def _tensions(self, ea: float, drag: float) -> None:
        self.tension_grip = self._finger_tension(self.s_g, ea)
        if not self.hook_a_on:
            self.tension_anchor = 0.0
        elif self.sigma:
            self.tension_anchor = ea * self._strain_anchor()
        else:
            self.tension_anchor = self.tension_grip
        self.tension_tail = self._tail_tension(self.s_g, ea, drag)

    def _vertical(self, t: float, dz: float, vertical_capacity: float) -> None:
        """Lift or lower the held tube with the fingers, or let them slide along it."""
        ph = self.physics
        if self.hook_b_on and dz < 0:
            self._lift_b = max(0.0, self._lift_b + dz)
        if dz > 0 and self.hook_b_on:
            if vertical_capacity >= ph.hook_lift_n:
                self._lift_b += dz
                if self._lift_b >= ph.hook_lift_m:
                    self.hook_b_on = False
                    self.events.append(
                        TubeEvent(
                            t,
                            "hook_b_off",
                            f"hook B lifted off pin B (grip {vertical_capacity:.2f} N >= "
                            f"{ph.hook_lift_n:.2f} N, lifted {self._lift_b * 1000:.1f} mm)",
                        )
                    )
            else:
                self.v_offset -= dz
        elif dz > 0:
            weight = ph.linear_weight_n_per_m * self.length
            if weight > vertical_capacity:
                self.v_offset -= dz
        tube_z = self._z + self.v_offset
        if tube_z < self.lying_z:
            self.v_offset = self.lying_z - self._z
        if abs(self.v_offset) > ph.cavs_half_length_m:
            self.release(t, "the fingertips slid off the tube")

    def _hook_b(self, t: float) -> None:
        """Track hook B and hook it on pin B when lowered past the pin's top near its axis."""
        tail = self.length - self.s_g
        xy = _along(self._grip, tail, self._end_dir)
        z = self._z + self.v_offset
        prev_z = self.hook_b_xyz[2]
        self.hook_b_xyz = (xy[0], xy[1], z)
        if self.hook_b_on or math.isnan(prev_z):
            return
        top = self.scene.pin_b.height
        if prev_z >= top > z:
            miss = math.hypot(xy[0] - self.pin_b[0], xy[1] - self.pin_b[1])
            if miss <= self.physics.hook_tolerance_m:
                self.hook_b_on = True
                self._lift_b = 0.0
                self.events.append(
                    TubeEvent(t, "hook_b_on", f"hook B on pin B ({miss * 1000:.1f} mm off axis)")
                )
            else:
                self.events.append(
                    TubeEvent(
                        t,
                        "hook_b_miss",
                        f"hook B lowered {miss * 1000:.1f} mm from pin B's axis "
                        f"(tolerance {self.physics.hook_tolerance_m * 1000:.1f} mm)",
                    )
                )

    def _lay_down(self) -> None:
        """Record where the released tube lies, for a later grasp."""
        tail_end = _along(self._grip, self.length - self.s_g, self._end_dir)
        pts: list[tuple[Vec, float]] = [(self.pin_a, 0.0)] if self.hook_a_on else []
        pts += [(self._grip, self.s_g), (tail_end, self.length)]
        if not self.hook_a_on:
            pts.insert(0, (_along(self._grip, -self.s_g, self._end_dir), 0.0))
        self._lying = pts

    def _settle_hooked(self, t: float) -> None:
        """With both hooks on and the fingers off, let the tube balance round the cylinder."""
        ph = self.physics
        rt = taut_route(
            self.pin_a,
            self.pin_b,
            self.circle,
            self.sigma or self.scene.winding,
            self.theta or math.pi,
        )
        ea = ph.axial_stiffness_n
        slack = ph.hook_tolerance_m  # hook B's eye, as in _eye_span
        if rt.sigma == 0:
            self.sigma, self.theta = 0, 0.0
            tension = ea * max(0.0, rt.length - slack - self.length) / self.length
            self.tension_anchor = self.tension_tail = tension
        else:
            anchor_len = rt.length - self._free_tangent(self.pin_b)
            self.sigma, self.theta = rt.sigma, rt.theta
            a = self._balanced_anchor(
                ea, anchor_len, rt.length - slack - anchor_len, self.length, self.a
            )
            self.a = a
            self.tension_anchor = ea * max(0.0, anchor_len - a) / a
            b = self.length - a
            self.tension_tail = ea * max(0.0, rt.length - slack - anchor_len - b) / b
        self.tension_grip = 0.0
        for name, tension in (("A", self.tension_anchor), ("B", self.tension_tail)):
            if tension > ph.hook_hold_n:
                setattr(self, f"hook_{name.lower()}_on", False)
                self.events.append(
                    TubeEvent(
                        t,
                        f"hook_{name.lower()}_off",
                        f"hook {name} pulled off pin {name} after release "
                        f"({tension:.2f} N > {ph.hook_hold_n:.2f} N)",
                    )
                )

    def contact_arc(self) -> float:
        """The tube's contact arc on the cylinder now, rad (0 once hook A is off).

        A tube laid round the cylinder stays there on the plate when released;
        with both hooks on, the arc is that of the route pin A -> pin B.
        """
        return self.theta if self.hook_a_on and self.sigma != 0 else 0.0


def _along(p: Vec, distance: float, u: Vec) -> Vec:
    """The point ``distance`` from ``p`` along the unit vector ``u``, m."""
    return (p[0] + distance * u[0], p[1] + distance * u[1])
