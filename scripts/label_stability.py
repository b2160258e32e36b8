#!/usr/bin/env python3
"""Issue 23, item 2: how well do the hand labels themselves define the `longer` set that the
measurement is held to (count ±1, ω ± 3°, S ± 15 %)? Two checks, from the labels alone (no
measurement is run or read):

1. `cut`: each labelled field and offset, its labelled segments re-cut by length at 0.35, 0.40,
   0.45 and 0.50·T (the cuts the labellers used lie in 0.38–0.50·T), against the labelled
   `longer` set, with the issue's tolerances. A set whose count, ω or S moves past them when the
   cut moves by 0.05·T is defined no better than that by its labels.
2. `cut_step`: the set cut at c + 0.05·T against the set cut at c (c = 0.35, 0.40, 0.45), the
   same segments: how far a set defined by length alone moves when its cut moves by 0.05·T.
3. `second_labeller`: where `tests/fixtures/labelled/<field>/second_labeller/labels.csv` exists
   (a second, blind labelling of the same field with the same conventions and a 40 m cut), its
   `longer` set against the first labeller's, with the issue's tolerances.

4. `measurement_within_labellers` (with `--measured reports/measure_vs_labels.csv`, the
   committed output of scripts/measure_vs_labels.py; no measurement is run here): on every
   offset labelled twice, whether each method's (n, ω, S) lies within the two labellers' span
   widened by the issue's tolerances (n in [min − 1, max + 1], ω in [min − 3°, max + 3°], S in
   [0.85·min, 1.15·max]): the measurement as close to the labels as they are to each other.

Usage: /usr/bin/python3 scripts/label_stability.py reports/label_stability.csv [--measured reports/measure_vs_labels.csv]
"""
import csv
import importlib.util
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("lr", os.path.join(HERE, "label_render.py"))
lr = importlib.util.module_from_spec(spec)
spec.loader.exec_module(lr)

LAB = os.path.join(HERE, "..", "tests", "fixtures", "labelled")
# Field → T [m]. This script runs no measurement, so held-out fields' labels may be read.
FIELDS = {
    "yade_T60_d8": 60.0,
    "yade_T100_d10_seed11": 100.0,
    "yade_T100_d10_seed12": 100.0,
    "yade_T100_d10_seed13": 100.0,
    "yade_T100_d10_seed14": 100.0,
    "yade_T100_d10_seed15": 100.0,
    "yade_T100_d10_seed16": 100.0,
    # held out for the next measurement change: labelled twice, not measured (no row in
    # reports/measure_vs_labels.csv, so no measurement rows here)
    "yade_T100_d10_seed17": 100.0,
    "riedel_PSS_Tref_d7_seed1": 100.0,
    "riedel_TT_20_d7_seed1": 100.0,
}
CUTS = (0.35, 0.40, 0.45, 0.50)
COUNT_TOL, OMEGA_TOL_DEG, SPACING_TOL = 1, 3.0, 0.15


def length_m(l):
    return math.hypot(l["x2"] - l["x1"], l["y2"] - l["y1"])


def stats(ls):
    """(n, mean ω [deg], mean S [m]) of a set of segments, by the labels' rules."""
    n = len(ls)
    if n == 0:
        return 0, float("nan"), float("nan")
    om = float(np.mean([lr.omega_deg(l) for l in ls]))
    ys = sorted(lr.fault_y(l)[0] for l in ls)
    return n, om, (float(np.mean(np.diff(ys))) if n > 1 else float("nan"))


def agree(a, ref):
    ok = (abs(a[0] - ref[0]) <= COUNT_TOL, abs(a[1] - ref[1]) <= OMEGA_TOL_DEG,
          abs(a[2] / ref[2] - 1.0) <= SPACING_TOL)
    return ok


def labels(path):
    return [l for l in lr.read_labels(path) if not l.get("none")]


def within(q, a, b):
    """Whether (n, ω, S) `q` lies in the span of `a` and `b` widened by the tolerances."""
    lo = [min(a[i], b[i]) for i in range(3)]
    hi = [max(a[i], b[i]) for i in range(3)]
    return (lo[0] - COUNT_TOL <= q[0] <= hi[0] + COUNT_TOL,
            lo[1] - OMEGA_TOL_DEG <= q[1] <= hi[1] + OMEGA_TOL_DEG,
            (1 - SPACING_TOL) * lo[2] <= q[2] <= (1 + SPACING_TOL) * hi[2])


def main():
    out = sys.argv[1]
    measured = {}
    if "--measured" in sys.argv:
        i = sys.argv.index("--measured") + 1
        if i >= len(sys.argv):
            sys.exit("label_stability.py: --measured needs a path (reports/measure_vs_labels.csv)")
        for r in csv.DictReader(open(sys.argv[i])):
            if r["rule"] == "longer":
                f = lambda k: float(r[k]) if r[k] not in ("", "None") else float("nan")
                measured[(r["field"], float(r["offset_m"]), r["method"])] = (
                    int(r["n"]), f("omega_deg"), f("spacing_m"))
    rows = []
    for name, T in FIELDS.items():
        first = labels(os.path.join(LAB, name, "labels.csv"))
        second_path = os.path.join(LAB, name, "second_labeller", "labels.csv")
        second = labels(second_path) if os.path.exists(second_path) else None
        for off in sorted({l["offset"] for l in first}):
            ls = [l for l in first if l["offset"] == off]
            ref = stats([l for l in ls if l["cls"] == "longer"])

            def row(check, setting, s, ref=ref):
                ok = agree(s, ref)
                rows.append(dict(field=name, offset_m=off, check=check, setting=setting,
                                 ref_n=ref[0], ref_omega_deg=round(ref[1], 2),
                                 ref_spacing_m=round(ref[2], 1), n=s[0],
                                 omega_deg=round(s[1], 2), spacing_m=round(s[2], 1),
                                 count_ok=ok[0], omega_ok=ok[1], spacing_ok=ok[2],
                                 passes=all(ok)))

            for c in CUTS:
                row("cut", f"length >= {c:.2f} T",
                    stats([l for l in ls if length_m(l) >= c * T]))
            for c in CUTS[:-1]:
                row("cut_step", f"length >= {c + 0.05:.2f} T vs >= {c:.2f} T",
                    stats([l for l in ls if length_m(l) >= (c + 0.05) * T]),
                    ref=stats([l for l in ls if length_m(l) >= c * T]))
            if second is not None:
                s2 = stats([l for l in second if l["offset"] == off and l["cls"] == "longer"])
                row("second_labeller", "longer (40 m cut)", s2)
                for (fld, o, method), q in sorted(measured.items()):
                    if fld != name or o != off:
                        continue
                    ok = within(q, ref, s2)
                    rows.append(dict(field=name, offset_m=off, check="measurement_within_labellers",
                                     setting=method, ref_n=f"{ref[0]}|{s2[0]}",
                                     ref_omega_deg=f"{ref[1]:.2f}|{s2[1]:.2f}",
                                     ref_spacing_m=f"{ref[2]:.1f}|{s2[2]:.1f}", n=q[0],
                                     omega_deg=round(q[1], 2), spacing_m=round(q[2], 1),
                                     count_ok=ok[0], omega_ok=ok[1], spacing_ok=ok[2],
                                     passes=all(ok)))
    tmp = out + ".tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, out)
    for check in ("cut", "cut_step", "second_labeller", "measurement_within_labellers"):
        rs = [r for r in rows if r["check"] == check]
        if not rs:
            continue
        if check != "second_labeller":
            what = {"cut": "agree with the labelled longer set",
                    "cut_step": "agree within the tolerances",
                    "measurement_within_labellers": "within the two labellers' span (± tolerances)"}[check]
            for setting in sorted({r["setting"] for r in rs}):
                sub = [r for r in rs if r["setting"] == setting]
                print(f"{check} {setting}: {sum(r['passes'] for r in sub)} of {len(sub)} offsets {what} "
                      f"(count {sum(r['count_ok'] for r in sub)}, ω {sum(r['omega_ok'] for r in sub)}, "
                      f"S {sum(r['spacing_ok'] for r in sub)})")
        else:
            for r in rs:
                print(f"second labeller {r['field']} {r['offset_m']}: n {r['n']} vs {r['ref_n']}, "
                      f"ω {r['omega_deg']} vs {r['ref_omega_deg']}, S {r['spacing_m']} vs "
                      f"{r['ref_spacing_m']}: {'agree' if r['passes'] else 'disagree'}")
            print(f"second labeller: {sum(r['passes'] for r in rs)} of {len(rs)} offsets agree")


if __name__ == "__main__":
    main()
