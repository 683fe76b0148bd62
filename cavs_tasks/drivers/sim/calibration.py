"""The simulator's SC calibration: each finger's reference red area, the 100 % of eq. (11)."""

from __future__ import annotations

from cavs_tasks.drivers.base import FINGERS, Finger
from cavs_tasks.drivers.sim.cameras import SimCameras
from cavs_tasks.drivers.sim.config import SimConfig
from cavs_tasks.drivers.sim.world import SimWorld
from cavs_tasks.perception.detector import RedAreaDetector

__all__ = ["reference_areas", "sim_calibration"]


def sim_calibration(world: SimWorld, detector: RedAreaDetector) -> dict[Finger, float]:
    """Each finger's SC reference area of ``world``, px (see :func:`reference_areas`)."""
    return reference_areas(world.cameras, world.config, detector)


def reference_areas(
    cameras: SimCameras, config: SimConfig, detector: RedAreaDetector
) -> dict[Finger, float]:
    """Each finger's SC reference area: the red area seen with the CAVS at d_SC (eq. 11), px.

    Any engine rendering with :class:`SimCameras` calibrates this way. A
    configuration with a calibration error (``SimConfig.spread``) takes
    finger f's reference at the deformation of a true r_img 1 + e_f instead,
    as a real calibration that stopped off d_SC would.
    """
    geometry = config.geometry
    errors = dict(zip(FINGERS, config.spread.calibration_error, strict=True))
    areas: dict[Finger, float] = {}
    for f in FINGERS:
        d_mm = geometry.deformation(1.0 + errors[f]) if errors[f] else geometry.d_sc_mm
        image = cameras.calibration_frame(f, d_mm).image
        assert image is not None  # the simulator renders images
        areas[f] = detector.red_area(image)
    return areas
