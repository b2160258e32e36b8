#!/usr/bin/env python3
"""Collect `riedel calibrate` outcomes (calibration.json under each folder of ARGV[1]) into one
CSV (ARGV[2]): per folder the prism (diameters across, seed, spheres, bonds, bonds per sphere),
the micro-parameters and the macro properties of the last evaluation: E over the whole length
L0 (the compression run's own, `youngs_modulus_over_l0_pa`), the deforming length's share of
L0, E of the deforming length (`youngs_modulus_pa`), σ_t and UCS."""
import csv, json, os, sys

root, out = sys.argv[1], sys.argv[2]
rows = []
for name in sorted(os.listdir(root)):
    p = os.path.join(root, name, "calibration.json")
    if not os.path.exists(p):
        continue
    c = json.load(open(p))
    s, m, q = c["spec"], c["material"], c["measured"]
    last = c["evaluations"] - 1
    comp = json.load(open(os.path.join(root, name, "runs", f"{last:02d}_compression", "summary.json")))
    rows.append({
        "spec": name,
        "diameters_across": s["prism"]["diameters_across"],
        "seed": s["prism"]["seed"],
        "spheres": c["particles"],
        "bonds": c["bonds"],
        "bonds_per_sphere": round(2 * c["bonds"] / c["particles"], 4),
        "young_modulus_micro_pa": m["young_modulus_pa"],
        "tensile_strength_micro_pa": m["tensile_strength_pa"],
        "cohesion_micro_pa": m["cohesion_pa"],
        "ks_over_kn": m["ks_over_kn"],
        "youngs_modulus_over_l0_pa": float(f'{comp["young_modulus_pa"]:.7g}'),
        "free_length_over_l0": round(comp["setup"]["free_length_m"] / comp["setup"]["length_m"], 6),
        "youngs_modulus_pa": float(f'{q["youngs_modulus_pa"]:.7g}'),
        "tensile_strength_pa": float(f'{q["tensile_strength_pa"]:.7g}'),
        "ucs_pa": float(f'{q["ucs_pa"]:.7g}'),
        "evaluations": c["evaluations"],
        "converged": c["converged"],
    })
os.makedirs(os.path.dirname(out), exist_ok=True)
with open(out, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)
print(f"{len(rows)} rows -> {out}")
