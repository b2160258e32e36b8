#!/usr/bin/env bash
# The DEM length-scale runs of issue 23 (item 1): the resolution ladder (5, 7, 14, 20 diameters
# across T; 10 is the standard ensemble) and the box-length study (L = 24 T; 12 T is the standard
# ensemble), PSS_Tref and TT_20, seeds 1-4. Cheap rungs first; runs whose record is already in
# reports/dem_resolution/dem_standard/ (10, 14 and 20 across T, seeds 1-2 and PSS_Tref_d20 3-4)
# are not run again. Each run goes to sims/out/table2/<config>/seed<N> (the sweep's default),
# its tables to /tmp/ladder_*; the committed tables are then made by the `--measure-only` sweeps
# of docs/results.md.
# Usage: RIEDEL=path/to/riedel bash scripts/ladder.sh   (from the repository root; hours)
set -euo pipefail
R=${RIEDEL:-riedel}
run() { echo "== $(date -u +%FT%TZ) $*"; nice -n 5 "$R" sweep "$@"; }
run sims/resolution/PSS_Tref_d5.toml sims/resolution/TT_20_d5.toml --seeds 1-4 --reports /tmp/ladder_d5
run sims/resolution/PSS_Tref_d7.toml sims/resolution/TT_20_d7.toml --seeds 1-4 --reports /tmp/ladder_d7
run sims/box_length/PSS_Tref_L24.toml sims/box_length/TT_20_L24.toml --seeds 1-4 --reports /tmp/ladder_L24
run sims/resolution/PSS_Tref_d14.toml sims/resolution/TT_20_d14.toml --seeds 3-4 --reports /tmp/ladder_d14
run sims/resolution/TT_20_d20.toml --seeds 3-4 --reports /tmp/ladder_d20
echo "== $(date -u +%FT%TZ) done"
