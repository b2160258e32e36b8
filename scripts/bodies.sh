#!/usr/bin/env bash
# Issue 24: the DEM points of each catalogued body. Writes the configs (scripts/body_configs.py,
# from sims/bodies/bodies.toml and the calibrated materials of sims/materials/<name>/), then per
# body a sweep of its three thicknesses × seeds 1-4 into sims/out/bodies/, its tables into
# reports/bodies/<body>/ and its points into datasets/dem_bodies.csv.
# Usage: RIEDEL=path/to/riedel bash scripts/bodies.sh [BODY ...]   (default: all; hours)
set -euo pipefail
R=${RIEDEL:-riedel}
python3 scripts/body_configs.py
bodies=("$@")
[ ${#bodies[@]} -gt 0 ] || bodies=(europa ganymede enceladus earth mars)
for b in "${bodies[@]}"; do
  echo "== $(date -u +%FT%TZ) $b"
  nice -n 5 "$R" sweep sims/bodies/$b/*.toml --seeds 1-4 --out sims/out/bodies \
      --reports reports/bodies/$b --add-to-dataset=datasets/dem_bodies.csv
done
echo "== $(date -u +%FT%TZ) done"
