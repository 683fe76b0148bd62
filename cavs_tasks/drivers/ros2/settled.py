"""Frames for the friction loop that show the effect of the last finger command.

Sec. V-C's loop steps each finger once per frame, by a position step computed
from that frame's r_img. In-process, a frame is taken after the last step is
done. Over DDS it may not be: the frame is on the wire while the command is, and
a finger moving 1 mm at 30 mm/s is still on its way for a whole 30 Hz period.
Stepping again on a frame taken mid-move counts the unfinished part of the
step twice; near SC the model-based controller then overshoots d_SC and
overloads the CAVS (seen over ROS 2 under CPU load, in the real-time and the
sim-time runs alike).

:class:`SettledFrames` is the cameras as the friction loop sees them: the
newest frame of a finger, but only once it was taken at or after the stamp of
the first finger state at the finger's last commanded position
(:meth:`~cavs_tasks.drivers.ros2.gripper.Ros2Gripper.settling`). Until then it
keeps returning the frame it returned last, which the loop has already used
(same ``seq``), so the loop waits instead of stepping. If the finger has not
got there ``settle_timeout_s`` after the command, the newest frame is
returned regardless, so a finger that cannot reach its target (or a missing
finger state) never starves the loop; the loop's own staleness check still
applies to every frame returned.
"""

from __future__ import annotations

from cavs_tasks.drivers.base import FINGERS, Clock, Finger, Frame
from cavs_tasks.drivers.ros2.cameras import Ros2Cameras
from cavs_tasks.drivers.ros2.gripper import Ros2Gripper

__all__ = ["SettledFrames"]


class SettledFrames:
    """Implements :class:`cavs_tasks.drivers.base.FingertipCameras` for the friction loop.

    Args:
        cameras: The fingertip cameras.
        gripper: The gripper whose commands the frames must postdate.
        clock: The run's clock.
        timeout_s: Longest wait for a finger to reach its command, s (clock).
    """

    def __init__(
        self, cameras: Ros2Cameras, gripper: Ros2Gripper, clock: Clock, timeout_s: float
    ) -> None:
        self._cameras = cameras
        self._gripper = gripper
        self._clock = clock
        self._timeout_s = timeout_s
        self._last: dict[Finger, Frame | None] = {f: None for f in FINGERS}
        #: Calls that returned an older frame because the newest was taken mid-move.
        self.held_back = 0

    @property
    def rate_hz(self) -> float:
        """Nominal frame rate, Hz."""
        return self._cameras.rate_hz

    def latest(self, finger: Finger) -> Frame | None:
        """The newest frame of ``finger`` taken after its last command was reached (see above)."""
        newest = self._cameras.latest(finger)
        last = self._last[finger]
        if newest is None or last is None:
            self._last[finger] = newest
            return newest
        settled, commanded_at = self._gripper.settling(finger)
        ready = newest.stamp >= settled if settled is not None else False
        if ready or self._clock.now() - commanded_at >= self._timeout_s:
            self._last[finger] = newest
            return newest
        if newest.seq != last.seq:
            self.held_back += 1
        return last
