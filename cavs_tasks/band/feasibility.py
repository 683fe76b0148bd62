"""Which drawn worlds no routine can finish: a physical criterion, evaluated before any run.

**Hook B cannot be seated** when stretching the tube until hook B's eye
reaches pin B needs more pull than the best grip the fingers can hold
without overloading a CAVS.

- The tube runs from pin A round the cylinder to pin B (the taut route of
  :mod:`cavs_tasks.task.route`, with the world's pin B). Hook B seats within the
  hook tolerance of pin B's axis, so the tube must reach ``l_route - tol``;
  unstretched it is ``L``.
- Whatever the routine does, every piece of the tube was pulled to its
  strain by the fingers: the anchor piece while wrapping (the capstan on the
  cylinder can keep a tension, not raise it above the pull that laid it), the
  rest while hooking. So no piece can carry more than the grip's largest pull
  ``C``, and the tube stretches at most ``L * C / EA`` in all. The draw is
  infeasible when ``EA * ((l_route - tol) / L - 1) > C``.
- ``C`` is the two-finger friction capacity of eq. (1) against a pull along
  the tube (lateral to the CAVS), with the world's friction and each CAVS's
  own force curve, each finger squeezed to the **safe squeeze** of the band
  (:func:`band_safe_squeeze`): the highest r_img target that overloads no
  CAVS the band allows. A robot reads r_img, not force; a CAVS whose SC
  reference reads 3 % high and whose Fig. 3 force is 10 % above nominal
  reaches the 2.0 N overload at a reading of 1.064, so no tree that cannot
  tell its CAVS apart may squeeze past that (the default band). In each
  world the squeeze presses each finger by its own truth (its calibration
  error and force curve).

Two bounds are reported alongside (:class:`HookMargin`): the grip with each
finger squeezed exactly to the 2.0 N overload force (what a robot that knew
its CAVS's true force could do: ``best_grip_n``) and at the SC target's
squeeze (r_img 1.00, the open-loop routine's hold: ``sc_grip_n``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from cavs_tasks.band.band import WorldBand, WorldDraw, load_band
from cavs_tasks.band.world import sim_world
from cavs_tasks.drivers.sim.config import SimConfig
from cavs_tasks.model.limits import safe_squeeze_r_img
from cavs_tasks.model.mechanics import ForceCurve, friction_capacity
from cavs_tasks.task.route import Circle, taut_route
from cavs_tasks.task.scene import Scene, load_scene

__all__ = ["HookMargin", "band_safe_squeeze", "feasibility_table", "hook_margin", "overload_corner"]

#: Points of the SC-branch table the limit's deformation is read from: 0.25 um apart.
SC_TABLE_SIZE = 2001


@dataclass(frozen=True)
class HookMargin:
    """What seating hook B needs against what the grip can hold, in one drawn world. N.

    Args:
        needed_n: Least uniform tension that brings hook B within tolerance of pin B.
        best_grip_n: Largest pull the two fingers hold at the overload force.
        sc_grip_n: Largest pull they hold at the SC target (r_img 1.00).
        safe_grip_n: Largest pull they hold at the band's safe squeeze.
        squeeze_r_img: That squeeze, r_img fraction.
    """

    needed_n: float
    best_grip_n: float
    sc_grip_n: float
    safe_grip_n: float
    squeeze_r_img: float

    @property
    def feasible(self) -> bool:
        """Whether the grip at the safe squeeze can seat hook B (the criterion)."""
        return self.needed_n <= self.safe_grip_n

    @property
    def reason(self) -> str:
        """Why the draw is infeasible, or "" if it is not."""
        if self.feasible:
            return ""
        return (
            f"infeasible: seating hook B needs {self.needed_n:.2f} N of pull, the grip at the "
            f"safe squeeze (r_img {self.squeeze_r_img:.3f}) holds {self.safe_grip_n:.2f} N"
        )


def band_safe_squeeze(band: WorldBand) -> float:
    """The highest SC target no CAVS of ``band`` is overloaded at, r_img fraction.

    :func:`~cavs_tasks.model.limits.safe_squeeze_r_img` at the band's largest
    calibration error (reading low) and largest force factor, over both fingers.
    """
    q = band.quantities
    error = max(0.0, *(q[f"calibration_error_{f}"].high for f in ("left", "right")))
    scale = max(1.0, *(q[f"cavs_force_{f}"].high for f in ("left", "right")))
    return safe_squeeze_r_img(error, scale)


def overload_corner(band: WorldBand, draw: WorldDraw) -> WorldDraw:
    """``draw`` with both CAVS at the corner :func:`band_safe_squeeze` guards against.

    Each finger's calibration error and force factor at their highs; a reading
    of the safe squeeze presses such a CAVS with the overload force. The other
    quantities are ``draw``'s.
    """
    values = dict(draw.values)
    for f in ("left", "right"):
        for name in (f"calibration_error_{f}", f"cavs_force_{f}"):
            values[name] = band.quantities[name].high
    return WorldDraw(draw.seed, draw.band, values)


def hook_margin(
    draw: WorldDraw,
    scene: Scene | None = None,
    base: SimConfig | None = None,
    squeeze_r_img: float | None = None,
) -> HookMargin:
    """The hook-seating criterion for one drawn world (no simulation).

    Args:
        draw: The world.
        scene: The nominal scene (the packaged plate if None).
        base: Physics the band does not draw.
        squeeze_r_img: The band's safe squeeze (:func:`band_safe_squeeze`);
            the default band's if None.
    """
    squeeze = _default_squeeze() if squeeze_r_img is None else squeeze_r_img
    world_scene, cfg = sim_world(draw, scene or load_scene(), base)
    circle = Circle(
        world_scene.cylinder.center, (world_scene.cylinder.diameter + world_scene.tube.diameter) / 2
    )
    route = taut_route(
        world_scene.pin_a.center, world_scene.pin_b.center, circle, world_scene.winding, math.pi
    )
    length = world_scene.tube.length
    strain = (route.length - cfg.tube.hook_tolerance_m) / length - 1.0
    needed = max(0.0, cfg.tube.axial_stiffness_n * strain)
    limit = cfg.force_curve.f_sc_top_n
    d_sc = cfg.geometry.d_sc_mm
    errors = (draw.values["calibration_error_left"], draw.values["calibration_error_right"])
    best = sc = safe = 0.0
    for k, error in zip(cfg.spread.force_scale, errors, strict=True):
        curve = cfg.force_curve.scaled(k) if k != 1.0 else cfg.force_curve
        # Finger force k F(d) reaches the limit where the shared curve F reaches limit / k.
        d_limit = _sc_deformation(cfg.force_curve, limit / k)
        best += friction_capacity(d_limit, math.pi / 2, cfg.friction, curve)
        sc += friction_capacity(d_sc, math.pi / 2, cfg.friction, curve)
        # A reading of ``squeeze`` is a true r_img squeeze (1 + e) on this finger.
        d_safe = cfg.geometry.deformation(squeeze * (1.0 + error))
        safe += friction_capacity(d_safe, math.pi / 2, cfg.friction, curve)
    return HookMargin(needed, best, sc, safe, squeeze)


@functools.lru_cache(maxsize=1)
def _default_squeeze() -> float:
    return band_safe_squeeze(load_band())


@functools.lru_cache(maxsize=8)
def _sc_branch(curve: ForceCurve) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Fig. 3's SC branch, from its start to its top, as (force, deformation) tables."""
    d = np.linspace(curve.d_sc_start_mm, curve.d_sc_top_mm, SC_TABLE_SIZE)
    return np.asarray(curve.force_n(d), dtype=np.float64), d


def _sc_deformation(curve: ForceCurve, force_n: float) -> float:
    """Deformation at which the SC branch of ``curve`` presses with ``force_n``, mm.

    Past the top of the SC range the curve keeps its last slope (as
    :class:`~cavs_tasks.model.mechanics.ForceCurve` does).
    """
    f, d = _sc_branch(curve)
    if force_n > f[-1]:
        return float(d[-1] + (force_n - f[-1]) / curve.sc_top_stiffness_n_per_mm)
    return float(np.interp(force_n, f, d))


def feasibility_table(
    band: WorldBand, seeds: range, scene: Scene | None = None
) -> dict[int, HookMargin]:
    """The criterion for every seed in ``seeds``, from the band alone."""
    scene = scene or load_scene()
    base = SimConfig()
    squeeze = band_safe_squeeze(band)
    return {seed: hook_margin(band.draw(seed), scene, base, squeeze) for seed in seeds}
