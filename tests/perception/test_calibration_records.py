"""Calibration records: YAML round trip, every CalibrationError case, and calibrate()."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from cavs_tasks.errors import CalibrationError, FrameError
from cavs_tasks.perception import (
    SCHEMA_VERSION,
    CalibrationRecord,
    DetectorConfig,
    FingertipRenderer,
    RedAreaDetector,
    RenderConfig,
    calibrate,
    load_calibration,
    save_calibration,
)


def _record() -> CalibrationRecord:
    return CalibrationRecord(
        finger="left",
        sc_area_px=38472.5,
        width_px=320,
        height_px=240,
        d_sc_mm=3.5,
        detector=DetectorConfig(edge_margin=0.15, sample_px=4000),
        created="2026-12-12T20:00:00+00:00",
    )


def test_round_trip(tmp_path: Path) -> None:
    record = _record()
    path = save_calibration(record, tmp_path / "sub" / "left.yaml")
    assert load_calibration(path) == record
    assert yaml.safe_load(path.read_text())["schema_version"] == SCHEMA_VERSION


def test_round_trip_of_defaults(tmp_path: Path) -> None:
    record = CalibrationRecord(finger="right", sc_area_px=1.0, width_px=8, height_px=8)
    assert load_calibration(save_calibration(record, tmp_path / "r.yaml")) == record


def _write(tmp_path: Path, data: Any) -> Path:
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


def _broken(change: dict[str, Any], drop: str | None = None) -> dict[str, Any]:
    data = _record().to_dict()
    for key, value in change.items():
        if "." in key:
            outer, inner = key.split(".")
            data[outer] = {**data[outer], inner: value}
        else:
            data[key] = value
    if drop is not None:
        if "." in drop:
            outer, inner = drop.split(".")
            del data[outer][inner]
        else:
            del data[drop]
    return data


def test_missing_file_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    with pytest.raises(CalibrationError) as info:
        load_calibration(path)
    assert str(path) in str(info.value)


def test_corrupt_yaml_names_the_file(tmp_path: Path) -> None:
    path = _write(tmp_path, "finger: [left\nsc_area_px: : :\n")
    with pytest.raises(CalibrationError, match="valid YAML") as info:
        load_calibration(path)
    assert str(path) in str(info.value)


def test_not_a_mapping(tmp_path: Path) -> None:
    with pytest.raises(CalibrationError, match="<document>"):
        load_calibration(_write(tmp_path, [1, 2, 3]))


@pytest.mark.parametrize(
    "field", ["schema_version", "finger", "sc_area_px", "image", "d_sc_mm", "detector", "created"]
)
def test_missing_field(tmp_path: Path, field: str) -> None:
    path = _write(tmp_path, _broken({}, drop=field))
    with pytest.raises(CalibrationError) as info:
        load_calibration(path)
    assert info.value.field == f"{path}: {field}"


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"sc_area_px": "big"}, "sc_area_px"),
        ({"sc_area_px": -3.0}, "sc_area_px"),
        ({"sc_area_px": True}, "sc_area_px"),
        ({"finger": 3}, "finger"),
        ({"finger": ""}, "finger"),
        ({"d_sc_mm": "3.5"}, "d_sc_mm"),
        ({"image.width_px": 320.5}, "image.width_px"),
        ({"image.height_px": 0}, "image.height_px"),
        ({"image": [320, 240]}, "image"),
        ({"detector": "default"}, "detector"),
        ({"detector.edge_margin": "wide"}, "detector.edge_margin"),
        ({"detector.sample_px": 4000.5}, "detector.sample_px"),
        ({"detector.edge_margin": 0.9}, "detector.edge_margin"),
        ({"detector.colour": 1}, "detector.colour"),
        ({"created": "yesterday"}, "created"),
        ({"extra": 1}, "extra"),
    ],
)
def test_mistyped_or_unknown_field(tmp_path: Path, change: dict[str, Any], field: str) -> None:
    path = _write(tmp_path, _broken(change))
    with pytest.raises(CalibrationError) as info:
        load_calibration(path)
    assert info.value.field == f"{path}: {field}"


@pytest.mark.parametrize("version", [0, 2, "1", True])
def test_other_schema_version(tmp_path: Path, version: Any) -> None:
    path = _write(tmp_path, _broken({"schema_version": version}))
    with pytest.raises(CalibrationError) as info:
        load_calibration(path)
    assert info.value.field == f"{path}: schema_version"


def test_unquoted_time_stamp_is_accepted(tmp_path: Path) -> None:
    text = yaml.safe_dump(_record().to_dict()).replace(
        "'2026-12-12T20:00:00+00:00'", "2026-12-12 20:00:00+00:00"
    )
    record = load_calibration(_write(tmp_path, text))
    assert datetime.fromisoformat(record.created) == datetime(2026, 12, 12, 20, tzinfo=UTC)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"finger": ""}, "finger"),
        ({"sc_area_px": 0.0}, "sc_area_px"),
        ({"sc_area_px": float("nan")}, "sc_area_px"),
        ({"width_px": 0}, "width_px"),
        ({"d_sc_mm": -1.0}, "d_sc_mm"),
        ({"created": "soon"}, "created"),
    ],
)
def test_record_validates_on_construction(kwargs: dict[str, Any], field: str) -> None:
    base = {"finger": "left", "sc_area_px": 10.0, "width_px": 8, "height_px": 8}
    with pytest.raises(CalibrationError) as info:
        CalibrationRecord(**{**base, **kwargs})
    assert info.value.field == field


def test_calibrate_takes_the_median_sc_area() -> None:
    renderer = FingertipRenderer(RenderConfig(noise_sigma_dn=6.0, highlights=2, seed=4))
    frames = [renderer.render(3.5) for _ in range(5)]
    stamp = datetime(2026, 1, 2, 3, 4, 5, tzinfo=UTC)
    record = calibrate("right", frames, RedAreaDetector(), created=stamp)
    det = RedAreaDetector()
    assert record.sc_area_px == pytest.approx(float(np.median([det.red_area(f) for f in frames])))
    assert record.sc_area_px == pytest.approx(renderer.true_red_area(3.5), rel=0.01)
    assert (record.width_px, record.height_px) == (320, 240)
    assert record.created == stamp.isoformat()
    assert record.detector == DetectorConfig()


def test_calibrate_needs_frames_of_one_size() -> None:
    with pytest.raises(CalibrationError, match="frames"):
        calibrate("left", [])
    a = np.zeros((10, 10, 3), np.uint8)
    with pytest.raises(FrameError) as info:
        calibrate("left", [a, np.zeros((10, 12, 3), np.uint8)])
    assert info.value.field == "frames[1].shape"
    with pytest.raises(FrameError) as info:
        calibrate("left", [a, np.zeros((10, 10), np.uint8)])
    assert info.value.field == "frames[1].shape"
