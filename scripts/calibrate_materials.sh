#!/usr/bin/env bash
# Issue 24: the body materials (sims/materials/{ice_ih,granite,mars_basalt}.toml) calibrated on
# the standard packing; each into sims/materials/<name>/ (material.toml, calibration.json,
# calibration.csv, runs/). Usage: RIEDEL=path/to/riedel bash scripts/calibrate_materials.sh
set -uo pipefail
R=${RIEDEL:-riedel}
for m in ice_ih granite mars_basalt; do
  echo "== $(date -u +%FT%TZ) $m"
  nice -n 10 "$R" calibrate "sims/materials/$m.toml" --out "sims/materials/$m" --threads 1 || echo "($m: not within the tolerance, see sims/materials/$m/)"
done
