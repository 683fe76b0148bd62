"""The sensible CAVS as mathematics: camera model, friction modes, mechanics. No I/O, no clock."""

from cavs_tasks.model.geometry import CavsGeometry, Eq9Form, LinkagePose
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode, ModeThresholds

__all__ = [
    "DEFAULT_THRESHOLDS",
    "CavsGeometry",
    "Eq9Form",
    "FrictionMode",
    "LinkagePose",
    "ModeThresholds",
]
