"""Bad input to the detector raises FrameError naming the field; bad settings raise ConfigError."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from cavs_tasks.errors import ConfigError, FrameError
from cavs_tasks.perception import DetectorConfig, RedAreaDetector, check_bgr_image, hsv_red_area


@pytest.mark.parametrize(
    ("frame", "field"),
    [
        ([[[0, 0, 255]]], "frame.type"),
        (np.zeros((4, 4, 3), np.float32), "frame.dtype"),
        (np.zeros((4, 4, 3), np.uint16), "frame.dtype"),
        (np.zeros((4, 4), np.uint8), "frame.shape"),
        (np.zeros((2, 4, 4, 3), np.uint8), "frame.shape"),
        (np.zeros((4, 4, 4), np.uint8), "frame.channels"),
        (np.zeros((4, 4, 1), np.uint8), "frame.channels"),
        (np.zeros((0, 4, 3), np.uint8), "frame.size"),
        (np.zeros((4, 0, 3), np.uint8), "frame.size"),
    ],
)
def test_bad_frames_name_the_field(frame: Any, field: str) -> None:
    for measure in (RedAreaDetector().red_area, RedAreaDetector().thresholds, hsv_red_area):
        with pytest.raises(FrameError) as info:
            measure(frame)
        assert info.value.field == field
        assert field in str(info.value)


def test_check_uses_the_given_field_name() -> None:
    with pytest.raises(FrameError, match=r"^image\.dtype: expected uint8, got 'float64'"):
        check_bgr_image(np.zeros((2, 2, 3)), "image")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"min_contrast_dn": 0.0}, "detector.min_contrast_dn"),
        ({"edge_margin": 0.6}, "detector.edge_margin"),
        ({"edge_margin": 0.3, "max_edge_margin": 0.2}, "detector.edge_margin"),
        ({"noise_k": -1.0}, "detector.noise_k"),
        ({"quick_rows": -1}, "detector.quick_rows"),
        ({"sample_px": 3}, "detector.sample_px"),
        ({"min_core_px": 0}, "detector.min_core_px"),
        ({"core_fraction": 1.0}, "detector.core_fraction"),
        ({"isodata_iterations": 0}, "detector.isodata_iterations"),
        ({"fallback_contrast_dn": 10.0}, "detector.fallback_contrast_dn"),
        ({"threshold_step_dn": 0}, "detector.threshold_step_dn"),
    ],
)
def test_bad_settings_name_the_field(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(ConfigError) as info:
        DetectorConfig(**kwargs)
    assert info.value.field == field
