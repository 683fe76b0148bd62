"""A model-based friction-mode controller: step toward the target deformation via eq. (11)."""

from __future__ import annotations

from dataclasses import dataclass, field

from cavs_tasks.control.controller import check_config_number, check_r_img
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.geometry import CavsGeometry

__all__ = ["ModelBasedController"]


@dataclass(frozen=True)
class ModelBasedController:
    """Proportional control of the deformation estimated through the inverse of eq. (11).

    Each frame::

        d_est    = geometry.deformation(r_img)
        d_target = geometry.deformation(r_target)
        Delta d_f = gain * (d_est - d_target)          (= -gain (d_target - d_est))

    bounded to [-max_close_step_mm, max_open_step_mm], and an opening is
    further bounded so that the estimated deformation after it stays at or
    above ``opening_margin_mm``: Delta d_f <= max(0, d_est - margin). On a
    rigid contact one millimetre of opening removes at most one millimetre of
    deformation, so the CAVS keeps touching the object. This replaces the
    paper's reason for a small opening step (reducing the risk of detaching,
    Sec. V-C) with an explicit bound. A target below the margin is therefore
    approached only down to the margin, and held there.

    With ``gain`` = 1 the step is dead-beat on a rigid contact; on a compliant
    one (the deformation changes by less than the finger moves) the approach
    stays monotonic for any gain in (0, 1].

    Args:
        geometry: The camera model whose inverse gives the deformation.
        gain: Proportional gain, in (0, 1]. Default 1.0 (dead-beat on a rigid
            contact; not from the paper).
        max_open_step_mm: Largest opening per frame, mm. Default 0.5, twice
            eq. (12)'s opening step (not from the paper).
        max_close_step_mm: Largest closing per frame, mm (a magnitude). Default
            1.0, twice eq. (12)'s closing step (not from the paper).
        opening_margin_mm: Smallest estimated deformation an opening may
            leave, mm. Default 0.3 (not from the paper: about a tenth of the
            SC deformation, r_img about 0.07, well clear of zero).
        epsilon: Deadband on r_img, fraction; no step while |r_img - r_target|
            <= epsilon. Default 0.005, eq. (12)'s value, so sensor noise does not
            make the finger chatter.

    Raises:
        ConfigError: If a value is out of range or not finite.
    """

    geometry: CavsGeometry = field(default_factory=CavsGeometry)
    gain: float = 1.0
    max_open_step_mm: float = 0.5
    max_close_step_mm: float = 1.0
    opening_margin_mm: float = 0.3
    epsilon: float = 0.005

    def __post_init__(self) -> None:
        if not isinstance(self.geometry, CavsGeometry):
            raise ConfigError("model_based.geometry", "a CavsGeometry", self.geometry)
        d_sc = self.geometry.d_sc_mm
        for name, ok, expected in (
            ("gain", lambda v: 0.0 < v <= 1.0, "a gain in (0, 1]"),
            ("max_open_step_mm", lambda v: v > 0, "a step > 0 mm"),
            ("max_close_step_mm", lambda v: v > 0, "a step magnitude > 0 mm"),
            ("opening_margin_mm", lambda v: 0.0 <= v < d_sc, f"a margin in [0, {d_sc:g}) mm"),
            ("epsilon", lambda v: v >= 0, "a deadband >= 0 (a fraction)"),
        ):
            check_config_number(f"model_based.{name}", getattr(self, name), ok, expected)

    def step(self, r_img: float, r_target: float) -> float:
        """The bounded step toward the target deformation, mm (opening positive).

        Args:
            r_img: Measured r_img, fraction.
            r_target: Desired r_img, fraction.

        Raises:
            ModelInputError: If either ratio is NaN, negative, above 1.5 or
                beyond the geometry's modelled range.
        """
        r = check_r_img(r_img)
        target = check_r_img(r_target, "r_target")
        if abs(r - target) <= self.epsilon:
            return 0.0
        d_target = self.geometry.deformation(target)
        d_est = self.geometry.deformation(r)
        delta = self.gain * (d_est - d_target)
        if delta > 0.0:
            return min(delta, self.max_open_step_mm, max(0.0, d_est - self.opening_margin_mm))
        return max(delta, -self.max_close_step_mm)
