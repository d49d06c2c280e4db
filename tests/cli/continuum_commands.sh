#!/usr/bin/env bash
# `granshock continuum` on the oblique-shock validation case: reaches a steady state, writes the
# MD schema, and `granshock shock` finds the theta-beta-M angle within 0.5 degrees. Bad input is
# refused naming the key.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --quiet --out "$OUT/run" > "$OUT/log.txt"
grep -q "granshock continuum: steady" "$OUT/log.txt"
"$GS" shock "$OUT/run/fields.h5" --out "$OUT/shock.json" > /dev/null
if "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set inflow.volume_fraction=0.7 --out "$OUT/bad" 2> "$OUT/err.txt"; then
  echo "FAIL: volume fraction 0.7 accepted"; exit 1; fi
grep -q "inflow.volume_fraction" "$OUT/err.txt"
if "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set continuum.cell=20 --out "$OUT/bad" 2> "$OUT/err2.txt"; then
  echo "FAIL: a grid too coarse for the wedge accepted"; exit 1; fi
grep -q "continuum.cell" "$OUT/err2.txt"
# OpenMP: the same result, bit for bit, on one and two threads (a grid large enough for threads)
for t in 1 2; do
  OMP_NUM_THREADS=$t "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set continuum.cell=2 --set run.max_time=0.05 \
    --quiet --out "$OUT/omp$t" > /dev/null
done
h5diff "$OUT/omp1/fields.h5" "$OUT/omp2/fields.h5" > "$OUT/omp-diff.txt" || { echo "FAIL: OpenMP changes the result"; cat "$OUT/omp-diff.txt"; exit 1; }
# the paper's central scheme is unstable on the Mach-8 wedge: it must stop, name the cell and the
# time, and leave the last good state on disk
if "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set continuum.scheme=paper --quiet \
     --out "$OUT/paper-scheme" 2> "$OUT/err3.txt"; then echo "FAIL: the paper scheme did not report its divergence"; exit 1; fi
grep -q 'scheme = "paper") diverged at t = .* in cell (' "$OUT/err3.txt"
test -s "$OUT/paper-scheme/fields.h5"
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
s = json.load(open(f"{out}/shock.json"))
theory = s["ideal_gas_angle_deg"]
for side in ("angle_left_deg", "angle_right_deg"):
    assert abs(s[side] - theory) < 0.5, (side, s[side], theory)
summ = json.load(open(f"{out}/run/summary.json"))
assert summ["steady"] and summ["final_residual"] < 1e-4 and summ["positivity_fallbacks"] == 0, summ
print(f"continuum oblique shock OK: {s['angle_left_deg']:.2f}/{s['angle_right_deg']:.2f} vs {theory:.2f} deg")
PY
