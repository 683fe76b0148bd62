"""The sensible CAVS as mathematics: camera model, friction modes, mechanics. No I/O, no clock."""

from cavs_tasks.model.fingers import FINGERS, Finger, FingerLimits
from cavs_tasks.model.geometry import R_MAX, CavsGeometry, Eq9Form, LinkagePose
from cavs_tasks.model.limits import DEFAULT_OVERLOAD, OverloadLimit
from cavs_tasks.model.mechanics import (
    DEFAULT_FORCE_CURVE,
    DEFAULT_FRICTION,
    ForceCurve,
    FrictionCoefficients,
    Overload,
    ecmsf,
    friction_capacity,
    friction_capacity_from_r_img,
    normal_force_from_r_img,
    overload_point,
    pair_friction_capacity,
    sc_weight,
)
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode, ModeThresholds

__all__ = [
    "DEFAULT_FORCE_CURVE",
    "DEFAULT_FRICTION",
    "DEFAULT_OVERLOAD",
    "DEFAULT_THRESHOLDS",
    "FINGERS",
    "R_MAX",
    "CavsGeometry",
    "Eq9Form",
    "Finger",
    "FingerLimits",
    "ForceCurve",
    "FrictionCoefficients",
    "FrictionMode",
    "LinkagePose",
    "ModeThresholds",
    "Overload",
    "OverloadLimit",
    "ecmsf",
    "friction_capacity",
    "friction_capacity_from_r_img",
    "normal_force_from_r_img",
    "overload_point",
    "pair_friction_capacity",
    "sc_weight",
]
