"""A pure test double of one finger pressing its CAVS on an object.

Finger position (mm, opening positive) -> CAVS deformation -> r_img (eq. (11)).

- Rigid contact: the deformation is the closure, d = contact_mm - position_mm
  (0 when the finger is open past the contact).
- Compliant contact: the object is a linear spring of stiffness k in series
  with the CAVS, so the closure splits as closure = d + F(d) / k with F the
  force-deformation curve of Fig. 3. For k above the steepest buckling slope
  of Fig. 3 (about 0.5 N/mm) this has one solution per closure.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from cavs_tasks.control.controller import FrictionController
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.mechanics import DEFAULT_FORCE_CURVE, ForceCurve


@dataclass
class SimulatedFinger:
    position_mm: float
    geometry: CavsGeometry = field(default_factory=CavsGeometry)
    contact_mm: float = 0.0
    object_stiffness_n_per_mm: float | None = None
    curve: ForceCurve = DEFAULT_FORCE_CURVE

    @classmethod
    def at_deformation(cls, d_mm: float, **kw: object) -> SimulatedFinger:
        finger = cls(position_mm=0.0, **kw)  # type: ignore[arg-type]
        closure = d_mm
        k = finger.object_stiffness_n_per_mm
        if k is not None:
            closure = d_mm + finger.curve.force_n(d_mm) / k
        finger.position_mm = finger.contact_mm - closure
        return finger

    def deformation_mm(self) -> float:
        closure = self.contact_mm - self.position_mm
        if closure <= 0.0:
            return 0.0
        k = self.object_stiffness_n_per_mm
        if k is None:
            d = closure
        else:
            d = float(brentq(lambda x: x + self.curve.force_n(x) / k - closure, 0.0, closure))
        assert d <= self.geometry.d_max_mm, f"the double was pressed past d_max: {d} mm"
        return d

    def r_img(self) -> float:
        return self.geometry.r_img(self.deformation_mm())


@dataclass
class Trace:
    """One closed-loop run: per frame, the r_img measured and the step commanded."""

    r: list[float] = field(default_factory=list)
    d: list[float] = field(default_factory=list)
    steps: list[float] = field(default_factory=list)

    def settle_frame(self, target: float, tolerance: float, hold: int = 10) -> float:
        """The first frame from which r stays within the tolerance to the end.

        inf unless r then stays in for at least ``hold`` frames (a run that
        merely ends inside the band has not settled).
        """
        outside = [k for k, r in enumerate(self.r) if abs(r - target) > tolerance]
        first = outside[-1] + 1 if outside else 0
        return float(first) if len(self.r) - first >= hold else math.inf


def run(
    controller: FrictionController,
    finger: SimulatedFinger,
    r_target: float,
    frames: int,
    noise: Callable[[], float] | None = None,
) -> Trace:
    """Close the loop for ``frames`` camera frames; ``noise`` adds to each measured r_img."""
    trace = Trace()
    for _ in range(frames):
        r = finger.r_img()
        if noise is not None:
            r = float(np.clip(r + noise(), 0.0, 1.5))
        step = controller.step(r, r_target)
        trace.r.append(r)
        trace.d.append(finger.deformation_mm())
        trace.steps.append(step)
        finger.position_mm += step
    return trace
