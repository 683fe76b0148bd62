"""Evaluation speed of the CAVS model over large arrays, against baselines from the same run.

Times, on 1e6-element arrays (best of several repeats):

- ``CavsGeometry.r_img`` (eq. (11), the tabulated model) and its inverse
  ``CavsGeometry.deformation``;
- ``ForceCurve.force_n`` (Fig. 3), the branch inverse ``deformation_mm``, and
  ``friction_capacity`` (eq. (1));

against two baselines measured here:

- ``np.sin`` over the same array, a reference for this machine's speed;
- the exact root finder, per point (``w_img`` through brentq, and a brentq
  inverse of it), on a small sample.

Goal (the issue): r_img and deformation at >= 1 M evaluations/s.

    .venv/bin/python -m benchmarks.bench_model [--size 1000000] [--repeats 5]

It never fails on time.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq

from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.model.mechanics import DEFAULT_FORCE_CURVE, friction_capacity
from cavs_tasks.model.modes import FrictionMode

GOAL_MEVAL_S = 1.0


def best_rate(fn: Callable[[], object], count: int, repeats: int) -> float:
    """Evaluations per second of ``fn`` (which does ``count`` evaluations), best of ``repeats``."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return count / best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--exact-points", type=int, default=300)
    args = parser.parse_args()

    geometry = CavsGeometry()
    curve = DEFAULT_FORCE_CURVE
    rng = np.random.default_rng(7)
    n, reps = args.size, args.repeats
    d = rng.uniform(0.0, geometry.d_max_mm, n)
    r = rng.uniform(0.0, 1.5, n)
    f_sc = rng.uniform(curve.f_sc_start_n, 3.0, n)
    angle = rng.uniform(0.0, np.pi, n)

    rates = {
        "np.sin (machine reference)": best_rate(lambda: np.sin(d), n, reps),
        "r_img (eq. 11, table)": best_rate(lambda: geometry.r_img(d), n, reps),
        "deformation (inverse, table)": best_rate(lambda: geometry.deformation(r), n, reps),
        "force_n (Fig. 3)": best_rate(lambda: curve.force_n(d), n, reps),
        "deformation_mm (SC branch)": best_rate(
            lambda: curve.deformation_mm(f_sc, FrictionMode.SC), n, max(1, reps // 2)
        ),
        "friction_capacity (eq. 1)": best_rate(lambda: friction_capacity(d, angle), n, reps),
    }

    # Exact baselines, per point: eq. (10)-(11) through the brentq solution of eqs. (5)-(6).
    k = args.exact_points
    w_sc = geometry.w_img(geometry.d_sc_mm, 1.0)

    def exact_r_img(x: float) -> float:
        return geometry.w_img(x, 1.0) / w_sc

    d_small = d[:k].tolist()
    r_small = r[: max(1, k // 10)].clip(0.0, geometry.r_max - 1e-9).tolist()
    exact_fwd = best_rate(lambda: [exact_r_img(x) for x in d_small], len(d_small), 3)
    exact_inv = best_rate(
        lambda: [
            brentq(lambda x, y=y: exact_r_img(x) - y, 0.0, geometry.d_max_mm, xtol=1e-12)
            for y in r_small
        ],
        len(r_small),
        1,
    )

    sin_rate = rates["np.sin (machine reference)"]
    print(f"CAVS model evaluation, {n:,} points, best of {reps}")
    print(f"{'what':32s} {'M eval/s':>10s} {'x np.sin':>9s} {'x exact':>10s}")
    exact_for = {
        "r_img (eq. 11, table)": exact_fwd,
        "deformation (inverse, table)": exact_inv,
    }
    for name, rate in rates.items():
        vs_exact = f"{rate / exact_for[name]:10.0f}" if name in exact_for else f"{'':>10s}"
        print(f"{name:32s} {rate / 1e6:10.2f} {rate / sin_rate:9.3f} {vs_exact}")
    for name, rate in (
        ("exact r_img, per point", exact_fwd),
        ("exact inverse, per point", exact_inv),
    ):
        print(f"{name:32s} {rate / 1e6:10.6f} {rate / sin_rate:9.6f}")
    r_img_m, deform_m = (
        rates["r_img (eq. 11, table)"] / 1e6,
        rates["deformation (inverse, table)"] / 1e6,
    )
    met = "met" if min(r_img_m, deform_m) >= GOAL_MEVAL_S else "NOT met"
    print(f"goal r_img and deformation >= {GOAL_MEVAL_S:g} M eval/s: {met}")
    print(
        "RESULT model"
        f" r_img_meval_s={r_img_m:.2f}"
        f" deformation_meval_s={deform_m:.2f}"
        f" sin_meval_s={sin_rate / 1e6:.2f}"
        f" r_img_vs_sin={rates['r_img (eq. 11, table)'] / sin_rate:.3f}"
        f" deformation_vs_sin={rates['deformation (inverse, table)'] / sin_rate:.3f}"
        f" exact_r_img_keval_s={exact_fwd / 1e3:.2f}"
        f" r_img_vs_exact={rates['r_img (eq. 11, table)'] / exact_fwd:.0f}"
        f" exact_deformation_keval_s={exact_inv / 1e3:.3f}"
        f" deformation_vs_exact={rates['deformation (inverse, table)'] / exact_inv:.0f}"
        f" force_meval_s={rates['force_n (Fig. 3)'] / 1e6:.2f}"
        f" force_inverse_meval_s={rates['deformation_mm (SC branch)'] / 1e6:.2f}"
        f" friction_meval_s={rates['friction_capacity (eq. 1)'] / 1e6:.2f}"
    )


if __name__ == "__main__":
    main()
