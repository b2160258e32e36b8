#!/usr/bin/env bash
# The realization ensemble and the resolution study of issue 10 (README, "What the DEM says
# about Equation 8"), in the order that gives the most science per hour on a small machine:
# every stage skips the runs already done, so the script resumes where it was stopped.
# Usage: scripts/ensemble.sh [RIEDEL_BINARY]   (default: target/release/riedel)
set -euo pipefail
cd "$(dirname "$0")/.."
R=${1:-target/release/riedel}
OUT=sims/out/table2
sweep() { "$R" sweep "$@" --out "$OUT" --reports "${REPORTS:-/tmp/riedel-ensemble-reports}"; }
# 1. the three configurations with the fewest realizations so far, four packings each
sweep sims/table2/TP_30.toml sims/table2/TT_10.toml sims/table2/TT_30.toml --seeds 1-4
# 2. every Table 2 configuration on four packings
sweep sims/table2/*.toml --seeds 1-4
# 3. the resolution study at 14 diameters across T, two packings
sweep sims/resolution/PSS_Tref_d14.toml sims/resolution/TT_20_d14.toml --seeds 1-2
# 4. 20 diameters across T (3.9e5 spheres each), two packings
sweep sims/resolution/PSS_Tref_d20.toml sims/resolution/TT_20_d20.toml --seeds 1-2
# Then the tables, figures and dataset rows (seconds):
#   riedel sweep sims/table2/*.toml --seeds 1-4 --measure-only --add-to-dataset
#   riedel sweep sims/table2/PSS_Tref.toml sims/table2/TT_20.toml sims/resolution/*.toml --seeds 1-4 \
#       --measure-only --out sims/out/table2 --reports reports/dem_resolution
