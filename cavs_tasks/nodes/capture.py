"""One fingertip camera read through OpenCV's ``VideoCapture``, in its own thread.

A :class:`Camera` opens its :class:`~cavs_tasks.nodes.sources.CameraSource`, reads
frames, checks each one and hands it with its capture stamp to a callback. It
imports no rclpy: the node (:mod:`cavs_tasks.nodes.camera_node`) gives it a clock
and a callback that publishes.

Sources. A V4L2 device (``cv2.CAP_V4L2``) is asked for ``fourcc`` (MJPG or YUYV,
what small USB cameras deliver), the size and the rate; it paces itself (``read()``
blocks until its next frame) and every frame it delivers is used. A video file
(OpenCV's FFmpeg backend) is paced to the rate on the monotonic clock; at its end
it is reopened from the start with ``loop``, else the camera reports
:attr:`CameraState.ENDED` until started again. The PyPI OpenCV wheels are built
without GStreamer, so GStreamer pipelines are not sources.

Capture stamp: the time on the node's clock just after ``read()`` returns. A UVC
camera without hardware stamps offers nothing better on that clock: the kernel's
buffer time (OpenCV's ``CAP_PROP_POS_MSEC`` on V4L2) is on ``CLOCK_MONOTONIC``, not
the ROS clock, and marks the USB transfer, not the exposure; a video file has no
wall time at all. The stamp thus lags the exposure by the camera's latency
(transfer and decoding; not measured here) plus the read's scheduling delay.

Bad input is never a crash. A frame of another size or not H x W x 3 uint8 BGR
is rejected with a :class:`~cavs_tasks.errors.FrameError` naming the field, what
was expected and what came; it is counted and skipped, never resized. A device
that delivers another encoding than asked is reported the same way (its frames,
converted to BGR by OpenCV, are still used). A source that cannot be opened or
stops delivering (``read()`` fails) is released and reopened every
``reconnect_period_s``; the camera reports :attr:`CameraState.LOST` meanwhile
and goes on when it is back. An exception in the callback is counted and kept
for the report, and the thread goes on.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import cv2

from cavs_tasks.errors import CavsError, FrameError
from cavs_tasks.nodes.sources import CameraSource, SourceKind
from cavs_tasks.perception.image import BgrImage, check_bgr_image

__all__ = [
    "FOURCCS",
    "Camera",
    "CameraState",
    "CameraStatus",
    "CaptureSettings",
    "check_frame",
    "fourcc_text",
]

FOURCCS = ("MJPG", "YUYV")
"""The device encodings asked for: what small USB (UVC) cameras deliver."""

#: The window over which the delivery rate is counted, s (as the backend's, reporting).
_RATE_WINDOW_S = 2.0


class CameraState(StrEnum):
    """What a camera is doing."""

    OPENING = "opening"
    """Not opened yet."""
    RUNNING = "running"
    """Open and delivering (or about to)."""
    LOST = "lost"
    """Could not be opened, or stopped delivering: reopened every reconnect period."""
    ENDED = "ended"
    """A video file played to its end (no loop)."""
    STOPPED = "stopped"
    """Released on request (the node's stop service)."""


@dataclass(frozen=True)
class CaptureSettings:
    """How a camera is read.

    Args:
        width: Frame width every frame must have, px.
        height: Frame height, px.
        rate_hz: Frames per second asked of a device, and the pace of a file, Hz.
        fourcc: The encoding asked of a device, one of :data:`FOURCCS`.
        loop: A video file starts again at its end (else it ends).
        reconnect_period_s: A source that is not delivering is reopened this often, s.
    """

    width: int
    height: int
    rate_hz: float
    fourcc: str = "MJPG"
    loop: bool = False
    reconnect_period_s: float = 1.0


@dataclass(frozen=True)
class CameraStatus:
    """A snapshot of one camera, for ``/diagnostics``.

    Args:
        source: The source as given.
        state: What it is doing.
        problem: Why it is lost or ended ("" otherwise).
        captured: Frames read.
        accepted: Frames that passed the checks and were handed on.
        rejected: Frames rejected (wrong size or layout).
        last_rejection: The named error of the last rejection ("" if none).
        callback_errors: Frames whose callback raised.
        last_callback_error: The last such error ("" if none).
        reconnects: Times the source was reopened after it was lost.
        rate_hz: Frames accepted per second over the last 2 s of the monotonic clock.
        newest_stamp: Capture stamp of the newest accepted frame, s (NaN before the first).
        encoding: The device's negotiated fourcc ("" for a file or before opening).
    """

    source: str
    state: CameraState
    problem: str
    captured: int
    accepted: int
    rejected: int
    last_rejection: str
    callback_errors: int
    last_callback_error: str
    reconnects: int
    rate_hz: float
    newest_stamp: float
    encoding: str


def fourcc_text(code: float) -> str:
    """The four characters of an OpenCV ``CAP_PROP_FOURCC`` value ("" for 0)."""
    value = int(code)
    return "".join(chr((value >> (8 * i)) & 0xFF) for i in range(4)) if value else ""


def check_frame(frame: object, width: int, height: int, field: str) -> BgrImage:
    """``frame`` if it is an H x W x 3 uint8 BGR image of ``width`` x ``height`` px.

    Raises:
        FrameError: Naming ``field`` and the first problem (type, dtype, shape,
            channels, size), what was expected and what came.
    """
    image = check_bgr_image(frame, field)
    if image.shape[:2] != (height, width):
        raise FrameError(
            f"{field}.shape", f"{height} x {width} x 3 (--size {width}x{height})", image.shape
        )
    return image


class Camera:
    """One camera read in its own daemon thread (see the module docstring).

    Args:
        name: The camera's name in errors and reports ("left").
        source: What to read.
        settings: Size, rate, encoding, loop and reconnect period.
        now: The clock that stamps frames, s (the node's).
        on_frame: Called in the camera's thread with each accepted frame and its stamp (s).
    """

    def __init__(
        self,
        name: str,
        source: CameraSource,
        settings: CaptureSettings,
        now: Callable[[], float],
        on_frame: Callable[[BgrImage, float], None],
    ) -> None:
        self.name = name
        self.source = source
        self.settings = settings
        self._is_file = source.kind is SourceKind.FILE
        self._now = now
        self._on_frame = on_frame
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._wanted = True
        self._closing = False
        self._state = CameraState.OPENING
        self._problem = ""
        self._captured = self._accepted = self._rejected = 0
        self._last_rejection = ""
        self._callback_errors = 0
        self._last_callback_error = ""
        self._reconnects = 0
        self._was_lost = False
        self._read_since_open = 0
        self._arrivals: deque[float] = deque()
        self._newest = float("nan")
        self._encoding = ""
        self._thread = threading.Thread(target=self._run, name=f"camera-{name}", daemon=True)

    # -- control (any thread) ---------------------------------------------------------

    def begin(self) -> None:
        """Start the camera's thread (once)."""
        self._thread.start()

    def start(self) -> None:
        """Open the source again if it was stopped or ended (a file plays from its start)."""
        with self._wake:
            self._wanted = True
            if self._state is CameraState.ENDED:
                self._state = CameraState.OPENING
            self._wake.notify_all()

    def stop(self) -> None:
        """Release the source; it is reopened by :meth:`start`."""
        with self._wake:
            self._wanted = False
            self._wake.notify_all()

    def close(self, timeout_s: float = 2.0) -> None:
        """End the thread and release the source. Idempotent."""
        with self._wake:
            self._closing = True
            self._wake.notify_all()
        if self._thread.is_alive():
            self._thread.join(timeout_s)

    def status(self) -> CameraStatus:
        """A snapshot of the camera's state and counters."""
        with self._lock:
            self._prune(time.monotonic())
            return CameraStatus(
                source=str(self.source),
                state=self._state,
                problem=self._problem,
                captured=self._captured,
                accepted=self._accepted,
                rejected=self._rejected,
                last_rejection=self._last_rejection,
                callback_errors=self._callback_errors,
                last_callback_error=self._last_callback_error,
                reconnects=self._reconnects,
                rate_hz=len(self._arrivals) / _RATE_WINDOW_S,
                newest_stamp=self._newest,
                encoding=self._encoding,
            )

    # -- the camera's thread ----------------------------------------------------------

    def _prune(self, now: float) -> None:
        while self._arrivals and self._arrivals[0] < now - _RATE_WINDOW_S:
            self._arrivals.popleft()

    def _set(self, state: CameraState, problem: str = "") -> None:
        with self._lock:
            self._state, self._problem = state, problem

    def _wait(self, seconds: float | None) -> bool:
        """Sleep up to ``seconds`` (None: until woken); whether the thread should go on."""
        with self._wake:
            if not self._closing:
                self._wake.wait(seconds)
            return not self._closing

    def _idle(self) -> bool:
        """Whether the camera waits for :meth:`start` (stopped, or a file that ended)."""
        with self._lock:
            if not self._wanted:
                self._state, self._problem = CameraState.STOPPED, ""
                return True
            return self._state is CameraState.ENDED

    def _open(self) -> cv2.VideoCapture | None:
        s = self.settings
        target = self.source.target
        if self._is_file:
            capture = cv2.VideoCapture(str(target), cv2.CAP_FFMPEG)
        else:
            capture = cv2.VideoCapture(target, cv2.CAP_V4L2)
            if capture.isOpened():
                capture.set(cv2.CAP_PROP_FOURCC, cv2.VideoWriter.fourcc(*s.fourcc))
                capture.set(cv2.CAP_PROP_FRAME_WIDTH, s.width)
                capture.set(cv2.CAP_PROP_FRAME_HEIGHT, s.height)
                capture.set(cv2.CAP_PROP_FPS, s.rate_hz)
        if not capture.isOpened():
            capture.release()
            return None
        encoding = "" if self._is_file else fourcc_text(capture.get(cv2.CAP_PROP_FOURCC))
        with self._lock:
            self._encoding = encoding
        if encoding and encoding != s.fourcc:
            self._reject(
                FrameError(
                    f"{self.name} camera.fourcc",
                    s.fourcc,
                    encoding,
                    detail="the device chose another encoding",
                )
            )
        return capture

    def _reject(self, error: CavsError) -> None:
        with self._lock:
            self._rejected += 1
            self._last_rejection = str(error)

    def _run(self) -> None:
        capture: cv2.VideoCapture | None = None
        period = 1.0 / self.settings.rate_hz
        due = 0.0
        try:
            while True:
                if self._idle():
                    if capture is not None:
                        capture.release()
                        capture = None
                    if not self._wait(None):
                        return
                    continue
                if capture is None:
                    capture = self._open()
                    if capture is None:
                        self._was_lost = True
                        self._set(
                            CameraState.LOST,
                            f"cannot open {self.source}: retrying every "
                            f"{self.settings.reconnect_period_s:g} s",
                        )
                        if not self._wait(self.settings.reconnect_period_s):
                            return
                        continue
                    with self._lock:
                        if self._was_lost:
                            self._reconnects += 1
                        self._was_lost = False
                    self._set(CameraState.RUNNING)
                    self._read_since_open = 0
                    due = time.monotonic()
                if self._is_file:
                    delay = due - time.monotonic()
                    if delay > 0 and not self._wait(delay):
                        return
                    due = max(due + period, time.monotonic() - period)
                    with self._lock:
                        if not self._wanted or self._closing:
                            continue
                ok, frame = capture.read()
                stamp = self._now()
                if not ok:
                    capture.release()
                    capture = None
                    self._lost_frame()
                    continue
                self._deliver(frame, stamp)
        finally:
            if capture is not None:
                capture.release()

    def _lost_frame(self) -> None:
        """After a failed ``read()``: a file loops or ends, a device is lost until reopened.

        A device is lost whenever a read fails; a looping file only when it failed before
        its first frame since it was opened (no readable frame), so it is never reopened
        in a busy loop. A lost source waits a reconnect period.
        """
        if self._is_file and self.settings.loop and self._read_since_open:
            self._set(CameraState.OPENING)
            return
        if self._is_file and not self.settings.loop:
            frames = self._read_since_open
            self._set(CameraState.ENDED, f"video file ended after {frames} frames (no --loop)")
            return
        self._was_lost = True
        self._set(
            CameraState.LOST,
            f"{self.source} stopped delivering frames: reopening every "
            f"{self.settings.reconnect_period_s:g} s",
        )
        self._wait(self.settings.reconnect_period_s)

    def _deliver(self, frame: object, stamp: float) -> None:
        s = self.settings
        self._read_since_open += 1
        with self._lock:
            self._captured += 1
        try:
            image = check_frame(frame, s.width, s.height, f"{self.name} camera frame")
        except FrameError as exc:
            self._reject(exc)
            return
        with self._lock:
            self._accepted += 1
            self._newest = stamp
            now = time.monotonic()
            self._arrivals.append(now)
            self._prune(now)
        try:
            self._on_frame(image, stamp)
        except Exception as exc:  # reported, never the end of the camera
            with self._lock:
                self._callback_errors += 1
                self._last_callback_error = f"{type(exc).__name__}: {exc}"
