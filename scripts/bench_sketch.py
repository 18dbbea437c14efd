#!/usr/bin/python3
"""Benchmark of skelform.sketch.build (Pipeline B): refinement + mapping + building, whole call.

    /usr/bin/python3 scripts/bench_sketch.py [--repeat 15]

Builds synthetic sketches of 20 elements / 5,000 points and 100 elements / 25,000 points (a
grid of open tubes, closed tubes, ellipsoids, prisms and complex prisms, every stroke sampled
densely with deterministic noise, as a tablet would) and prints the median wall time of
``sketch.build``. Target: under 20 ms for the 20-element sketch. While the element builders are
the temporary stub the figure covers the front half only (refinement, fits, mapping); the
script says so.
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))

from skelform import sketch  # noqa: E402


def closed(points_fn, n, rng, noise):
    t = np.arange(n) / n
    return points_fn(t) + rng.normal(0, noise, (n, 2))


def element(kind, cx, cy, n, rng, noise=0.15):
    """Strokes of one element of `kind` centred at (cx, cy), about n points in all."""
    def ring(r, ry=None):
        return lambda t: np.c_[cx + r * np.cos(2 * np.pi * t), cy + (ry or r) * np.sin(2 * np.pi * t)]

    def box(w, h):
        def f(t):
            s = (t * 4) % 4
            e = np.floor(s).astype(int)
            u = s - e
            x = np.select([e == 0, e == 1, e == 2, e == 3], [-w + 2 * w * u, w + 0 * u, w - 2 * w * u, -w + 0 * u])
            y = np.select([e == 0, e == 1, e == 2, e == 3], [-h + 0 * u, -h + 2 * h * u, h + 0 * u, h - 2 * h * u])
            return np.c_[cx + x, cy + y]
        return f

    if kind == "open_tube":
        m = n * 3 // 4
        skel = np.c_[np.linspace(cx - 34, cx + 34, n - m), np.full(n - m, cy)] + rng.normal(0, noise, (n - m, 2))
        return [("contour", closed(box(40, 16), m, rng, noise)), ("skeleton", skel)]
    if kind == "closed_tube":
        a, b = n * 2 // 5, n * 1 // 4
        return [("contour", closed(ring(40), a, rng, noise)), ("contour", closed(ring(20), b, rng, noise)),
                ("skeleton", closed(ring(30), n - a - b, rng, noise))]
    if kind == "ellipsoid":
        return [("ellipse", closed(ring(25, 40), n, rng, noise))]
    if kind == "prism":
        return [("contour", closed(box(35, 30), n, rng, noise))]
    m = n * 2 // 3
    return [("contour", closed(box(40, 40), m, rng, noise)), ("contour", closed(box(15, 15), n - m, rng, noise))]


def synthetic_sketch(elements, points):
    rng = np.random.default_rng(7)
    kinds = ["open_tube", "closed_tube", "ellipsoid", "prism", "complex_prism"]
    cols = int(np.ceil(np.sqrt(elements)))
    strokes = []
    for i in range(elements):
        strokes += element(kinds[i % 5], 100.0 * (i % cols), 100.0 * (i // cols), points // elements, rng)
    return strokes


def bench(elements, points, repeat):
    strokes = synthetic_sketch(elements, points)
    total = sum(len(p) for _, p in strokes)
    result = sketch.build(strokes)  # warm-up
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        sketch.build(strokes)
        times.append((time.perf_counter() - t0) * 1e3)
    built = len(result.elements)
    print("%3d elements, %6d points, %3d strokes: median %7.2f ms (min %.2f, max %.2f; %d built, %d diagnostics)"
          % (elements, total, len(strokes), statistics.median(times), min(times), max(times), built,
             len(result.diagnostics)))
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    results = [bench(20, 5000, args.repeat), bench(100, 25000, max(3, args.repeat // 3))]
    if any(r.pending for r in results):
        print("note: the element builders are the temporary stub ('not built yet'): these times cover refinement, "
              "fits and mapping only")


if __name__ == "__main__":
    main()
