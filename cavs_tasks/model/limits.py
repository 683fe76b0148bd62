"""The one overload limit of the CAVS, and the margins at which each layer reacts.

Defined here, in the pure model, because the simulator's referee reads it as
well as the friction loop and the guard.

Fig. 3's SC range was tested up to a pressing force of 2.0 N (Sec. III); past
it the CAVS is loaded beyond anything the paper measured. Through Fig. 3's
SC branch and eq. (11) (:func:`~cavs_tasks.model.mechanics.overload_point`)
2.0 N is a deformation of 3.80 mm and r_img 1.114 on the nominal CAVS. That
one limit decides every overload reaction:

- **warn**, ``warn_margin`` (the paper's 4-point noise margin, 0.04) below the
  limit's r_img: the friction loop takes no closing step on that finger (it
  may still open or stay), so no controller squeezes on into the limit from
  there; the per-frame trace flags it. A target above it is refused.
- **hold**, at the limit's r_img: the friction loop stops and holds the
  fingers where they are (a fault that safe-stops the run).
- **fail**: a :class:`~cavs_tasks.behaviours.FrictionModeGuard` fails its
  motion on a frame above the limit's r_img (where no loop holds first, e.g.
  with a scripted loop), and the simulator's referee fails the run when the
  true force exceeds ``force_n``.

Sec. V-D's excursions above 100 % "due to excessive load" are within the
limit: eq. (12)'s SC limit cycle peaks near 1.08 on a stiff contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cavs_tasks.errors import ConfigError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.mechanics import DEFAULT_FORCE_CURVE, ForceCurve, overload_point

__all__ = ["DEFAULT_OVERLOAD", "OverloadLimit", "safe_squeeze_r_img"]


@dataclass(frozen=True)
class OverloadLimit:
    """The overload limit (a force of Fig. 3) and its r_img margins.

    Args:
        force_n: The limit, N. Default: the curve's ``f_sc_top_n``, 2.0 N, the
            largest SC pressing force tested (Sec. III, Fig. 3).
        warn_margin: Below the limit's r_img, where closing stops, fraction.
            Default 0.04, the paper's noise margin (LC target 40 % below the
            44 % boundary). :class:`~cavs_tasks.control.FrictionModeControl`
            refuses a limit whose warning is not above its SC target.
        geometry: The camera model (eq. (11)) that maps the force's
            deformation to r_img.
        curve: The force-deformation curve (Fig. 3).

    Raises:
        ConfigError: If a value is out of range (the force must exceed Fig. 3's
            SC start, 0.97 N, and be reached within the modelled deformation).
    """

    force_n: float = DEFAULT_FORCE_CURVE.f_sc_top_n
    warn_margin: float = 0.04
    geometry: CavsGeometry = field(default_factory=CavsGeometry)
    curve: ForceCurve = DEFAULT_FORCE_CURVE
    r_img: float = field(init=False)
    """The limit's r_img, fraction (1.114 by default): the loop holds above it."""

    def __post_init__(self) -> None:
        margin = self.warn_margin
        if (
            isinstance(margin, bool)
            or not isinstance(margin, (int, float))
            or not 0 <= margin < 0.5
        ):
            raise ConfigError("overload.warn_margin", "a fraction in [0, 0.5)", margin)
        r_limit = overload_point(self.geometry, self.curve, self.force_n).r_img
        object.__setattr__(self, "r_img", r_limit)

    @property
    def warn_r_img(self) -> float:
        """r_img at or above which the loop takes no closing step, fraction (1.074)."""
        return self.r_img - self.warn_margin

    @property
    def hold_r_img(self) -> float:
        """r_img above which the loop holds the fingers and faults, fraction (1.114)."""
        return self.r_img


DEFAULT_OVERLOAD = OverloadLimit()
"""The limit with the paper's numbers: 2.0 N, r_img 1.114, warning at 1.074."""


def safe_squeeze_r_img(
    calibration_error: float = 0.0,
    force_scale: float = 1.0,
    limit: OverloadLimit = DEFAULT_OVERLOAD,
) -> float:
    """The highest SC target that cannot overload a CAVS the robot may have, r_img fraction.

    A robot reads r_img, not force. A CAVS whose SC reference was taken up to
    ``calibration_error`` high (the reference frame of eq. (11) at true r_img
    1 + e, so a reading r is a true r (1 + e)) and whose Fig. 3 force is up to
    ``force_scale`` times the nominal reaches the overload force
    (``limit.force_n``) at a reading of r_limit / (1 + e), where the nominal
    curve gives limit.force_n / force_scale at r_limit. Never above the
    loop's overload warning (:attr:`OverloadLimit.warn_r_img`). With the
    default band (+-3 %, x0.9-1.1) it is 1.064.

    Raises:
        ConfigError: If the error is not in [0, 0.5), the scale not in [1, 2),
            or the scaled limit falls below Fig. 3's SC start.
    """
    if not (math.isfinite(calibration_error) and 0.0 <= calibration_error < 0.5):
        raise ConfigError("calibration_error", "a fraction in [0, 0.5)", calibration_error)
    if not (math.isfinite(force_scale) and 1.0 <= force_scale < 2.0):
        raise ConfigError("force_scale", "a factor in [1, 2)", force_scale)
    r_limit = overload_point(limit.geometry, limit.curve, limit.force_n / force_scale).r_img
    return min(r_limit / (1.0 + calibration_error), limit.warn_r_img)
