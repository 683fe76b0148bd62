"""run.mcap and top_view.mp4 of `cavs-tasks run`, read back by an independent reader."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from mcap_check import expected_topics, read_all

from cavs_tasks.cli import main
from cavs_tasks.errors import CavsError
from cavs_tasks.recording import FOXGLOVE_LAYOUT, NO_RECORDING, RecordingOptions
from cavs_tasks.runtime.runner import RunSettings
from cavs_tasks.runtime.session import sim_runner


@pytest.fixture(scope="module")
def routine_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """The tube routine through the CLI with the default recording and --video."""
    out = tmp_path_factory.mktemp("routine") / "run"
    assert main(["run", "tube-routine", "--quiet", "--video", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return out, summary


def test_every_topic_is_present_and_every_message_decodes(
    routine_run: tuple[Path, dict[str, Any]],
) -> None:
    out, summary = routine_run
    schemas, messages, metadata = read_all(out / "run.mcap")
    expected = expected_topics("jpeg", video=True)
    assert {t: schemas.get(t) for t in expected} == expected
    missing = [t for t in expected if not messages.get(t)]
    assert not missing, f"topics without messages: {missing}"
    sim_time = summary["sim_time_s"]
    # Each topic at its source's rate over the whole run (the run's last 0.5 s
    # settle has no loop step): frames and r_img at the 30 Hz camera rate,
    # the tree at its 10 Hz tick, the scene and the top view at 10 fps.
    for f in ("left", "right"):
        frames = messages[f"/fingertip/{f}/image_raw/compressed"]
        assert _span_s(frames) >= sim_time - 1.0
        assert _rate_hz(frames) == pytest.approx(30.0, rel=0.01)
        assert _rate_hz(messages[f"/fingertip/{f}/r_img"]) == pytest.approx(30.0, rel=0.01)
        image = cv2.imdecode(np.frombuffer(frames[100][1].data, np.uint8), cv2.IMREAD_COLOR)
        assert image.shape == (240, 320, 3)
        assert frames[100][1].format == "jpeg"
        values = [m.data for _, m in messages[f"/fingertip/{f}/r_img"]]
        assert min(values) < 0.5 and max(values) > 0.9
        assert {m.data for _, m in messages[f"/fingertip/{f}/target_mode"]} >= {"LC", "SC"}
    assert len(messages["/cavs_tasks/tree_state"]) == summary["ticks"]
    assert _rate_hz(messages["/cavs_tasks/top_view/compressed"]) >= 10.0 - 1e-6
    assert _rate_hz(messages["/cavs_tasks/scene/markers"]) >= 10.0 - 1e-6
    assert _span_s(messages["/cavs_tasks/top_view/compressed"]) >= sim_time - 1.0
    last_state = json.loads(messages["/cavs_tasks/tree_state"][-1][1].data)
    assert last_state["root_status"] == "SUCCESS"
    assert any(n["name"] == "Wrap" for n in last_state["nodes"])
    statuses = messages["/cavs_tasks/tree_status"][-1][1].status
    assert statuses[0].level == 0  # SUCCESS
    kinds = [json.loads(m.data)["kind"] for _, m in messages["/cavs_tasks/referee/events"]]
    assert kinds == [e["kind"] for e in summary["referee"]["events"]]
    scene = messages["/cavs_tasks/scene/markers"][-1][1]
    assert {m.ns for m in scene.markers} == {"fingertips", "tube", "hooks"}
    static = messages["/cavs_tasks/scene/static"][0][1]
    assert {m.ns for m in static.markers} == {"plate", "cylinder", "pins"}
    wrenches = messages["/force_torque_sensor_broadcaster/wrench"]
    assert _rate_hz(wrenches) == pytest.approx(30.0, rel=0.02)  # once a loop step
    pulls = [math.hypot(m.wrench.force.x, m.wrench.force.y) for _, m in wrenches]
    assert max(pulls) > 0.5 and all(math.isfinite(p) for p in pulls)  # the tube's tension
    poses = messages["/tcp_pose_broadcaster/pose"]
    assert poses[0][1].header.frame_id == "base"
    assert json.loads(metadata["cavs_tasks.summary"]["json"])["outcome"] == "success"


def _layout_topics(node: Any) -> set[str]:
    """Every topic the layout's panels name (message paths cut at their field)."""
    if isinstance(node, dict):
        return set().union(*(_layout_topics(v) for v in node.values()), set())
    if isinstance(node, list):
        return set().union(*(_layout_topics(v) for v in node), set())
    if isinstance(node, str) and node.startswith("/"):
        return {node.split(".")[0]}
    return set()


def test_the_shipped_foxglove_layout_shows_topics_the_run_recorded(
    routine_run: tuple[Path, dict[str, Any]],
) -> None:
    out, _ = routine_run
    layout = json.loads(FOXGLOVE_LAYOUT.read_text(encoding="utf-8"))
    named = _layout_topics(layout["configById"])
    schemas, _, _ = read_all(out / "run.mcap")
    assert len(named) >= 8
    assert named <= set(schemas)
    kinds = {panel.split("!")[0] for panel in layout["configById"]}
    assert {"3D", "Image", "Plot", "RawMessages"} <= kinds


def _span_s(messages: list[tuple[int, Any]]) -> float:
    return (messages[-1][0] - messages[0][0]) / 1e9


def _rate_hz(messages: list[tuple[int, Any]]) -> float:
    return (len(messages) - 1) / _span_s(messages)


def test_the_video_shows_the_run_at_ten_frames_per_second_of_sim_time(
    routine_run: tuple[Path, dict[str, Any]],
) -> None:
    out, summary = routine_run
    video = cv2.VideoCapture(str(out / "top_view.mp4"))
    try:
        assert video.isOpened()
        frames = int(video.get(cv2.CAP_PROP_FRAME_COUNT))
        assert video.get(cv2.CAP_PROP_FPS) == pytest.approx(10.0)
        ok, image = video.read()
    finally:
        video.release()
    # Ten frames a second of the run's clock, up to the tree's end (the last 0.5 s is settling).
    assert frames >= 10 * (summary["sim_time_s"] - 0.5)
    assert ok and image.shape == (480, 480, 3)


def test_raw_images_are_opt_in_and_no_mcap_writes_none(tmp_path: Path) -> None:
    raw, off = tmp_path / "raw", tmp_path / "off"
    args = ["run", "slide-to-regrasp", "--quiet", "--max-time", "3"]
    main([*args, "--mcap-images", "raw", "--out", str(raw)])
    main([*args, "--no-mcap", "--out", str(off)])
    assert not (off / "run.mcap").exists() and (off / "summary.json").exists()
    schemas, messages, _ = read_all(raw / "run.mcap")
    expected = expected_topics("raw")
    expected.pop("/cavs_tasks/referee/events")  # three seconds: nothing happened to the tube yet
    assert {t: schemas.get(t) for t in expected} == expected
    assert "/fingertip/left/image_raw/compressed" not in schemas
    image = messages["/fingertip/left/image_raw"][0][1]
    assert (image.height, image.width, image.encoding, image.step) == (240, 320, "bgr8", 960)
    assert len(image.data) == 240 * 960


def _trace(run: Path) -> list[dict[str, str]]:
    with (run / "trace.csv").open(encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_recording_does_not_change_the_run(tmp_path: Path) -> None:
    """The plan never sees the recording: with and without it the same seed gives the same trace."""
    traces = []
    for name, options in (("on", RecordingOptions(video=True)), ("off", NO_RECORDING)):
        runner, _ = sim_runner(
            task="slide-to-regrasp", record=True, recording=options, run_dir=tmp_path / name
        )
        result = runner.run()
        assert runner.recorder is not None
        runner.recorder.write(tmp_path / name, result.summary())
        traces.append(_trace(tmp_path / name))
    assert (tmp_path / "on" / "run.mcap").exists() and not (tmp_path / "off" / "run.mcap").exists()
    assert traces[0] == traces[1]


def test_a_recording_that_could_not_be_written_is_reported_not_lost(tmp_path: Path) -> None:
    """A write failure in the writer thread comes back as a CavsError when the run is written."""
    runner, _ = sim_runner(
        task="slide-to-regrasp",
        record=True,
        recording=RecordingOptions(),
        run_dir=tmp_path,
        settings=RunSettings(max_time_s=1.0),
    )
    assert runner.recorder is not None and runner.recorder.stream is not None
    runner.recorder.stream._file.close()  # as if the disk went away under the run
    result = runner.run()
    with pytest.raises(CavsError) as err:
        runner.recorder.write(tmp_path, result.summary())
    assert err.value.field == "run.mcap"
    assert "written in full" in str(err.value)
    assert (tmp_path / "summary.json").exists()
