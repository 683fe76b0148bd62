"""A planner for tree tests without a scene: named poses in, one waypoint per motion out."""

from __future__ import annotations

from collections.abc import Mapping

from cavs_tasks.drivers.base import Pose, Workspace
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.testing.fakes import DEFAULT_WORKSPACE

__all__ = ["FakePlanner"]

#: Where every motion starts in the fake's nominal routine, m: inside the fake arm's box.
HOME = Pose((0.4, 0.0, 0.3))


class FakePlanner:
    """Implements :class:`cavs_tasks.behaviours.motions.MotionPlanner` from a table of poses.

    ``move_to`` and ``retreat`` go to a named pose; each tube motion goes to
    the pose named after its method (``"slide_along_tube:<grip point>"``,
    ``"wrap_around_cylinder"``, ``"hook_on_pin"``, ``"release"``), or stays
    where it starts if the table has none. Every call is recorded.

    Args:
        poses: Named poses, base frame, m (``"home"`` is added if missing).
        speed_m_s: The speed of every motion kind, m/s.
        workspace: Waypoints outside this box raise SafetyLimitError, as the
            real planner's do (the fake arm's box by default).
    """

    def __init__(
        self,
        poses: Mapping[str, Pose] | None = None,
        speed_m_s: float = 0.05,
        workspace: Workspace = DEFAULT_WORKSPACE,
    ) -> None:
        self.poses = {"home": HOME, **(poses or {})}
        self.speed_m_s = speed_m_s
        self.workspace = workspace
        self.calls: list[tuple[str, ...]] = []
        """Every planning call: (method, its name arguments)."""

    def resolve_pose(self, target: str) -> Pose:
        """A named pose.

        Raises:
            ConfigError: For a name not in the table.
        """
        if target not in self.poses:
            raise ConfigError("target", f"a pose name in {sorted(self.poses)}", target)
        return self.poses[target]

    def speed(self, motion: str) -> float:
        """The one speed, m/s, whatever the kind."""
        return self.speed_m_s

    def nominal_start(self, motion: str, grip_point: str | None = None) -> Pose:
        """Home: the fake's nominal routine starts every motion there."""
        return self.poses["home"]

    def move_to(self, start: Pose, target: str) -> list[Pose]:
        """One waypoint: the named pose."""
        self.calls.append(("move_to", target))
        return self._checked([self.resolve_pose(target)])

    def retreat(self, start: Pose, target: str = "home") -> list[Pose]:
        """One waypoint: the named pose."""
        self.calls.append(("retreat", target))
        return self._checked([self.resolve_pose(target)])

    def slide_along_tube(
        self,
        start: Pose,
        grip_point: str,
        short_of: float = 0.0,
        anchor_strain: float | None = None,
        held_strain: float | None = None,
    ) -> list[Pose]:
        """One waypoint: the pose named ``slide_along_tube:<grip_point>``, or ``start``.

        A ``short_of`` other than 0 is recorded with the call; the strains are not.
        """
        self.calls.append(
            ("slide_along_tube", grip_point)
            if not short_of
            else ("slide_along_tube", grip_point, f"{short_of:g}")
        )
        return self._checked([self.poses.get(f"slide_along_tube:{grip_point}", start)])

    def wrap_around_cylinder(self, start: Pose, strain: float | None = None) -> list[Pose]:
        """One waypoint: the pose named ``wrap_around_cylinder``, or ``start``; records strain."""
        return self._named("wrap_around_cylinder", start, strain)

    def hook_on_pin(
        self, start: Pose, anchor_strain: float | None = None, held_strain: float | None = None
    ) -> list[Pose]:
        """One waypoint: the pose named ``hook_on_pin``, or ``start``; records ``anchor_strain``."""
        return self._named("hook_on_pin", start, anchor_strain)

    def release(self, start: Pose) -> list[Pose]:
        """One waypoint: the pose named ``release``, or ``start``."""
        return self._named("release", start)

    def _named(self, method: str, start: Pose, strain: float | None = None) -> list[Pose]:
        self.calls.append((method,) if strain is None else (method, f"{strain:g}"))
        return self._checked([self.poses.get(method, start)])

    def _checked(self, waypoints: list[Pose]) -> list[Pose]:
        for pose in waypoints:
            if not self.workspace.contains(pose.position):
                raise SafetyLimitError("waypoint", "a pose inside the workspace", pose.position)
        return waypoints
