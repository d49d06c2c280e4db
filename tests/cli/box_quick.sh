#!/usr/bin/env bash
# `granshock md configs/box.toml`, 500 elastic hard spheres at packing fraction 0.2, 20 collisions
# per particle: the run reports what it was asked (500 particles, 5000 collisions) and its physics
# holds: energy conserved to round-off (elastic collisions, no walls), no overlap, and the virial
# compressibility factor within 4 of its block standard errors of Carnahan-Starling,
# Z = (1 + phi + phi^2 - phi^3) / (1 - phi)^3 = 2.40625 (docs/validation-cases.md A1; at N = 500
# the finite-size shift of Z is far below the 0.02 standard error of this short run).
set -euo pipefail
GS=$1; CFG=$2; OUT=$3
mkdir -p "$(dirname "$OUT")"
"$GS" md "$CFG" --quiet --set particles.count=500 --set run.collisions_per_particle=20 \
  --set run.equilibration_collisions_per_particle=5 --force --out "$OUT" > "$OUT.log"
grep -q "500 particles, 5000 collisions" "$OUT.log" || { echo "FAIL: unexpected summary line:"; cat "$OUT.log"; exit 1; }
/usr/bin/python3 - "$OUT/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
phi = s["packing_fraction"]
assert phi == 0.2 and s["particles"] == 500 and s["collisions_total"] == 5000, s
z_cs = (1 + phi + phi**2 - phi**3) / (1 - phi)**3
z, se = s["compressibility_factor"], s["compressibility_factor_stderr"]
assert se > 0 and abs(z - z_cs) <= 4 * se, (z, se, z_cs)
e0, e1 = s["energy_initial"], s["energy_final"]
assert abs(e1 - e0) <= 1e-12 * e0, (e0, e1)  # 5000 elastic collisions: round-off only
assert s["max_overlap"] < 1e-9, s["max_overlap"]
print(f"box quick OK: Z = {z:.4f} +/- {se:.4f} (Carnahan-Starling {z_cs:.5f}), energy drift {abs(e1 - e0) / e0:.1e}")
PY
