"""Red-area detector against the straightforward HSV pipeline, at 640 x 480 by default.

Run: ``.venv/bin/python -m benchmarks.bench_red_area`` (``--size 320x240`` for
the simulator's frames). Times, in the same
run, on rendered noisy frames (12 deformations from 0.5 to 3.9 mm, cycled),
A: interleaved call by call, each round on a fresh copy of the frame (the
copy stands for the camera driver delivering it; this is the RESULT line);
B: in alternating blocks of 50 calls per method, as each would run alone in
a camera loop:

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


def _interleaved(
    methods: dict[str, Callable[[np.ndarray], object]], frames: list[np.ndarray], rounds: int
) -> dict[str, float]:
    """Median ms per call, the methods taking turns call by call on fresh frames."""
    times: dict[str, list[float]] = {name: [] for name in methods}
    names = list(methods)
    for i in range(rounds):
        # A fresh frame as a camera driver delivers it (just written), cycling
        # through the deformations; each method then measures it, who runs
        # first rotating from round to round.
        frame = frames[i % len(frames)].copy()
        for name in names[i % 3 :] + names[: i % 3]:
            t0 = time.perf_counter()
            methods[name](frame)
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(ts) * 1e3 for name, ts in times.items()}


def _blocks(
    methods: dict[str, Callable[[np.ndarray], object]],
    frames: list[np.ndarray],
    rounds: int,
    block: int = 50,
) -> dict[str, float]:
    """Median ms per call, the methods taking turns in blocks of calls over the frame pool.

    Within a block a method runs alone, as it would in a camera loop; the
    blocks alternate so that drifts in machine load hit every method alike.
    """
    times: dict[str, list[float]] = {name: [] for name in methods}
    names = list(methods)
    for b in range(max(1, rounds // block)):
        for name in names[b % 3 :] + names[: b % 3]:
            fn = methods[name]
            for j in range(block):
                frame = frames[(b * block + j) % len(frames)]
                t0 = time.perf_counter()
                fn(frame)
                times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(ts) * 1e3 for name, ts in times.items()}


def _size(text: str) -> tuple[int, int]:
    """``WxH`` as (width, height) in px."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 320x240, got {text!r}") from None
    if width < 16 or height < 16:
        raise argparse.ArgumentTypeError(f"expected at least 16x16, got {text!r}")
    return width, height


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3000, help="timed calls per method")
    parser.add_argument("--noise", type=float, default=6.0, help="sensor noise, DN")
    parser.add_argument("--size", type=_size, default=(640, 480), help="frame WxH, px")
    args = parser.parse_args(argv)

    width, height = args.size
    config = RenderConfig(
        width_px=width, height_px=height, noise_sigma_dn=args.noise, highlights=4, seed=7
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
    for frame in frames:  # warm-up: caches, OpenCV threads
        for fn in methods.values():
            fn(frame)
    med = _interleaved(methods, frames, args.rounds)
    steady = _blocks(methods, frames, args.rounds)

    err_base = _ratio_errors(hsv_red_area, renderer, frames)
    err_det = _ratio_errors(detector.red_area, renderer, frames)
    max_base = max(abs(e) for e in err_base)
    max_det = max(abs(e) for e in err_det)
    speedup = med["baseline (HSV)"] / med["detector"]
    copy_multiple = med["detector"] / med["frame copy"]

    print(
        f"{width} x {height} frames, {args.noise:g} DN noise, 4 highlights, "
        f"{args.rounds} calls each"
    )
    print("A: interleaved call by call on fresh frame copies (RESULT); B: blocks of 50 calls")
    header = f"{'method':<16} {'A ms':>8} {'A x copy':>9} {'B ms':>8} {'B x copy':>9}"
    print(f"{header} {'max |r err|':>12}")
    errors = {"baseline (HSV)": f"{max_base:>12.5f}", "detector": f"{max_det:>12.5f}"}
    for name in methods:
        print(
            f"{name:<16} {med[name]:>8.4f} {med[name] / med['frame copy']:>9.2f} "
            f"{steady[name]:>8.4f} {steady[name] / steady['frame copy']:>9.2f} "
            f"{errors.get(name, ''):>12}"
        )
    steady_speedup = steady["baseline (HSV)"] / steady["detector"]
    print(f"speed-up detector vs baseline: A {speedup:.2f}x, B {steady_speedup:.2f}x")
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
