#!/usr/bin/env bash
# The uniform-stream study end to end on two plate frictions (mu = 0 and 0.15, 1 s MD window):
# both continuum runs are steady; the MD at mu = 0 falls freely (the fitted acceleration within
# 2 % of g = 9.8 m/s^2: frictionless plates and pair collisions conserve the stream's momentum,
# and 1 s of averaging fixes the fitted slope to well under 1 %); plate friction slows the fall in
# both methods; the CSV, JSON and figure are written; a bad --mu is refused naming the option.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
/usr/bin/python3 "$SRC/python/granshock/uniform_stream.py" --granshock "$GS" --configs "$SRC/configs" \
  --out "$OUT/us" --mu 0,0.15 --window 1 > "$OUT/log.txt"
for f in uniform_stream.csv uniform_stream.json uniform_stream.png; do test -s "$OUT/us/$f"; done
/usr/bin/python3 - "$OUT/us" <<'PY'
import json, sys
rows = json.load(open(f"{sys.argv[1]}/uniform_stream.json"))["points"]
assert [r["mu"] for r in rows] == [0.0, 0.15], rows
free, rough = rows
for r in rows:
    assert r["continuum_state"] == "steady", r
assert abs(free["accel_md_ms2"] / 9.8 - 1) < 0.02, free
assert rough["accel_md_ms2"] < free["accel_md_ms2"] - 0.3, (free, rough)
assert rough["accel_continuum_ms2"] < free["accel_continuum_ms2"] - 0.3, (free, rough)
print("uniform stream:", [(r["mu"], round(r["accel_md_ms2"], 3), round(r["accel_continuum_ms2"], 3)) for r in rows])
PY
if /usr/bin/python3 "$SRC/python/granshock/uniform_stream.py" --granshock "$GS" --out "$OUT/bad" --mu two 2> "$OUT/err.txt"; then
  echo "FAIL: --mu two accepted"; exit 1; fi
grep -q -- "--mu" "$OUT/err.txt"
echo "uniform stream OK"
