"""Per-finger calibration records: the SC reference red area, the 100 % of eq. (11).

Sec. V-C: "the 100 % corresponds to the observed red area when controlling
the contact state to the SC state at calibration". A record keeps that area
with what it depends on (image size, d_SC, detector settings) and is stored
as YAML with a ``schema_version``:

.. code-block:: yaml

    schema_version: 1
    finger: left
    sc_area_px: 38472.7
    image: {width_px: 320, height_px: 240}
    d_sc_mm: 3.5
    detector: {min_contrast_dn: 40.0, edge_margin: 0.1, ...}
    created: '2026-12-12T20:00:00+00:00'
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cavs_tasks.errors import CalibrationError, ConfigError, FrameError
from cavs_tasks.perception.detector import DetectorConfig, RedAreaDetector
from cavs_tasks.perception.image import BgrImage, check_bgr_image

__all__ = [
    "SCHEMA_VERSION",
    "CalibrationRecord",
    "calibrate",
    "load_calibration",
    "save_calibration",
]

#: Version of the YAML layout written by :func:`save_calibration`.
SCHEMA_VERSION = 1

_DETECTOR_FIELDS = {f.name: f.type for f in dataclasses.fields(DetectorConfig)}


@dataclass(frozen=True)
class CalibrationRecord:
    """The SC reference of one finger's camera.

    Args:
        finger: Finger name ("left", "right").
        sc_area_px: Red area at SC (d = d_SC), px: r_img = area / sc_area_px.
        width_px: Image width the area was measured at, px.
        height_px: Image height, px.
        d_sc_mm: Deformation at which the reference was taken, mm (Table I: 3.5).
        detector: Detector settings used; the sensor must measure with them.
        created: ISO 8601 creation time, UTC.

    Raises:
        CalibrationError: Naming the field, for an invalid value.
    """

    finger: str
    sc_area_px: float
    width_px: int
    height_px: int
    d_sc_mm: float = 3.5
    detector: DetectorConfig = field(default_factory=DetectorConfig)
    created: str = field(default_factory=lambda: datetime.now(UTC).isoformat())

    def __post_init__(self) -> None:
        if not isinstance(self.finger, str) or not self.finger:
            raise CalibrationError("finger", "a non-empty name", self.finger)
        if not _is_real(self.sc_area_px) or not (
            math.isfinite(self.sc_area_px) and self.sc_area_px > 0
        ):
            raise CalibrationError("sc_area_px", "a positive finite area in px", self.sc_area_px)
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise CalibrationError(name, "a positive integer number of px", value)
        if not _is_real(self.d_sc_mm) or not (math.isfinite(self.d_sc_mm) and self.d_sc_mm > 0):
            raise CalibrationError("d_sc_mm", "a positive deformation in mm", self.d_sc_mm)
        if not isinstance(self.detector, DetectorConfig):
            raise CalibrationError("detector", "a DetectorConfig", type(self.detector).__name__)
        try:
            datetime.fromisoformat(self.created)
        except (TypeError, ValueError):
            raise CalibrationError("created", "an ISO 8601 time", self.created) from None

    def to_dict(self) -> dict[str, Any]:
        """The YAML mapping of this record, with the schema version."""
        return {
            "schema_version": SCHEMA_VERSION,
            "finger": self.finger,
            "sc_area_px": float(self.sc_area_px),
            "image": {"width_px": self.width_px, "height_px": self.height_px},
            "d_sc_mm": float(self.d_sc_mm),
            "detector": dataclasses.asdict(self.detector),
            "created": self.created,
        }


def calibrate(
    finger: str,
    frames: Iterable[BgrImage],
    detector: RedAreaDetector | None = None,
    d_sc_mm: float = 3.5,
    created: datetime | None = None,
) -> CalibrationRecord:
    """A record from frames taken with the CAVS held at SC.

    The reference is the median red area of the frames, which rejects an
    odd frame (a highlight, a glitch).

    Args:
        finger: Finger name.
        frames: One or more BGR frames of the same size at d = d_sc_mm.
        detector: The detector to measure with (default settings if None).
        d_sc_mm: Deformation of the frames, mm.
        created: Creation time; now (UTC) if None.

    Raises:
        FrameError: If a frame is invalid or the sizes differ.
        CalibrationError: If no frame was given or the SC area is zero.
    """
    detector = detector or RedAreaDetector()
    areas: list[float] = []
    shape: tuple[int, ...] | None = None
    for i, frame in enumerate(frames):
        check_bgr_image(frame, f"frames[{i}]")
        if shape is not None and frame.shape != shape:
            raise FrameError(f"frames[{i}].shape", f"{shape} like frames[0]", frame.shape)
        shape = frame.shape
        areas.append(detector.red_area(frame))
    if shape is None:
        raise CalibrationError("frames", "at least one SC frame", 0)
    stamp = (created or datetime.now(UTC)).isoformat()
    return CalibrationRecord(
        finger=finger,
        sc_area_px=float(np.median(areas)),
        width_px=shape[1],
        height_px=shape[0],
        d_sc_mm=d_sc_mm,
        detector=detector.config,
        created=stamp,
    )


def save_calibration(record: CalibrationRecord, path: str | Path) -> Path:
    """Write ``record`` to ``path`` as YAML (creating parent folders); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(record.to_dict(), sort_keys=False), encoding="utf-8")
    return path


def load_calibration(path: str | Path) -> CalibrationRecord:
    """Read a record written by :func:`save_calibration`.

    Raises:
        CalibrationError: Naming the file and field, if the file is missing or
            not YAML, a field is missing, unknown or mistyped, or the schema
            version is not :data:`SCHEMA_VERSION`.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CalibrationError(str(path), "a readable calibration file", exc.strerror) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise CalibrationError(
            str(path), "valid YAML", None, show_got=False, detail=str(exc).splitlines()[0]
        ) from None
    return _from_dict(data, str(path))


def _from_dict(data: Any, source: str) -> CalibrationRecord:
    """Build a record from a loaded mapping, naming ``source`` in every error."""

    def fail(name: str, expected: str, got: Any) -> CalibrationError:
        return CalibrationError(f"{source}: {name}", expected, got)

    if not isinstance(data, Mapping):
        raise fail("<document>", "a mapping", type(data).__name__)
    known = {"schema_version", "finger", "sc_area_px", "image", "d_sc_mm", "detector", "created"}
    for key in data:
        if key not in known:
            raise fail(str(key), f"one of {sorted(known)}", key)
    for key in known:
        if key not in data:
            raise fail(key, "a value (the field is missing)", None)
    version = data["schema_version"]
    if version != SCHEMA_VERSION or isinstance(version, bool):
        raise fail("schema_version", str(SCHEMA_VERSION), version)
    image = data["image"]
    if not isinstance(image, Mapping) or set(image) != {"width_px", "height_px"}:
        raise fail("image", "a mapping with width_px and height_px", image)
    detector = _detector(data["detector"], fail)
    created = data["created"]
    if isinstance(created, datetime):  # YAML may parse an unquoted time stamp
        created = created.isoformat()
    try:
        return CalibrationRecord(
            finger=data["finger"],
            sc_area_px=data["sc_area_px"],
            width_px=image["width_px"],
            height_px=image["height_px"],
            d_sc_mm=data["d_sc_mm"],
            detector=detector,
            created=created,
        )
    except CalibrationError as exc:
        name = f"image.{exc.field}" if exc.field in ("width_px", "height_px") else exc.field
        raise fail(name, exc.expected, exc.got) from None


def _detector(raw: Any, fail: Any) -> DetectorConfig:
    """A DetectorConfig from its YAML mapping."""
    if not isinstance(raw, Mapping):
        raise fail("detector", "a mapping of detector settings", raw)
    values: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in _DETECTOR_FIELDS:
            raise fail(f"detector.{key}", f"one of {sorted(_DETECTOR_FIELDS)}", key)
        want_int = _DETECTOR_FIELDS[key] == "int"
        ok = (isinstance(value, int) if want_int else _is_real(value)) and not isinstance(
            value, bool
        )
        if not ok:
            raise fail(f"detector.{key}", "an integer" if want_int else "a number", value)
        values[key] = value
    try:
        return DetectorConfig(**values)
    except ConfigError as exc:
        raise fail(exc.field, exc.expected, exc.got) from None


def _is_real(value: Any) -> bool:
    """Whether ``value`` is an int or float (not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)
