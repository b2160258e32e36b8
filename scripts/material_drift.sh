#!/usr/bin/env bash
# Issue 23: the macro properties (E, direct-tension σ_t, UCS) of the paper's Table 1 material on
# generated prisms of 5, 7, 10, 14 and 20 diameters across their width, three packings each
# (sims/materials/drift/*.toml), measured with `riedel calibrate --measure-only` into
# sims/out/material_drift/<spec>/; then the table reports/dem_material/drift.csv.
# Usage: RIEDEL=path/to/riedel bash scripts/material_drift.sh
set -euo pipefail
R=${RIEDEL:-riedel}
for f in sims/materials/drift/*.toml; do
  n=$(basename "$f" .toml)
  [ -f "sims/out/material_drift/$n/calibration.json" ] || nice -n 10 "$R" calibrate "$f" --measure-only --out "sims/out/material_drift/$n" --threads 1 --quiet
done
python3 scripts/material_table.py sims/out/material_drift reports/dem_material/drift.csv
