"""A fingertip camera as a friction-mode sensor: frame to red area to r_img (eq. (11)).

r_img is the red area over the finger's SC reference area from calibration
(Sec. IV-B, V-C). With the paper's faces painted uniformly along z the area
is proportional to w_img, so this ratio is eq. (11) without the focal length.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from cavs_tasks.errors import ConfigError, FrameError, ModelInputError
from cavs_tasks.perception.calibration import CalibrationRecord
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.perception.image import BgrImage, check_bgr_image

__all__ = ["DEFAULT_CONTACT_R", "FingertipSensor", "SensorReading"]

#: r_img above which the CAVS counts as touching. Not in the paper: at rest
#: no red is visible (r_img(0) = 0); 0.02 is r_img at d = 0.09 mm with
#: Table I, far above the detector's area on red-free frames (0 px).
DEFAULT_CONTACT_R = 0.02


class SensorReading(NamedTuple):
    """One reading of a fingertip sensor."""

    r_img: float
    """Red area over the SC reference, a fraction (eq. (11); 1.0 at SC)."""
    red_area_px: float
    """The measured red area, px."""
    contact: bool
    """Whether r_img is above the contact threshold."""


class FingertipSensor:
    """Turns one finger's camera frames into r_img against its calibration.

    Args:
        calibration: The finger's SC reference; its detector settings are the
            ones measured with.
        contact_r: r_img above which ``contact`` is true, a fraction.

    Raises:
        ConfigError: If contact_r is not in [0, 1).
    """

    def __init__(self, calibration: CalibrationRecord, contact_r: float = DEFAULT_CONTACT_R):
        if not (math.isfinite(contact_r) and 0 <= contact_r < 1):
            raise ConfigError("contact_r", "a fraction in [0, 1)", contact_r)
        self.calibration = calibration
        self.contact_r = contact_r
        self.detector = RedAreaDetector(calibration.detector)

    @property
    def finger(self) -> str:
        """The finger this sensor belongs to."""
        return self.calibration.finger

    def read(self, frame: BgrImage) -> SensorReading:
        """Measure a frame.

        Raises:
            FrameError: If the frame is invalid or its size differs from the
                calibration's.
        """
        check_bgr_image(frame)
        cal = self.calibration
        if frame.shape[:2] != (cal.height_px, cal.width_px):
            raise FrameError(
                "frame.shape",
                f"{cal.height_px} x {cal.width_px} x 3 (the size {cal.finger!r} was calibrated at)",
                frame.shape,
            )
        return self.from_area(self.detector.red_area(frame))

    def from_area(self, red_area_px: float) -> SensorReading:
        """A reading from an already measured red area, px.

        Raises:
            ModelInputError: If the area is negative, NaN or infinite.
        """
        if not (isinstance(red_area_px, (int, float)) and math.isfinite(red_area_px)) or (
            red_area_px < 0
        ):
            raise ModelInputError("red_area_px", "a finite area >= 0 px", red_area_px)
        r = float(red_area_px) / self.calibration.sc_area_px
        return SensorReading(r_img=r, red_area_px=float(red_area_px), contact=r > self.contact_r)
