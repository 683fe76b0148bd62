"""The paper's friction-mode controller, eq. (12) (Sec. V-C)."""

from __future__ import annotations

from dataclasses import dataclass

from cavs_tasks.control.controller import check_config_number, check_r_img

__all__ = ["BangBangController"]


@dataclass(frozen=True)
class BangBangController:
    """Eq. (12) for one finger i, exactly as published.

    With e = r_img - r_imgd::

        Delta d_f = open_step_mm   if e >  epsilon
                    0              if |e| <= epsilon
                    close_step_mm  if e < -epsilon

    Opening is positive. A finger with another step size gets its own
    instance (the steps carry the subscript i in eq. (12)).

    One step moves r_img by several hundredths while epsilon is half a
    hundredth, so on a stiff contact eq. (12) settles into a limit cycle
    around r_imgd, of a width set by the steps, unless a step happens to land
    inside the deadband (see ``tests/control``).

    Args:
        open_step_mm: Delta d_fopen,i, mm, > 0 (Sec. V-C: 0.25 mm; smaller than
            the closing step to reduce the risk of detaching from the object).
        close_step_mm: Delta d_fclose,i, mm, < 0 (Sec. V-C: -0.5 mm).
        epsilon: Deadband, fraction, > 0 (Sec. V-C: 0.5 with r_img in percent,
            so 0.005).

    Raises:
        ConfigError: If a step has the wrong sign or a value is not finite.
    """

    open_step_mm: float = 0.25
    close_step_mm: float = -0.5
    epsilon: float = 0.005

    def __post_init__(self) -> None:
        check_config_number(
            "bang_bang.open_step_mm", self.open_step_mm, lambda v: v > 0, "a finite step > 0 mm"
        )
        check_config_number(
            "bang_bang.close_step_mm", self.close_step_mm, lambda v: v < 0, "a finite step < 0 mm"
        )
        check_config_number(
            "bang_bang.epsilon", self.epsilon, lambda v: v > 0, "a finite deadband > 0 (a fraction)"
        )

    def step(self, r_img: float, r_target: float) -> float:
        """Delta d_f for this frame by eq. (12), mm (opening positive).

        Args:
            r_img: Measured r_img, fraction.
            r_target: Desired r_imgd, fraction (0.40 for LC, 1.00 for SC in Sec. V-C).

        Raises:
            ModelInputError: If either ratio is NaN, negative or above 1.5.
        """
        error = check_r_img(r_img) - check_r_img(r_target, "r_target")
        if error > self.epsilon:
            return self.open_step_mm
        if error < -self.epsilon:
            return self.close_step_mm
        return 0.0
