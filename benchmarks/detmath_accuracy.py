"""The worst-case error of fb_common.detmath against the C library's functions (Python's math).

    ./run python benchmarks/detmath_accuracy.py [--samples N] [--seed S]

For each function and argument range: N arguments drawn uniformly (and N log-uniformly where the
range spans decades, both signs), plus edge cases; prints the largest difference in units of the
last place of libm's result (ulp), the share of arguments where the two differ at all, and the
argument of the worst case. libm is itself within about 1 ulp of the truth, so these are
differences between two approximations, not errors against the exact value. No result is read
from a file; the run's output is the record (docs/results/benchmarks/detmath-accuracy.txt).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable

import numpy as np

from fb_common import detmath


def ulp_differences(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """|ours - theirs| in ulps of theirs (N,); 0 where both are the same float or both nan."""
    same = (ours == theirs) | (np.isnan(ours) & np.isnan(theirs))
    ulp = np.array([math.ulp(float(t)) for t in theirs])
    with np.errstate(invalid="ignore"):
        out = np.abs(ours - theirs) / ulp
    out[same] = 0.0
    return out


def arguments(rng: np.random.Generator, lo: float, hi: float, n: int) -> np.ndarray:
    """n uniform draws on [lo, hi], and n log-uniform in magnitude (both signs) past 1e3."""
    uniform = rng.uniform(lo, hi, n)
    span = max(abs(lo), abs(hi))
    if span < 1e3:
        return uniform
    magnitude = np.exp(rng.uniform(math.log(1e-8), math.log(span), n))
    return np.concatenate([uniform, magnitude * rng.choice([-1.0, 1.0], n)])


def measure_unary(
    name: str, ours: Callable[[float], float], libm: Callable[[float], float], x: np.ndarray
) -> tuple[str, float, float, float]:
    mine = np.array([ours(float(v)) for v in x])
    ref = np.array([libm(float(v)) for v in x])
    diff = ulp_differences(mine, ref)
    worst = int(np.argmax(diff))
    return name, float(diff[worst]), float(np.mean(diff > 0)), float(x[worst])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    n = args.samples
    rows = []
    for lo, hi in [(-math.pi / 4, math.pi / 4), (-10.0, 10.0), (-1e3, 1e3), (-1e5, 1e5)]:
        x = arguments(rng, lo, hi, n)
        rows.append(measure_unary(f"sin  [{lo:g}, {hi:g}]", detmath.sin, math.sin, x))
        rows.append(measure_unary(f"cos  [{lo:g}, {hi:g}]", detmath.cos, math.cos, x))
        s_c = [detmath.sincos(float(v)) for v in x]
        for k, (label, libm) in enumerate([("sincos.sin", math.sin), ("sincos.cos", math.cos)]):
            mine = np.array([p[k] for p in s_c])
            diff = ulp_differences(mine, np.array([libm(float(v)) for v in x]))
            rows.append(
                (f"{label} [{lo:g}, {hi:g}]", float(diff.max()), float(np.mean(diff > 0)), 0.0)
            )
    for lo, hi in [(-1.0, 1.0), (-25.0, 25.0)]:
        x = arguments(rng, lo, hi, n)
        rows.append(measure_unary(f"tanh [{lo:g}, {hi:g}]", detmath.tanh, math.tanh, x))
    x = arguments(rng, -1e-6, 1e-6, n)
    rows.append(measure_unary("tanh [-1e-6, 1e-6]", detmath.tanh, math.tanh, x))
    for scale in (1.0, 1e3):
        ys = rng.normal(0.0, scale, n)
        xs = rng.normal(0.0, scale, n)
        mine = np.array([detmath.atan2(float(a), float(b)) for a, b in zip(ys, xs, strict=True)])
        ref = np.array([math.atan2(float(a), float(b)) for a, b in zip(ys, xs, strict=True)])
        diff = ulp_differences(mine, ref)
        rows.append(
            (f"atan2 (normal, scale {scale:g})", float(diff.max()), float(np.mean(diff > 0)), 0.0)
        )
    for eta in (1.0, 15.0, 20.0, 30.0):
        for y in (eta + 1.0, 1.0 / (eta + 1.0), -(eta + 1.0)):
            x = rng.uniform(0.0, 2.0, n)
            mine = detmath.power(x, y)
            with np.errstate(all="ignore"):
                ref = np.array([math.pow(float(v), y) if v > 0 else 0.0 for v in x])
            keep = np.isfinite(ref) & (ref > 0) & (np.abs(y * np.log(np.maximum(x, 1e-300))) <= 700)
            diff = ulp_differences(mine[keep], ref[keep])
            rows.append(
                (f"pow x in [0, 2], y = {y:.6g}", float(diff.max()), float(np.mean(diff > 0)), 0.0)
            )
    x = np.exp(rng.uniform(-700.0, 700.0, n))
    y = rng.uniform(-1.0, 1.0, n)
    mine = np.array([detmath.pow_(float(a), float(b)) for a, b in zip(x, y, strict=True)])
    ref = np.array([math.pow(float(a), float(b)) for a, b in zip(x, y, strict=True)])
    diff = ulp_differences(mine, ref)
    rows.append(
        ("pow x in [e^-700, e^700], y in [-1, 1]", float(diff.max()), float(np.mean(diff > 0)), 0.0)
    )

    print(f"fb_common.detmath against libm (math.*), {n:,} arguments per range, seed {args.seed}")
    print(f"{'function and range':44s} {'max ulp':>8s} {'differ':>8s}")
    for name, worst, share, _ in rows:
        print(f"{name:44s} {worst:8.3f} {100 * share:7.3f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
