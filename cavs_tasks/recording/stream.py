"""``run.mcap`` and ``top_view.mp4``, written while a run goes, on the simulator or the robot.

The runner's recorder calls :meth:`RunRecording.on_step` after every step of
the friction loop and :meth:`RunRecording.on_tick` after every tree tick;
the recording takes what the robot interface shows (the newest frame of each
camera, the finger states, finger positions, TCP pose, the wrist wrench when
the robot has one) and so records a
robot run and a simulated run alike. Each topic is written at its source's
rate: a frame when a camera captured one, r_img when the loop measured a new
frame, the wrench when the sensor gave a new reading (at most once a loop
step), the tree's state (JSON) once a tick, the scene at the top view's
rate; modes, targets and the tree's diagnostic form when they change; the
referee's events at their times.

The file is written with the ``mcap`` library's writer, profile "ros2": each
channel has its ROS 2 schema (ros2msg text, :mod:`.msgdefs`) and CDR
messages (:mod:`.cdr`), so rosbag2, Foxglove and mcap-ros2-support's decoder
open it as a ROS 2 bag. The run thread only hands each message to one writer
thread (a bounded queue, so memory stays bounded); JPEG and video encoding,
which release the GIL, and the CDR encoding happen there, in the order the
run produced them. Chunks are LZ4-compressed: the JPEG frames that fill them
do not compress, and LZ4 costs a fraction of zstd's time on them.
"""

from __future__ import annotations

import json
import math
import queue
import threading
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import py_trees

from cavs_tasks.drivers.base import FINGERS, Finger, FrictionLoop, Robot
from cavs_tasks.errors import CavsError, StaleDataError
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode
from cavs_tasks.recording import cdr
from cavs_tasks.recording.markers import moving_markers, static_markers
from cavs_tasks.recording.msgdefs import MSGDEFS
from cavs_tasks.recording.options import RecordingOptions
from cavs_tasks.recording.scene_state import scene_state
from cavs_tasks.recording.top_view import TopView
from cavs_tasks.task.scene import Scene

if TYPE_CHECKING:
    from cavs_tasks.drivers.sim.tube import TubeModel

__all__ = ["MCAP_NAME", "STATUS_LEVELS", "TOPICS", "VIDEO_NAME", "RunRecording", "topic"]

MCAP_NAME = "run.mcap"
VIDEO_NAME = "top_view.mp4"
#: Batches (one a loop step or tick) waiting for the writer thread at most:
#: about 4 s of a run at 30 + 10 Hz, a few MB of frames.
QUEUE_DEPTH = 160

TOPICS: dict[str, str] = {
    "image_raw": "/fingertip/{finger}/image_raw",
    "image_jpeg": "/fingertip/{finger}/image_raw/compressed",
    "red_area": "/fingertip/{finger}/red_area",
    "r_img": "/fingertip/{finger}/r_img",
    "target_r_img": "/fingertip/{finger}/target_r_img",
    "friction_mode": "/fingertip/{finger}/friction_mode",
    "target_mode": "/fingertip/{finger}/target_mode",
    "finger_states": "/gripper/joint_states",
    "tcp_pose": "/tcp_pose_broadcaster/pose",
    "wrench": "/force_torque_sensor_broadcaster/wrench",
    "tree_state": "/cavs_tasks/tree_state",
    "tree_status": "/cavs_tasks/tree_status",
    "scene_static": "/cavs_tasks/scene/static",
    "scene": "/cavs_tasks/scene/markers",
    "top_view": "/cavs_tasks/top_view/compressed",
    "events": "/cavs_tasks/referee/events",
}
"""The recorded topics; image, r_img and state names are those of the ROS 2 topic table."""

#: ``diagnostic_msgs/DiagnosticStatus.level`` of a node's status, so that a
#: Foxglove plot of ``/cavs_tasks/tree_status.status[:]{name=="X"}.level`` reads
#: 0 success, 1 running, 2 failure, 3 not ticked (INVALID) -- the diagnostic
#: levels OK, WARN, ERROR, STALE.
STATUS_LEVELS = {"SUCCESS": 0, "RUNNING": 1, "FAILURE": 2, "INVALID": 3}

_JOINTS = tuple(f"{f.value}_finger" for f in FINGERS)
"""Joint names of the fingers in ``/gripper/joint_states``."""

_SCHEMAS = {
    "image_raw": "sensor_msgs/Image",
    "image_jpeg": "sensor_msgs/CompressedImage",
    "red_area": "geometry_msgs/Vector3Stamped",
    "r_img": "std_msgs/Float64",
    "target_r_img": "std_msgs/Float64",
    "friction_mode": "std_msgs/String",
    "target_mode": "std_msgs/String",
    "finger_states": "sensor_msgs/JointState",
    "tcp_pose": "geometry_msgs/PoseStamped",
    "wrench": "geometry_msgs/WrenchStamped",
    "tree_state": "std_msgs/String",
    "tree_status": "diagnostic_msgs/DiagnosticArray",
    "scene_static": "visualization_msgs/MarkerArray",
    "scene": "visualization_msgs/MarkerArray",
    "top_view": "sensor_msgs/CompressedImage",
    "events": "std_msgs/String",
}


def topic(key: str, finger: Finger | None = None) -> str:
    """The recorded topic called ``key`` (for ``finger`` where it has one)."""
    name = TOPICS[key]
    return name.format(finger=finger.value) if finger is not None else name


def _target_r_img(target: FrictionMode | None) -> float:
    """The r_img the loop drives a finger to (eq. 12: 40 % LC, 100 % SC); NaN without a target."""
    if target is None:
        return float("nan")
    return DEFAULT_THRESHOLDS.target(target)


class RunRecording:
    """Records one run to ``run.mcap`` and, with ``options.video``, ``top_view.mp4``.

    Args:
        run_dir: The run folder (created).
        options: What to record.
        scene: The task plate.
        robot: The robot the run drives (simulator or ROS 2).
        friction: The run's friction-mode loop.
        tube: The simulator's tube, drawn in the top view and the 3-D scene;
            None on the robot.
        frame_id: The robot's base frame.

    Raises:
        CavsError: If the run folder or its files cannot be written.
    """

    def __init__(
        self,
        run_dir: Path,
        options: RecordingOptions,
        scene: Scene,
        robot: Robot,
        friction: FrictionLoop,
        tube: TubeModel | None = None,
        frame_id: str = "base",
    ) -> None:
        import cv2

        self._cv2: Any = cv2
        self.options = options
        self.run_dir = run_dir
        self.scene = scene
        self.robot = robot
        self.friction = friction
        self.tube = tube
        self.frame_id = frame_id
        try:
            run_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise CavsError(
                "run folder", "a folder that can be written", str(run_dir), detail=str(exc)
            ) from None
        self._writer: Any = None
        self._schemas: dict[str, Any] = {}
        self._file: Any = None
        self._channels: dict[str, int] = {}
        if options.mcap:
            from mcap.well_known import MessageEncoding, Profile, SchemaEncoding
            from mcap.writer import CompressionType, Writer

            self._file = self._open(run_dir / MCAP_NAME)
            self._writer = Writer(self._file, compression=CompressionType.LZ4)
            self._writer.start(profile=Profile.ROS2, library="cavs_tasks")
            for name in sorted(set(_SCHEMAS.values())):
                self._schemas[name] = self._writer.register_schema(
                    name, SchemaEncoding.ROS2, MSGDEFS[name].encode()
                )
            self._cdr = MessageEncoding.CDR
        self._video: Any = None
        self._view: TopView | None = None
        if options.video:
            self._view = TopView(scene, options.top_view_px)
            size = (options.top_view_px, options.top_view_px)
            fourcc = cv2.VideoWriter.fourcc(*"mp4v")
            path = run_dir / VIDEO_NAME
            self._video = cv2.VideoWriter(str(path), fourcc, options.top_view_fps, size)
            if not self._video.isOpened():
                raise CavsError(VIDEO_NAME, "a video file OpenCV can write (mp4v)", str(path))
        self._jpeg = [int(cv2.IMWRITE_JPEG_QUALITY), options.jpeg_quality]
        self._image_key = "image_jpeg" if options.images == "jpeg" else "image_raw"
        self._seq = dict.fromkeys(FINGERS, -1)
        self._stamp = dict.fromkeys(FINGERS, float("nan"))
        self._wrench_stamp = float("nan")
        self._modes: dict[tuple[Finger, str], str] = {}
        self._step = ""
        self._last_nodes: list[tuple[str, str, str, str]] = []
        self._next_view = -float("inf")
        self._view_period = 1.0 / options.top_view_fps
        self._started = False
        self._error: BaseException | None = None
        self._pending: list[tuple[Callable[..., None], tuple[Any, ...]]] = []
        self._queue: queue.Queue[list[tuple[Callable[..., None], tuple[Any, ...]]] | None] = (
            queue.Queue(maxsize=QUEUE_DEPTH)
        )
        self._thread = threading.Thread(target=self._drain, name="run-recording", daemon=True)
        self._thread.start()

    @staticmethod
    def _open(path: Path) -> Any:
        try:
            return path.open("wb")
        except OSError as exc:
            raise CavsError(
                MCAP_NAME, "a file that can be written", str(path), detail=str(exc)
            ) from None

    # -- the run thread: take what the robot shows, hand it on ---------------------

    def on_step(self, now: float) -> None:
        """After a friction-loop step at ``now`` (s): new frames, states, positions, pose."""
        robot = self.robot
        writing = self._writer is not None
        # The first step writes the static scene and where the robot starts.
        new_state = not self._started
        if not self._started:
            self._started = True
            if writing:
                markers = static_markers(self.scene, now, self.frame_id)
                self._put(self._encoded, "scene_static", None, now, cdr.marker_array, markers)
        for f in FINGERS:
            frame = robot.cameras.latest(f)
            if frame is not None and frame.seq != self._seq[f]:
                self._seq[f] = frame.seq
                if writing and frame.image is not None:
                    self._put(self._image, f, frame.stamp, frame.image)
                elif writing and frame.red_area_px is not None:  # measured at the camera
                    self._put(self._red_area, f, frame.stamp, frame.red_area_px)
            state = self.friction.state(f)
            if state.stamp != self._stamp[f] and state.stamp == state.stamp:
                self._stamp[f] = state.stamp
                new_state = True
                if writing:
                    self._state(f, state.stamp, state.r_img, state.mode, state.target)
        if new_state and writing:
            positions = robot.gripper.positions()
            ns, frame_id = round(now * 1e9), self.frame_id
            self._put(
                self._encoded,
                "finger_states",
                None,
                now,
                cdr.joint_state,
                ns,
                frame_id,
                _JOINTS,
                [float(positions[f]) for f in FINGERS],
            )
            pose = robot.arm.pose()
            self._put(
                self._encoded,
                "tcp_pose",
                None,
                now,
                cdr.pose_stamped,
                ns,
                frame_id,
                pose.position,
                pose.orientation,
            )
        try:
            wrench = robot.wrench.latest() if writing and robot.wrench is not None else None
        except StaleDataError:  # a silent sensor is recorded as silence, never a crash
            wrench = None
        if wrench is not None and wrench.stamp != self._wrench_stamp:
            self._wrench_stamp = wrench.stamp
            self._put(
                self._encoded,
                "wrench",
                None,
                wrench.stamp,
                cdr.wrench_stamped,
                round(wrench.stamp * 1e9),
                self.frame_id,
                wrench.force,
                wrench.torque,
            )
        if now + 1e-9 >= self._next_view:
            self._next_view = max(now, self._next_view + self._view_period)
            self._scene(now)
        self._flush()

    def _state(
        self, f: Finger, stamp: float, r_img: float, mode: FrictionMode, target: FrictionMode | None
    ) -> None:
        self._put(self._encoded, "r_img", f, stamp, cdr.float64, float(r_img))
        self._put(self._encoded, "target_r_img", f, stamp, cdr.float64, _target_r_img(target))
        self._changes(f, stamp, mode, target)

    def _changes(
        self, f: Finger, t: float, mode: FrictionMode, target: FrictionMode | None
    ) -> bool:
        """Write ``f``'s classified and target modes at ``t`` where they changed; target changed?"""
        changed = False
        for key, value in (("friction_mode", mode.value), ("target_mode", target or "")):
            if self._modes.get((f, key)) != value:
                self._modes[(f, key)] = str(value)
                self._put(self._encoded, key, f, t, cdr.string, str(value))
                changed = changed or key == "target_mode"
        return changed

    def _scene(self, now: float) -> None:
        if self._writer is None and self._view is None:
            return
        state = scene_state(now, self._step, self.scene, self.robot, self.friction, self.tube)
        if self._writer is not None:
            markers = moving_markers(self.scene, state, self.frame_id)
            self._put(self._encoded, "scene", None, now, cdr.marker_array, markers)
        if self._view is not None:
            self._put(self._top_view, now, self._view.draw(state))

    def on_tick(self, now: float, tick: int, root: py_trees.behaviour.Behaviour, step: str) -> None:
        """After tree tick ``tick`` at ``now`` (s): every node's status and feedback."""
        self._step = step
        if self._writer is None:
            return
        # The tree sets targets: a new one is written at the tick that set it.
        for f in FINGERS:
            state = self.friction.state(f)
            if self._changes(f, now, state.mode, state.target):
                self._put(
                    self._encoded, "target_r_img", f, now, cdr.float64, _target_r_img(state.target)
                )
        nodes = [
            (str(n.name), type(n).__name__, n.status.value, str(n.feedback_message))
            for n in root.iterate()
        ]
        self._put(self._tree, now, tick, step, root.status.value, nodes)
        self._flush()

    def finish(self, summary: Mapping[str, Any]) -> None:
        """Write the referee's events and the summary, and close the files.

        Args:
            summary: The run's JSON summary, stored as the MCAP's
                ``cavs_tasks.summary`` metadata; its referee events (simulator
                or sim-node) are written to the events topic at their times.

        Raises:
            CavsError: If writing failed.
        """
        if self._writer is not None:
            for event in summary.get("referee", {}).get("events", ()):
                self._put(
                    self._encoded,
                    "events",
                    None,
                    float(event["t"]),
                    cdr.string,
                    json.dumps(event, sort_keys=True),
                )
            self._put(self._metadata, summary)
        self._flush()
        self._queue.put(None)
        self._thread.join()
        try:
            if self._writer is not None:
                self._writer.finish()
                self._file.close()
        except (OSError, ValueError) as exc:  # the footer could not be written
            self._error = self._error or exc
        finally:
            if self._video is not None:
                self._video.release()
        if self._error is not None:
            raise CavsError(
                MCAP_NAME,
                "a recording written in full",
                None,
                show_got=False,
                detail=f"{type(self._error).__name__}: {self._error}",
            ) from None

    # -- the writer thread -----------------------------------------------------------

    def _put(self, job: Callable[..., None], *args: Any) -> None:
        self._pending.append((job, args))

    def _flush(self) -> None:
        """Hand the jobs of this step or tick to the writer thread, as one batch."""
        if self._pending and self._error is None:
            self._queue.put(self._pending)
        self._pending = []

    def _drain(self) -> None:
        while True:
            batch = self._queue.get()
            if batch is None:
                return
            if self._error is not None:
                continue
            try:
                for job, args in batch:
                    job(*args)
            except Exception as exc:  # reported by finish(), in the run thread
                self._error = exc

    def _write(self, key: str, finger: Finger | None, t: float, data: bytes) -> None:
        name = topic(key, finger)
        channel = self._channels.get(name)
        if channel is None:
            schema = self._schemas[_SCHEMAS[key]]
            channel = self._writer.register_channel(name, self._cdr, schema)
            self._channels[name] = channel
        ns = max(0, round(t * 1e9))
        self._writer.add_message(channel, log_time=ns, data=data, publish_time=ns)

    def _encoded(
        self,
        key: str,
        finger: Finger | None,
        t: float,
        encode: Callable[..., bytes],
        *args: Any,
    ) -> None:
        self._write(key, finger, t, encode(*args))

    def _red_area(self, f: Finger, t: float, area_px: float) -> None:
        """The red area a camera measured, as its topic carries it: ``vector.y``, px.

        The frame keeps only the area, so ``vector.x`` (the camera's r_img) and
        ``vector.z`` (its SC reference) are NaN here; the loop's own r_img of
        that area is on the r_img topic.
        """
        ns, frame_id = round(t * 1e9), f"{f.value}_fingertip_camera"
        vector = (math.nan, float(area_px), math.nan)
        self._write("red_area", f, t, cdr.vector3_stamped(ns, frame_id, vector))

    def _image(self, f: Finger, t: float, image: Any) -> None:
        ns, frame_id = round(t * 1e9), f"{f.value}_fingertip_camera"
        if self._image_key == "image_jpeg":
            ok, buf = self._cv2.imencode(".jpg", image, self._jpeg)
            if not ok:
                raise CavsError(topic("image_jpeg", f), "a frame JPEG can encode", image.shape)
            data = cdr.compressed_image(ns, frame_id, "jpeg", buf.tobytes())
        else:
            h, w = image.shape[:2]
            data = cdr.image(ns, frame_id, h, w, "bgr8", w * 3, image.tobytes())
        self._write(self._image_key, f, t, data)

    def _top_view(self, t: float, image: Any) -> None:
        self._video.write(image)
        if self._writer is not None:
            ok, buf = self._cv2.imencode(".jpg", image, self._jpeg)
            if ok:
                data = cdr.compressed_image(round(t * 1e9), "top_view", "jpeg", buf.tobytes())
                self._write("top_view", None, t, data)

    def _tree(
        self, t: float, tick: int, step: str, status: str, nodes: list[tuple[str, str, str, str]]
    ) -> None:
        state = {
            "t": round(t, 6),
            "tick": tick,
            "step": step,
            "root_status": status,
            "nodes": [
                {"name": name, "type": kind, "status": st, "feedback": feedback}
                for name, kind, st, feedback in nodes
            ],
        }
        self._write("tree_state", None, t, cdr.string(json.dumps(state)))
        # The plottable form holds until the tree changes: written when a
        # status or a feedback changed (a few hundred times a routine, not
        # every tick: its encoding was a tenth of the recording's time).
        if nodes == self._last_nodes:
            return
        self._last_nodes = nodes
        statuses = [
            {
                "level": STATUS_LEVELS[st],
                "name": name,
                "message": feedback,
                "hardware_id": kind,
                "values": {"status": st},
            }
            for name, kind, st, feedback in nodes
        ]
        self._write("tree_status", None, t, cdr.diagnostic_array(round(t * 1e9), "", statuses))

    def _metadata(self, summary: Mapping[str, Any]) -> None:
        self._writer.add_metadata(
            "cavs_tasks.summary", {"json": json.dumps(summary, sort_keys=True)}
        )
