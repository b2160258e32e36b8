#!/usr/bin/env bash
# Issue 24: does riedel's bond interaction range γ_int do what Yade's JCFpm does with it?
# The reference prism (sims/packings/uniax_packing.csv, 2619 spheres), Table 1 material, in
# uniaxial tension and compression, at γ_int = 1.7, in both codes, at one time step (γ_int 1.3: docs/dem.md,
# "Validation against Yade"). Outputs: $OUT/{riedel,yade}_{tension,compression}_g1.7/.
# Usage: RIEDEL=target/release/riedel OUT=sims/out/gamma_int bash scripts/gamma_int_vs_yade.sh
set -euo pipefail
R=${RIEDEL:-riedel}
OUT=${OUT:-sims/out/gamma_int}
G=${GAMMA:-1.7}
# γ_int 1.7 has more bonds and a critical step 2.55e-7 s below the 0.5 rule's 3.14e-7 s: both codes
# run at dt = 0.35·min(r)/√(E/ρ)
F=${DT_FACTOR:-0.35}
mkdir -p "$OUT"
for L in tension compression; do
  cfg="$OUT/uniaxial_${L}_g$G.toml"
  sed "s/^interaction_range = .*/interaction_range = $G/; s/^dt_factor = .*/dt_factor = $F/; s#^file = .*#file = \"$PWD/sims/packings/uniax_packing.csv\"#" \
      "sims/uniaxial_$L.toml" > "$cfg"
  RAYON_NUM_THREADS=1 "$R" sim "$cfg" --out "$OUT/riedel_${L}_g$G"
  LOADING=$L GAMMA=$G DT_FACTOR=$F OUT="$PWD/$OUT/yade_${L}_g$G" yade -n -j1 -x sims/yade/uniaxial_jcfpm.py
done
