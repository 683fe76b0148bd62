"""``cavs-tasks camera-node`` over real DDS, reading real video files through OpenCV.

The files are fingertip frames painted by the project's renderer at known
deformations, written with ``cv2.VideoWriter`` as FFV1 (lossless): the red area
the node publishes must then be the detector's on the same frames exactly
(relative 1e-9). The JPEG stream is compared with a tolerance of 3 % of r_img
(JPEG quality 80 moved the red area of a decoded frame by up to 1.5 %, README).
The node runs in this process, in its own context; a second context observes.
Rates are judged from capture stamps, within 20 % (a loaded 2-core machine).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rclpy")

import cv2
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from ros2_helpers import (
    REPO,
    call_trigger,
    isolate_domain,
    observer,
    record,
    wait_for,
    write_config,
)
from sensor_msgs.msg import CameraInfo, CompressedImage, Image

from cavs_tasks.cli import _parser, main
from cavs_tasks.drivers.base import Finger
from cavs_tasks.drivers.ros2.conversions import (
    image_from_msg,
    jpeg_from_msg,
    red_area_from_msg,
    time_from_msg,
)
from cavs_tasks.errors import CalibrationError, FrameError
from cavs_tasks.nodes.camera_node import (
    CameraNode,
    ImageThrottle,
    load_references,
    options_from_args,
)
from cavs_tasks.nodes.capture import check_frame
from cavs_tasks.perception.calibration import calibrate, load_calibration, save_calibration
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.perception.render import FingertipRenderer, RenderConfig

pytestmark = [pytest.mark.ros2, pytest.mark.slow, pytest.mark.timeout(120)]

W, H = 160, 120
RATE_HZ = 30.0
DETECTOR = RedAreaDetector()


@pytest.fixture(autouse=True)
def _domain(monkeypatch: pytest.MonkeyPatch) -> int:
    return isolate_domain(monkeypatch)


def write_video(path: Path, deformations_mm: Any, width: int = W, height: int = H) -> list[Any]:
    """An FFV1 file of rendered fingertip frames at ``deformations_mm``; its frames."""
    renderer = FingertipRenderer(RenderConfig(width_px=width, height_px=height))
    frames = [renderer.render(float(d)) for d in deformations_mm]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"FFV1"), RATE_HZ, (width, height))
    assert writer.isOpened()
    for frame in frames:
        writer.write(frame)
    writer.release()
    return frames


@pytest.fixture(scope="module")
def videos(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("videos")
    long_path, short_path, big_path = (folder / n for n in ("long.avi", "short.avi", "big.avi"))
    long = write_video(long_path, np.linspace(1.0, 3.9, 75))  # 2.5 s at 30 Hz
    write_video(short_path, np.linspace(2.0, 3.5, 9))  # 0.3 s: loops often
    write_video(big_path, [3.0] * 5, width=200, height=150)
    return {"long": long_path, "short": short_path, "big": big_path, "long_frames": long}


@contextmanager
def camera_node(*argv: str) -> Iterator[CameraNode]:
    """camera-node in this process, parsed as the CLI parses it; always closed."""
    args = _parser().parse_args(["camera-node", "--size", f"{W}x{H}", *argv])
    node = CameraNode(options_from_args(args))
    try:
        node.begin()
        yield node
    finally:
        node.close()


def stamps(messages: list[Any]) -> list[float]:
    return [time_from_msg(m.header.stamp) for m in messages]


def rate_hz(messages: list[Any]) -> float:
    t = stamps(messages)
    return (len(t) - 1) / (t[-1] - t[0])


def status_of(diagnostics: list[Any], finger: str) -> list[Any]:
    return [
        s for d in diagnostics for s in d.status if s.name.endswith(f"{finger} fingertip camera")
    ]


def nearest_relative(value: float, areas: list[float]) -> float:
    return min(abs(value - a) / a for a in areas)


def test_raw_images_camera_info_red_area_calibration_and_an_ended_file(
    tmp_path: Path, videos: dict[str, Any]
) -> None:
    areas = [DETECTOR.red_area(f) for f in videos["long_frames"]]
    cal = tmp_path / "cal"
    with observer() as peer:
        images = record(peer, Image, "/fingertip/left/image_raw")
        infos = record(peer, CameraInfo, "/fingertip/left/camera_info")
        red = record(peer, Vector3Stamped, "/fingertip/left/red_area")
        diagnostics = record(peer, DiagnosticArray, "/diagnostics")
        node = camera_node(
            "--left",
            str(videos["long"]),
            "--right",
            str(videos["long"]),
            "--calibration-dir",
            str(cal),
            "--calibration-frames",
            "5",
        )
        with node:
            assert wait_for(lambda: len(red.all()) >= 20 and len(images.all()) >= 20, 10.0)
            answer = call_trigger(peer, "/fingertip_camera/calibrate")
            assert answer.success, answer.message
            # the file ends after 2.5 s: reported STALE, and the node goes on
            assert wait_for(
                lambda: any(
                    s.level == DiagnosticStatus.STALE and "ended" in s.message
                    for s in status_of(diagnostics.all(), "left")
                ),
                10.0,
            ), [s.message for s in status_of(diagnostics.all(), "left")]
            counted = len(red.all())
            assert call_trigger(peer, "/fingertip_camera/stop").success
            assert call_trigger(peer, "/fingertip_camera/start").success  # the file plays again
            assert wait_for(lambda: len(red.all()) >= counted + 10, 10.0)
    got_images, got_red = images.all(), red.all()
    first = got_images[0]
    assert (first.encoding, first.width, first.height) == ("bgr8", W, H)
    assert first.header.frame_id == "fingertip_left"
    t = stamps(got_images[:60])
    assert all(b > a for a, b in itertools.pairwise(t))
    assert rate_hz(got_images[:60]) == pytest.approx(RATE_HZ, rel=0.2)
    assert set(stamps(infos.all())) <= set(stamps(got_images))  # one CameraInfo with each image
    assert (infos.all()[0].width, infos.all()[0].height) == (W, H)
    # each image's red area is published with its capture stamp
    by_stamp = {time_from_msg(m.header.stamp): red_area_from_msg(m) for m in got_red}
    matched = [(m, by_stamp.get(time_from_msg(m.header.stamp))) for m in got_images[:20]]
    matched = [(m, r) for m, r in matched if r is not None]
    assert len(matched) >= 15  # reliable keep-last-1 may drop a sample under load
    for msg, reading in matched:
        assert reading.red_area_px == pytest.approx(
            DETECTOR.red_area(image_from_msg(msg)), rel=1e-9
        )
    # the red areas are the detector's on the file's frames (lossless codec)
    readings = [red_area_from_msg(m) for m in got_red]
    assert max(nearest_relative(r.red_area_px, areas) for r in readings) < 1e-9
    assert math.isnan(readings[0].r_img) and math.isnan(readings[0].sc_area_px)
    # the calibration: a record per finger, the median of 5 consecutive frames
    reference = json.loads(answer.message)["reference_px"]
    record_left = load_calibration(cal / "left.yaml")
    assert (record_left.finger, record_left.width_px, record_left.height_px) == ("left", W, H)
    assert record_left.sc_area_px == pytest.approx(reference["left"])
    assert min(areas) <= record_left.sc_area_px <= max(areas)
    assert load_calibration(cal / "right.yaml").finger == "right"
    after = [r for r in readings if not math.isnan(r.r_img)]
    assert after, "no r_img after the calibration"
    for r in after:
        assert r.sc_area_px == pytest.approx(record_left.sc_area_px)
        assert r.r_img == pytest.approx(r.red_area_px / r.sc_area_px)


def test_jpeg_throttled_with_the_loaded_calibration_and_a_camera_that_returns(
    tmp_path: Path, videos: dict[str, Any]
) -> None:
    cal = tmp_path / "cal"
    frames = videos["long_frames"]
    for finger in ("left", "right"):
        save_calibration(calibrate(finger, frames[-5:]), cal / f"{finger}.yaml")
    sc_left = load_calibration(cal / "left.yaml").sc_area_px
    short = tmp_path / "short.avi"
    short.write_bytes(videos["short"].read_bytes())
    config = write_config(tmp_path / "ros.yaml", {"camera_node": {"reconnect_period_s": 0.2}})
    with observer() as peer:
        jpeg = record(peer, CompressedImage, "/fingertip/right/image_raw/compressed")
        raw = record(peer, Image, "/fingertip/right/image_raw")
        infos = record(peer, CameraInfo, "/fingertip/right/camera_info")
        red_right = record(peer, Vector3Stamped, "/fingertip/right/red_area", depth=1000)
        red_left = record(peer, Vector3Stamped, "/fingertip/left/red_area", depth=1000)
        diagnostics = record(peer, DiagnosticArray, "/diagnostics")
        node = camera_node(
            "--left",
            str(short),
            "--right",
            str(videos["long"]),
            "--loop",
            "--images",
            "jpeg",
            "--image-rate",
            "10",
            "--calibration-dir",
            str(cal),
            "--config",
            str(config),
        )
        with node:
            assert wait_for(lambda: len(jpeg.all()) >= 12, 10.0)
            # the left camera's file vanishes: it cannot be reopened at its loop
            short.rename(tmp_path / "away.avi")
            assert wait_for(
                lambda: any(
                    s.level == DiagnosticStatus.ERROR and "cannot open" in s.message
                    for s in status_of(diagnostics.all(), "left")
                ),
                10.0,
            )
            right_during = len(red_right.all())
            left_during = len(red_left.all())
            time.sleep(0.5)
            assert len(red_right.all()) >= right_during + 10  # the other camera is not stalled
            assert len(red_left.all()) <= left_during + 1
            (tmp_path / "away.avi").rename(short)  # back: the camera goes on
            assert wait_for(lambda: len(red_left.all()) >= left_during + 15, 10.0)
            assert wait_for(
                lambda: any(
                    s.level == DiagnosticStatus.OK
                    and {v.key: v.value for v in s.values}["reconnects"] == "1"
                    for s in status_of(diagnostics.all(), "left")
                ),
                10.0,
            )
    assert raw.all() == []
    compressed = jpeg.all()
    assert rate_hz(compressed) == pytest.approx(10.0, rel=0.2)
    readings = [red_area_from_msg(m) for m in red_right.all()]
    assert rate_hz(red_right.all()[:45]) == pytest.approx(RATE_HZ, rel=0.2)  # full rate
    assert set(stamps(infos.all())) <= set(stamps(compressed))
    by_stamp = {r.stamp: r for r in readings}
    sc_right = load_calibration(cal / "right.yaml").sc_area_px
    for msg in compressed[:10]:
        image = jpeg_from_msg(msg)
        assert image.shape == (H, W, 3)
        reading = by_stamp[time_from_msg(msg.header.stamp)]
        assert reading.sc_area_px == pytest.approx(sc_right)  # loaded at start-up
        assert DETECTOR.red_area(image) / sc_right == pytest.approx(reading.r_img, abs=0.03)
    assert red_area_from_msg(red_left.all()[0]).sc_area_px == pytest.approx(sc_left)


def test_images_off_keeps_the_full_rate_red_area_and_a_wrong_size_is_reported(
    videos: dict[str, Any],
) -> None:
    with observer() as peer:
        topics = [
            (t, f"/fingertip/{f}/{n}")
            for f in ("left", "right")
            for t, n in (
                (Image, "image_raw"),
                (CompressedImage, "image_raw/compressed"),
                (CameraInfo, "camera_info"),
            )
        ]
        silent = [record(peer, t, name) for t, name in topics]
        red_left = record(peer, Vector3Stamped, "/fingertip/left/red_area", depth=1000)
        red_right = record(peer, Vector3Stamped, "/fingertip/right/red_area")
        diagnostics = record(peer, DiagnosticArray, "/diagnostics")
        node = camera_node(
            "--left",
            str(videos["long"]),
            "--right",
            str(videos["big"]),
            "--loop",
            "--images",
            "off",
        )
        with node:
            assert wait_for(lambda: len(red_left.all()) >= 45, 10.0)
            assert wait_for(lambda: status_of(diagnostics.all(), "right") != [], 5.0)
    assert [r.all() for r in silent] == [[] for _ in silent]
    assert rate_hz(red_left.all()[:45]) == pytest.approx(RATE_HZ, rel=0.2)
    assert red_right.all() == []
    right = status_of(diagnostics.all(), "right")[-1]
    assert right.level == DiagnosticStatus.ERROR
    assert "every frame rejected: right camera frame.shape: expected 120 x 160 x 3" in right.message
    assert "got (150, 200, 3)" in right.message


def test_a_record_for_another_size_finger_or_schema_is_refused(
    tmp_path: Path, videos: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    frames = videos["long_frames"][:3]
    left, right = Finger.LEFT, Finger.RIGHT
    save_calibration(calibrate("left", frames), tmp_path / "left.yaml")
    assert load_references(tmp_path, [left], W, H)[left].sc_area_px > 0
    with pytest.raises(CalibrationError) as caught:
        load_references(tmp_path, [left], 320, 240)
    assert caught.value.field.endswith("left.yaml: image")
    assert "320 x 240 px (--size)" in str(caught.value) and "160 x 120 px" in str(caught.value)
    save_calibration(calibrate("left", frames), tmp_path / "right.yaml")
    with pytest.raises(CalibrationError, match=r"right\.yaml: finger"):
        load_references(tmp_path, [right], W, H)
    data = yaml.safe_load((tmp_path / "left.yaml").read_text())
    data["schema_version"] = 2
    (tmp_path / "left.yaml").write_text(yaml.safe_dump(data))
    code = main(
        [
            "camera-node",
            "--left",
            str(videos["long"]),
            "--size",
            f"{W}x{H}",
            "--calibration-dir",
            str(tmp_path),
        ]
    )
    assert code == 2
    assert "left.yaml: schema_version: expected 1, got 2" in capsys.readouterr().err


def test_the_cli_runs_the_node_until_sigterm(tmp_path: Path, videos: dict[str, Any]) -> None:
    log = tmp_path / "camera_node.log"
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH")) if p),
    )
    argv = ["camera-node", "--left", str(videos["long"]), "--size", f"{W}x{H}", "--loop"]
    with observer() as peer, log.open("w") as out:
        red = record(peer, Vector3Stamped, "/fingertip/left/red_area")
        process = subprocess.Popen(
            [sys.executable, "-m", "cavs_tasks.cli", *argv],
            stdout=out,
            stderr=subprocess.STDOUT,
            env=env,
            cwd=REPO,
        )
        try:
            assert wait_for(lambda: len(red.all()) >= 5 or process.poll() is not None, 60.0)
            assert process.poll() is None, log.read_text()
            process.send_signal(signal.SIGTERM)
            assert process.wait(timeout=20) == 0, log.read_text()
        finally:
            if process.poll() is None:
                process.kill()
                process.wait()
    assert "camera-node running: left " in log.read_text()


@pytest.mark.parametrize(
    "argv, option, expected",
    [
        (["--left", "no_such_video.avi"], "--left", "a video file that exists"),
        (["--right", "-1"], "--right", "a device index >= 0"),
        (["--left", "0", "--rate", "0"], "--rate", "> 0 and <= 1000 Hz"),
        (["--left", "0", "--image-rate", "-2"], "--image-rate", "> 0 and <= 1000 Hz"),
        (["--left", "0", "--size", "0x10"], "--size", "each >= 1"),
        (["--left", "0", "--calibration-frames", "0"], "--calibration-frames", ">= 1"),
        (["--left", "0", "--duration", "nan"], "--duration", "a finite number"),
        (["--left", "0", "--images", "gif"], "--images", "invalid choice"),
        (["--left", "0", "--fourcc", "H264"], "--fourcc", "invalid choice"),
    ],
)
def test_a_bad_option_exits_2_naming_it(
    argv: list[str], option: str, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["camera-node", *argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and expected in err and "Traceback" not in err


def test_no_camera_exits_2_naming_the_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["camera-node", "--images", "off"]) == 2
    assert "--left/--right: expected at least one camera SOURCE" in capsys.readouterr().err


def test_a_frame_of_another_layout_is_a_named_frame_error() -> None:
    grey = np.zeros((H, W), np.uint8)
    with pytest.raises(FrameError) as caught:
        check_frame(grey, W, H, "left camera frame")
    assert caught.value.field == "left camera frame.shape"
    with pytest.raises(FrameError, match="dtype"):
        check_frame(np.zeros((H, W, 3), np.float32), W, H, "left camera frame")
    with pytest.raises(FrameError, match=r"expected 120 x 160 x 3 \(--size 160x120\)"):
        check_frame(np.zeros((H, W + 1, 3), np.uint8), W, H, "left camera frame")


def test_the_throttle_keeps_every_third_frame_of_30_hz_at_10_hz() -> None:
    throttle = ImageThrottle(10.0, 30.0)
    jitter = np.random.default_rng(0).uniform(-0.004, 0.004, 90)
    kept = [i for i in range(90) if throttle.due(100.0 + i / 30.0 + jitter[i])]
    assert kept == list(range(0, 90, 3))
    every = ImageThrottle(None, 30.0)
    assert all(every.due(i / 30.0) for i in range(10))
