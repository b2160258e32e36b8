#!/usr/bin/env python3
"""Estimate the saturation test's intact fraction from a shipped top view (an SVG of riedel).

The saturation test (`dem::measure::track`, docs/dem.md) counts the measured region's cells of
T/10 that hold no measured crack. A run measured before the test existed keeps no crack data in
git, only its top views. This script reads a top view back: the crack dots (integer pixels), the
unshaded measured region, the y axis' ticks (pixels per metre) and T from the panel ("T = … m"),
and prints the fraction of T/10 cells with no dot. The pixel grid (about 1.3 m at the standard
box) makes it an estimate; `riedel` itself computes the fraction from the cracks.

Usage: scripts/topview_intact.py reports/dem_standard/topview_longer_*.svg
"""
import re
import sys

DOT = r'<circle cx="(-?\d+)" cy="(-?\d+)" r="2" opacity="0.8" fill="#(?:D21E1E|1E46D2)"'
SHADE = (r'<rect x="(\d+)" y="(\d+)" width="(\d+)" height="(\d+)" opacity="0.25" '
         r'fill="#787878"')
TICK = r'<text x="\d+" y="(\d+)" dy="0.5ex" text-anchor="end"[^>]*>\s*(-?[\d.]+)\s*</text>'


def intact(path, cell_over_t=0.1):
    s = open(path).read()
    ticks = [(float(py), float(v)) for py, v in re.findall(TICK, s)]
    (p0, v0), (p1, v1) = ticks[0], ticks[-1]
    px_per_m = abs(p1 - p0) / abs(v1 - v0)
    t_m = float(re.search(r"T = ([\d.]+) m", s).group(1))
    rects = [tuple(map(int, m)) for m in re.findall(SHADE, s)]
    rects = [r for r in rects if r[3] > 20]  # not the legend's swatch (12 px)
    tall = max(r[3] for r in rects)
    sides = sorted(r for r in rects if r[3] > 0.8 * tall)
    ends = [r for r in rects if r not in sides]
    x0, x1 = sides[0][0] + sides[0][2], sides[-1][0]
    y0 = min(r[1] + r[3] for r in ends)
    y1 = max(r[1] for r in ends)
    cell = cell_over_t * t_m * px_per_m
    nx, ny = int((x1 - x0) / cell), int((y1 - y0) / cell)
    ox = 0.5 * (x0 + x1 - nx * cell)
    oy = 0.5 * (y0 + y1 - ny * cell)
    hit = set()
    for cx, cy in re.findall(DOT, s):
        ix, iy = (int(cx) - ox) / cell, (int(cy) - oy) / cell
        if 0 <= ix < nx and 0 <= iy < ny:
            hit.add((int(ix), int(iy)))
    return 1.0 - len(hit) / (nx * ny)


if __name__ == "__main__":
    print("top_view,intact_fraction_estimate")
    for p in sys.argv[1:]:
        print(f"{p},{intact(p):.3f}")
