#!/usr/bin/env bash
# Issue 24: the DEM points of each catalogued body. Writes the configs (scripts/body_configs.py,
# from sims/bodies/bodies.toml and the calibrated materials of sims/materials/<name>/), then per
# body a sweep of its three thicknesses × SEEDS (default 1-4) into sims/out/bodies/. The
# committed tables are made afterwards from the finished runs:
#   riedel sweep sims/bodies/<body>/*.toml --seeds 1-4 --out sims/out/bodies --measure-only \
#       --reports reports/bodies/<body> --add-to-dataset=datasets/dem_bodies.csv
# (the committed reports/bodies: all bodies at once with --seeds 1-8, docs/bodies.md; only
# every box has seeds 1-4 since Earth and Mars were rerun with the calibrated materials)
# Usage: RIEDEL=path/to/riedel SEEDS=1-4 bash scripts/bodies.sh [BODY ...]   (default: all; hours)
set -euo pipefail
R=${RIEDEL:-riedel}
SEEDS=${SEEDS:-1-4}
python3 scripts/body_configs.py
bodies=("$@")
[ ${#bodies[@]} -gt 0 ] || bodies=(europa earth mars ganymede enceladus)
for b in "${bodies[@]}"; do
  echo "== $(date -u +%FT%TZ) $b seeds $SEEDS"
  nice -n ${NICE:-5} "$R" sweep sims/bodies/$b/*.toml --seeds "$SEEDS" --out sims/out/bodies \
      --reports /tmp/bodies_$b
done
echo "== $(date -u +%FT%TZ) done"
