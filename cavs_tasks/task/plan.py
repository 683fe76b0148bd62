"""Open-loop motion planning for slide-and-hold tasks on the plate (Sec. V-C).

The planner turns a scene and a named target into arm waypoints. It is pure
geometry: it assumes the tube lies on its nominal route (straight from pin A
before the wrap, round the cylinder after it) and that its strain is the one
the scene lists for each step. No sensor tells it where the tube really is,
as in the paper, where only the friction mode was under automatic control.

The tool points down (its z axis along -z of the base); its x axis is kept
along the tube, so the fingers close across it and the tube's pull is lateral
to the CAVS, and a lift pulls longitudinally (Sec. V-A).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from cavs_tasks.drivers.base import Pose
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.task.route import Circle, taut_route
from cavs_tasks.task.scene import DERIVED_POSES, MOTIONS, Scene

__all__ = ["Planner", "top_down"]

Vec = npt.NDArray[np.float64]

#: Angular spacing of the wrap's waypoints about the cylinder's axis, rad.
WRAP_STEP_RAD = math.radians(10.0)
#: Closest the fingers may come to the cylinder's axis, beyond its radius, m
#: (finger half-width plus margin; the gripper's size is not in the paper).
CYLINDER_CLEARANCE_M = 0.015


def top_down(direction: Sequence[float] | Vec) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a tool pointing down with its x axis along ``direction``.

    Args:
        direction: A horizontal direction (x, y) in the base frame.
    """
    yaw = math.atan2(float(direction[1]), float(direction[0]))
    return (math.cos(yaw / 2), math.sin(yaw / 2), 0.0, 0.0)


class Planner:
    """Waypoints for each motion of a slide-and-hold task on ``scene``.

    Every method returns waypoints after the start pose and raises
    :class:`~cavs_tasks.errors.SafetyLimitError` if one would leave the
    scene's workspace or hit the cylinder, before anything moves.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        r = scene.cylinder.diameter / 2 + scene.tube.diameter / 2
        self.circle = Circle(scene.cylinder.center, r)
        self._origin = np.asarray(scene.origin, dtype=np.float64)
        self._pin_a = np.asarray(scene.pin_a.center, dtype=np.float64)
        self._pin_b = np.asarray(scene.pin_b.center, dtype=np.float64)
        ang = math.radians(scene.tube.initial_direction_deg)
        self._u0 = np.array([math.cos(ang), math.sin(ang)])
        self.final_route = taut_route(self._pin_a, self._pin_b, self.circle, scene.winding, math.pi)
        if self.final_route.sigma != scene.winding:
            raise ConfigError(
                "plate.pin_b", "a pin the tube reaches round the cylinder", scene.pin_b.center
            )
        # nominal_start depends only on the (frozen) scene: each is planned once.
        self._nominal: dict[tuple[str, str | None], Pose] = {}

    # -- geometry in the plate frame ----------------------------------------

    @property
    def anchor_material(self) -> float:
        """Tube (m, unstretched) from hook A to where the final route leaves the cylinder.

        That piece is laid in SC at the wrap strain, and the capstan friction
        of the cylinder keeps it there afterwards.
        """
        return self.anchor_material_at(None)

    def anchor_material_at(self, strain: float | None) -> float:
        """:attr:`anchor_material` for an anchor laid at ``strain`` (None: the wrap strain), m."""
        _, _, at = self._departure()
        return at / (1.0 + (self.scene.strains.wrap if strain is None else strain))

    @property
    def hook_strain(self) -> float:
        """Strain of the tube between the cylinder and pin B once hook B is on pin B."""
        start, _, _ = self._departure()
        span = float(np.hypot(*(self._pin_b - start)))
        return span / (self.scene.tube.length - self.anchor_material) - 1.0

    def _base(self, xy: Vec, z: float, direction: Sequence[float] | Vec) -> Pose:
        p = self._origin + np.array([xy[0], xy[1], z])
        return Pose((float(p[0]), float(p[1]), float(p[2])), top_down(direction))

    def _plate_xy(self, pose: Pose) -> Vec:
        return pose.xyz[:2] - self._origin[:2]

    def _departure(self) -> tuple[Vec, Vec, float]:
        """Start point, direction and start arc length of the final route's last tangent."""
        rt = self.final_route
        u = np.asarray(rt.end_direction)
        t_end = math.sqrt(
            float((self._pin_b - self.circle.c) @ (self._pin_b - self.circle.c))
            - self.circle.radius**2
        )
        start = self._pin_b - t_end * u
        return start, u, rt.length - t_end

    def route_point(
        self, s: float, route: str, strain: float, anchor_strain: float | None = None
    ) -> tuple[Vec, Vec]:
        """Where material point ``s`` (m from hook A) lies.

        On the straight route the tube from pin A to ``s`` is stretched by
        ``strain``. On the wrapped route the anchor piece is at the wrap strain
        (or ``anchor_strain``, as measured) and the rest, up to ``s``, at ``strain``.

        Returns:
            (xy in the plate frame, unit direction of the tube there).
        """
        if route == "straight":
            return self._pin_a + s * (1.0 + strain) * self._u0, self._u0
        start, u, _ = self._departure()
        beyond = s - self.anchor_material_at(anchor_strain)
        if beyond <= 0.0:
            raise ConfigError(
                "grip_point.s", f"a point past the wrap (> {self.anchor_material:.3f} m)", s
            )
        return start + beyond * (1.0 + strain) * u, u

    def held_point(
        self,
        pose: Pose,
        route: str,
        strain: float | None = None,
        anchor_strain: float | None = None,
    ) -> float:
        """The material point (m from hook A) the fingers hold at ``pose``.

        Args:
            pose: The tool's pose.
            route: "straight" (before the wrap) or "wrapped".
            strain: The strain of the piece held behind the fingers (the
                scene's slide strain, as planned, if None).
            anchor_strain: On the wrapped route, the strain the anchor piece
                was laid at (the scene's wrap strain if None).
        """
        held = self.scene.strains.slide if strain is None else strain
        xy = self._plate_xy(pose)
        if route == "straight":
            return self.straight_span(pose) / (1.0 + held)
        start, u, _ = self._departure()
        return self.anchor_material_at(anchor_strain) + float((xy - start) @ u) / (1.0 + held)

    def straight_span(self, pose: Pose) -> float:
        """Length of the straight tube from pin A to the fingers at ``pose`` (unwrapped), m."""
        return float(np.hypot(*(self._plate_xy(pose) - self._pin_a)))

    # -- named targets --------------------------------------------------------

    def resolve_pose(self, target: str) -> Pose:
        """A named pose of the scene, or an explicit "x,y,z[,qx,qy,qz,qw]" in m.

        Raises:
            ConfigError: For an unknown name or a malformed explicit pose.
        """
        sc = self.scene
        h = sc.heights
        if target in DERIVED_POSES:
            s = sc.grip_point("grasp").s
            if target == "lift":
                xy, u = self.route_point(s, "straight", sc.strains.slide)
                return self._base(xy, h.tube, u)
            xy, u = self.route_point(s, "straight", 0.0)
            return self._base(xy, h.approach if target == "pregrasp" else h.tube, u)
        if target in sc.poses:
            return sc.poses[target]
        if "," in target:
            try:
                values = [float(v) for v in target.split(",")]
            except ValueError:
                values = []
            if len(values) in (3, 7):
                quat = values[3:] if len(values) == 7 else [1.0, 0.0, 0.0, 0.0]
                return Pose((values[0], values[1], values[2]), (quat[0], quat[1], quat[2], quat[3]))
            raise ConfigError("target", "x,y,z or x,y,z,qx,qy,qz,qw in m", target)
        raise ConfigError("target", f"a pose name in {list(sc.pose_names())} or x,y,z", target)

    def speed(self, motion: str) -> float:
        """Speed for a motion kind, m/s.

        Raises:
            ConfigError: For an unknown kind; the message lists the valid ones.
        """
        if motion not in self.scene.speeds:
            raise ConfigError("motion", f"one of {list(MOTIONS)}", motion)
        return self.scene.speeds[motion]

    # -- motions ----------------------------------------------------------------

    def move_to(self, start: Pose, target: str) -> list[Pose]:
        """A straight move to a named or explicit pose."""
        return self._checked("move_to", [self.resolve_pose(target)])

    def slide_along_tube(
        self,
        start: Pose,
        grip_point: str,
        short_of: float = 0.0,
        anchor_strain: float | None = None,
        held_strain: float | None = None,
    ) -> list[Pose]:
        """Slide the fingertips along the tube until ``grip_point`` is between them.

        Args:
            start: The tool's pose.
            grip_point: A grip point of the scene.
            short_of: Stop this much tube (m, unstretched) before the grip point.
            anchor_strain: The anchor piece's strain, as measured (the scene's
                wrap strain if None).
            held_strain: The held piece's strain while sliding, as measured
                (the scene's slide strain if None).
        """
        gp = self.scene.grip_point(grip_point)
        strain = self.scene.strains.slide if held_strain is None else held_strain
        xy, u = self.route_point(gp.s - short_of, gp.route, strain, anchor_strain)
        return self._checked("slide_along_tube", [self._base(xy, start.position[2], u)])

    def wrap_around_cylinder(self, start: Pose, strain: float | None = None) -> list[Pose]:
        """Carry the held point round the cylinder, keeping the tube's strain constant.

        The held material point is inferred from the start pose on the straight
        route. The waypoints follow the locus where the taut route's length is
        that point's length times (1 + wrap strain), from the start's polar
        angle about the cylinder until the route's arc reaches that of the
        final route; the last waypoint lies on the final route's last tangent.

        Args:
            start: The tool's pose.
            strain: The strain the tube is held at now, as measured (for
                example by :class:`~cavs_tasks.behaviours.prestretch.Prestretch`):
                the wrap keeps it, so the route keeps its present length. None
                plans with the scene's strains: the held point at the slide
                strain, then stretched to the wrap strain.
        """
        sc = self.scene
        xy0 = self._plate_xy(start)
        s_held = self.held_point(start, "straight", strain)
        target_len = s_held * (1.0 + (sc.strains.wrap if strain is None else strain))
        d_start, u_end, at = self._departure()
        if target_len <= at:
            raise ConfigError("wrap", f"a held point past {at:.3f} m of route", s_held)
        end_xy = d_start + (target_len - at) * u_end
        c = self.circle.c
        a0 = math.atan2(*(xy0 - c)[::-1])
        a1 = math.atan2(*(end_xy - c)[::-1])
        sweep = (a1 - a0) * sc.winding % (2 * math.pi)
        n = max(1, math.ceil(sweep / WRAP_STEP_RAD))
        waypoints: list[Pose] = []
        sigma, theta = 0, 0.0
        z = start.position[2]
        for k in range(1, n):
            alpha = a0 + sc.winding * sweep * k / n
            xy, sigma, theta, direction = self._on_locus(alpha, target_len, sigma, theta)
            waypoints.append(self._base(xy, z, direction))
        waypoints.append(self._base(end_xy, z, u_end))
        return self._checked("wrap_around_cylinder", waypoints)

    def _on_locus(
        self, alpha: float, length: float, sigma: int, theta: float
    ) -> tuple[Vec, int, float, tuple[float, float]]:
        """The point at polar angle ``alpha`` whose taut route has ``length`` (bisection).

        The bisection runs on plain floats (the same IEEE operations as on
        arrays, without numpy's per-call cost on two-element vectors).
        """
        c, r = self.circle.c, self.circle.radius
        (cx, cy), ux, uy = self.circle.center, math.cos(alpha), math.sin(alpha)
        pin_a = (float(self._pin_a[0]), float(self._pin_a[1]))
        lo, hi = r * 1.0001, length + float(np.hypot(*(self._pin_a - c)))
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            rt = taut_route(pin_a, (cx + mid * ux, cy + mid * uy), self.circle, sigma, theta)
            if rt.length < length:
                lo = mid
            else:
                hi = mid
        xy = np.array([cx + hi * ux, cy + hi * uy])
        rt = taut_route(pin_a, xy, self.circle, sigma, theta)
        return xy, rt.sigma, rt.theta, rt.end_direction

    def hook_on_pin(
        self, start: Pose, anchor_strain: float | None = None, held_strain: float | None = None
    ) -> list[Pose]:
        """Carry hook B over pin B, stretching the tube, and lower it onto the pin.

        The held point is inferred from the start pose on the final route's
        last tangent; hook B is the tube's end, ``length - s`` beyond the fingers.

        Args:
            start: The tool's pose.
            anchor_strain: The strain the anchor piece was laid at, as
                measured when wrapping (the scene's wrap strain if None).
            held_strain: The strain of the piece between the cylinder and the
                fingers, as measured (the scene's slide strain if None).
        """
        sc = self.scene
        _, u, _ = self._departure()
        s_held = self.held_point(start, "wrapped", held_strain, anchor_strain)
        tail = sc.tube.length - s_held
        over = self._pin_b - tail * u
        h = sc.heights
        return self._checked(
            "hook_on_pin",
            [
                self._base(self._plate_xy(start), h.hook_clear, u),
                self._base(over, h.hook_clear, u),
                self._base(over, h.hook_down, u),
            ],
        )

    def held_material(
        self, start: Pose, anchor_strain: float | None = None, held_strain: float | None = None
    ) -> float:
        """Unstretched length of the piece between the cylinder and the fingers at ``start``, m.

        The strains are as for :meth:`hook_on_pin`.
        """
        s_held = self.held_point(start, "wrapped", held_strain, anchor_strain)
        return s_held - self.anchor_material_at(anchor_strain)

    def hook_stretch(
        self, start: Pose, anchor_strain: float | None = None, held_strain: float | None = None
    ) -> float:
        """How far the plan's hooking stretches the piece held behind the fingers, m.

        With hook B over pin B (the second waypoint of :meth:`hook_on_pin`) the
        piece from where the final route leaves the cylinder to the fingers is
        stretched by its length there less its unstretched length, the held
        point inferred from ``start`` as :meth:`hook_on_pin` does. A robot
        that measures the real stretch (the pull over the piece's stiffness)
        knows from the difference how far off the plan hook B really is.
        ``anchor_strain`` and ``held_strain`` are as for :meth:`hook_on_pin`.
        """
        depart, u, _ = self._departure()
        s_held = self.held_point(start, "wrapped", held_strain, anchor_strain)
        over = self._pin_b - (self.scene.tube.length - s_held) * u
        return float((over - depart) @ u) - self.held_material(start, anchor_strain, held_strain)

    def release(self, start: Pose) -> list[Pose]:
        """Slide the fingertips up off the tube along the finger axis."""
        x, y, _ = start.position
        return self._checked(
            "release",
            [Pose((x, y, self.scene.origin[2] + self.scene.heights.release), start.orientation)],
        )

    def retreat(self, start: Pose, target: str = "home") -> list[Pose]:
        """Rise to the approach height, then move to ``target``."""
        x, y, z = start.position
        up = max(z, self.scene.origin[2] + self.scene.heights.approach)
        return self._checked(
            "retreat", [Pose((x, y, up), start.orientation), self.resolve_pose(target)]
        )

    def nominal_start(self, motion: str, grip_point: str | None = None) -> Pose:
        """Where the arm is when ``motion`` starts in the nominal routine (for pre-flight).

        Args:
            motion: A Planner method name: "move_to", "slide_along_tube",
                "wrap_around_cylinder", "hook_on_pin", "release" or "retreat".
            grip_point: For "slide_along_tube", the grip point slid to.

        Raises:
            ConfigError: For an unknown motion or grip point.
        """
        key = (motion, grip_point)
        if key not in self._nominal:
            self._nominal[key] = self._plan_nominal_start(motion, grip_point)
        return self._nominal[key]

    def _plan_nominal_start(self, motion: str, grip_point: str | None) -> Pose:
        home = (
            self.resolve_pose("home")
            if "home" in self.scene.poses
            else self.resolve_pose("pregrasp")
        )
        if motion == "move_to":
            return home
        if motion == "slide_along_tube":
            route = self.scene.grip_point(grip_point or "").route
            return (
                self.resolve_pose("lift")
                if route == "straight"
                else self.wrap_around_cylinder(self.nominal_start("wrap_around_cylinder"))[-1]
            )
        if motion == "wrap_around_cylinder":
            name = self._grip_point_on("straight", last=True)
            return self.slide_along_tube(self.resolve_pose("lift"), name)[-1]
        if motion == "hook_on_pin":
            name = self._grip_point_on("wrapped", last=True)
            return self.slide_along_tube(self.nominal_start("slide_along_tube", name), name)[-1]
        if motion == "release":
            return self.hook_on_pin(self.nominal_start("hook_on_pin"))[-1]
        if motion == "retreat":
            return self.release(self.nominal_start("release"))[-1]
        raise ConfigError(
            "motion",
            "one of move_to, slide_along_tube, wrap_around_cylinder, hook_on_pin, release, retreat",
            motion,
        )

    def _grip_point_on(self, route: str, last: bool) -> str:
        names = [n for n, g in self.scene.grip_points.items() if g.route == route]
        if not names:
            raise ConfigError(
                "grip_points", f"a grip point on the {route} route", None, show_got=False
            )
        ordered = sorted(names, key=lambda n: self.scene.grip_points[n].s)
        return ordered[-1] if last else ordered[0]

    def _checked(self, motion: str, waypoints: list[Pose]) -> list[Pose]:
        ws = self.scene.workspace
        keep_out = self.scene.cylinder.diameter / 2 + CYLINDER_CLEARANCE_M
        top = self.scene.origin[2] + self.scene.cylinder.height
        for i, wp in enumerate(waypoints):
            if not ws.contains(wp.position):
                raise SafetyLimitError(
                    f"{motion}.waypoint[{i}]",
                    f"a position inside the workspace {ws.lower}..{ws.upper} m",
                    wp.position,
                )
            rho = float(np.hypot(*(self._plate_xy(wp) - self.circle.c)))
            if rho < keep_out and wp.position[2] < top + CYLINDER_CLEARANCE_M:
                raise SafetyLimitError(
                    f"{motion}.waypoint[{i}]",
                    f"a position at least {keep_out:.3f} m from the cylinder's axis",
                    round(rho, 4),
                )
        return waypoints
