"""Red-area detector against the straightforward HSV pipeline, at 640 x 480.

Run: ``.venv/bin/python -m benchmarks.bench_red_area``. Times, in the same
run and interleaved call by call on fresh copies of rendered noisy frames
(12 deformations from 0.5 to 3.9 mm, cycled; the copy stands for the camera
driver delivering the frame):

- baseline: cv2.cvtColor BGR->HSV, two cv2.inRange (hue wrap),
  cv2.bitwise_or, cv2.countNonZero (``hsv_red_area``);
- detector: ``RedAreaDetector().red_area``;
- copy: ``frame.copy()``, the cost of touching the frame once.

and the accuracy of both: r_img measured (area at d over area at d_SC) against
the true ratio of the rendered areas, which is eq. (11). Never fails on time.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from cavs_tasks.perception import (
    FingertipRenderer,
    RedAreaDetector,
    RenderConfig,
    hsv_red_area,
)

D_MM = np.round(np.linspace(0.5, 3.9, 12), 3)


def _ratio_errors(
    measure: Callable[[np.ndarray], float], renderer: FingertipRenderer, frames: list[np.ndarray]
) -> list[float]:
    d_sc = renderer.geometry.d_sc_mm
    true_ref = renderer.true_red_area(d_sc)
    ref = measure(frames[-1])
    return [
        measure(f) / ref - renderer.true_red_area(float(d)) / true_ref
        for d, f in zip(D_MM, frames[:-1], strict=True)
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3000, help="timed calls per method")
    parser.add_argument("--noise", type=float, default=6.0, help="sensor noise, DN")
    args = parser.parse_args(argv)

    config = RenderConfig(
        width_px=640, height_px=480, noise_sigma_dn=args.noise, highlights=4, seed=7
    )
    renderer = FingertipRenderer(config)
    frames = [renderer.render(float(d)) for d in D_MM]
    frames.append(renderer.render(renderer.geometry.d_sc_mm))
    detector = RedAreaDetector()
    methods: dict[str, Callable[[np.ndarray], object]] = {
        "baseline (HSV)": hsv_red_area,
        "detector": detector.red_area,
        "frame copy": np.copy,
    }
    for frame in frames:  # warm-up: caches, constant arrays, OpenCV threads
        for fn in methods.values():
            fn(frame)
    times: dict[str, list[float]] = {name: [] for name in methods}
    names = list(methods)
    for i in range(args.rounds):
        # A fresh frame as a camera driver delivers it (just written, so in
        # cache), cycling through the deformations; each method then
        # measures it, who runs first rotating from round to round.
        frame = frames[i % len(frames)].copy()
        for name in names[i % 3 :] + names[: i % 3]:
            t0 = time.perf_counter()
            methods[name](frame)
            times[name].append(time.perf_counter() - t0)
    med = {name: statistics.median(ts) * 1e3 for name, ts in times.items()}

    err_base = _ratio_errors(hsv_red_area, renderer, frames)
    err_det = _ratio_errors(detector.red_area, renderer, frames)
    max_base = max(abs(e) for e in err_base)
    max_det = max(abs(e) for e in err_det)
    speedup = med["baseline (HSV)"] / med["detector"]
    copy_multiple = med["detector"] / med["frame copy"]

    print(f"640 x 480 frames, {args.noise:g} DN noise, 4 highlights, {args.rounds} calls each")
    print(f"{'method':<16} {'median ms':>10} {'x copy':>8} {'max |r err|':>12}")
    print(
        f"{'baseline (HSV)':<16} {med['baseline (HSV)']:>10.4f} "
        f"{med['baseline (HSV)'] / med['frame copy']:>8.2f} {max_base:>12.5f}"
    )
    print(f"{'detector':<16} {med['detector']:>10.4f} {copy_multiple:>8.2f} {max_det:>12.5f}")
    print(f"{'frame copy':<16} {med['frame copy']:>10.4f} {1.0:>8.2f} {'':>12}")
    print(f"speed-up detector vs baseline: {speedup:.2f}x")
    print(f"{'d mm':>6} {'true r':>8} {'HSV err':>9} {'det err':>9}")
    true_ref = renderer.true_red_area(renderer.geometry.d_sc_mm)
    for d, eb, ed in zip(D_MM, err_base, err_det, strict=True):
        r = renderer.true_red_area(float(d)) / true_ref
        print(f"{d:>6.2f} {r:>8.4f} {eb:>+9.5f} {ed:>+9.5f}")
    print(
        f"RESULT red_area speedup={speedup:.2f} copy_multiple={copy_multiple:.2f} "
        f"max_ratio_err={max_det:.5f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
