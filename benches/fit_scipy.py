#!/usr/bin/env python3
"""Time scipy's least_squares(method="lm") on the problems of benches/fit.rs, and check it reaches
the minima riedel reaches.

Run `cargo bench --bench fit` first: it writes target/fit_bench/ (Table 2, the 100 synthetic
points, the 10 000 case-resample index rows of the bootstrap with seed 1, and riedel's answer for
each replicate). Then

    python3 benches/fit_scipy.py            # needs numpy and scipy (pip install numpy scipy)

The scipy loop is what a Python user writes: one least_squares call per resample, analytic
Jacobian, MINPACK's lmder, default tolerances (ftol = xtol = gtol = 1e-8), single thread.
"""

import csv
import math
import os
import sys
import time

import numpy as np
from scipy.optimize import least_squares

HERE = os.path.dirname(os.path.abspath(__file__))
DIR = os.path.join(HERE, "..", "target", "fit_bench")
START = np.array([1.2, 2.5, 1.0, math.pi / 2])  # the published constants
EDGE_B = 1.0e3


def read_points(name):
    with open(os.path.join(DIR, name)) as f:
        rows = list(csv.DictReader(f))
    return (np.array([float(r["omega_rad"]) for r in rows]),
            np.array([float(r["s_over_t"]) for r in rows]))


def fun(p, w, y):
    return p[0] * np.arctan((p[1] * w - p[2]) * math.pi) + p[3] - y


def jac(p, w, y):
    u = (p[1] * w - p[2]) * math.pi
    g = p[0] * math.pi / (1.0 + u * u)
    return np.column_stack([np.arctan(u), g * w, -g, np.ones_like(w)])


def fit(w, y, x0, **kw):
    return least_squares(fun, x0, jac=jac, args=(w, y), method="lm", **kw)


def per_call(f, repeat):
    f()
    t = time.perf_counter()
    for _ in range(repeat):
        f()
    return (time.perf_counter() - t) / repeat


def main():
    if not os.path.isdir(DIR):
        sys.exit(f"{DIR} is missing: run `cargo bench --bench fit` first")
    w10, y10 = read_points("table2.csv")
    w100, y100 = read_points("synthetic100.csv")

    # Same minimum on Table 2, tight tolerances.
    r = fit(w10, y10, START, ftol=1e-15, xtol=1e-15, gtol=1e-15)
    print(f"table2 all free (scipy, tol 1e-15): rss {np.sum(r.fun**2):.9f}, "
          f"a b c d = {' '.join(f'{v:.7f}' for v in r.x)}")

    t10 = per_call(lambda: fit(w10, y10, START), 300)
    t100 = per_call(lambda: fit(w100, y100, START), 300)
    print(f"scipy lm one fit, table2 (10 points):    {t10 * 1e6:8.1f} us")
    print(f"scipy lm one fit, synthetic (100 points): {t100 * 1e6:8.1f} us")

    # The bootstrap loop on riedel's resamples, from riedel's main fit (as riedel does).
    main_fit = fit(w10, y10, START).x
    with open(os.path.join(DIR, "resamples_table2.csv")) as f:
        resamples = [np.array([int(i) for i in line.split(",")]) for line in f if line.strip()]
    t = time.perf_counter()
    out = [fit(w10[idx], y10[idx], main_fit) for idx in resamples]
    loop = time.perf_counter() - t
    print(f"scipy lm loop, {len(resamples)} resamples of table2, 1 thread: {loop:.2f} s")

    # Same minima: compare with riedel's replicate RSS.
    with open(os.path.join(DIR, "replicates_rust.csv")) as f:
        ours = list(csv.DictReader(f))
    same = lower_ours = lower_scipy = edge = 0
    worst = 0.0
    for o, s in zip(ours, out):
        rss_s = float(np.sum(s.fun ** 2))
        if o["at_edge"] == "true" or abs(s.x[1]) > EDGE_B or abs(s.x[2]) > EDGE_B:
            edge += 1
            continue
        if not o["rss"]:
            continue
        rss_o = float(o["rss"])
        d = (rss_o - rss_s) / max(rss_s, 1e-300)
        if abs(d) <= 1e-6:
            same += 1
            worst = max(worst, abs(d))
        elif d < 0:
            lower_ours += 1
        else:
            lower_scipy += 1
    print(f"minima vs riedel: same to 1e-6 (relative RSS) {same}, riedel lower {lower_ours}, "
          f"scipy lower {lower_scipy}, at the edge in either (|b| or |c| > 1e3) {edge}; "
          f"worst relative difference among the same {worst:.1e}")


if __name__ == "__main__":
    main()
