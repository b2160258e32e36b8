#!/usr/bin/env bash
# Print the outputs the README's "Five minutes with riedel" shows, from the binary, so the README
# can be checked against (or regenerated from) what this build prints. Run from the repository
# root: bash scripts/readme_tour.sh [path/to/riedel]
set -euo pipefail
R="${1:-riedel}"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
echo '$ riedel thickness --spacing-m 5330 --omega-deg 15:18'
"$R" thickness --spacing-m 5330 --omega-deg 15:18
echo '$ riedel invert'
"$R" -q invert --out "$T/reports" | sed -n '1,2p;10p'
echo '…'
