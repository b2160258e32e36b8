#!/usr/bin/env python3
"""Print the README's DEM tables (markdown) from the sweep's CSV outputs.

Usage: scripts/md_tables.py reports/table2_dem_vs_paper.csv [reports/dem_resolution/resolution.csv]
"""
import csv
import sys


def f(v, nd=1):
    return "—" if v in ("", None) else f"{float(v):.{nd}f}"


def pm(m, sd, nd):
    if m in ("", None):
        return "—"
    return f(m, nd) + ("" if sd in ("", None) else " ± " + f(sd, nd))


def table2(path):
    print("| config | runs (stable) | first gen. ω [°] | first gen. S/T | longer ω [°] | longer S/T | longer in | ω paper [°] | S/T paper |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in csv.DictReader(open(path)):
        print(
            f"| {r['id']} | {r['realizations']} ({r['stable_realizations']}) | "
            f"{pm(r['omega_deg'], r['omega_sd_deg'], 1)} | {pm(r['s_over_t'], r['s_over_t_sd'], 2)} | "
            f"{pm(r['longer_omega_deg'], r['longer_omega_sd_deg'], 1)} | {pm(r['longer_s_over_t'], r['longer_s_over_t_sd'], 2)} | "
            f"{r['longer_realizations']} | {f(r['paper_omega_deg'], 0)} | {f(r['paper_s_over_t'], 2)} |"
        )


def resolution(path):
    print("| config | diameters across T | particles | runs | first gen. ω [°] | first gen. S/T | longer ω [°] | longer S/T |")
    print("|---|---|---|---|---|---|---|---|")
    for r in csv.DictReader(open(path)):
        print(
            f"| {r['id']} | {f(r['diameters_across_t'], 0)} | {r['particles']} | {r['realizations']} | "
            f"{pm(r['omega_deg'], r['omega_sd_deg'], 1)} | {pm(r['s_over_t'], r['s_over_t_sd'], 2)} | "
            f"{pm(r['longer_omega_deg'], r['longer_omega_sd_deg'], 1)} | {pm(r['longer_s_over_t'], r['longer_s_over_t_sd'], 2)} |"
        )


if __name__ == "__main__":
    table2(sys.argv[1])
    if len(sys.argv) > 2:
        print()
        resolution(sys.argv[2])
