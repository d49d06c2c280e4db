#!/usr/bin/env bash
# The regime-map driver (granshock.run_regime_map, the library function the paper calls, in this
# Python process) end to end on two points (Mach 4 and 7, one volume
# fraction and e; short MD window, 4 sigma continuum): every point has an MD run, a steady
# continuum run and measured window differences; Mach 7 at injection is Mach 7 in the MD summary;
# the figure exists; the same map with two points at a time (--jobs 2) gives the same regime.csv;
# bad arguments are refused with exit status != 0 naming the option.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
/usr/bin/python3 "$SRC/python/granshock/regime_map.py" --configs "$SRC/configs" --out "$OUT/map" \
  --mach 4,7 --nu 0.018 --e 0.97 --window 0.5 --cell 4 > "$OUT/log.txt"
test -s "$OUT/map/regime_map.png"
/usr/bin/python3 - "$OUT/map" <<'PY'
import json, sys
rows = json.load(open(f"{sys.argv[1]}/regime.json"))["points"]
assert len(rows) == 2, rows
for r in rows:
    assert r["md_state"] == "done" and r["continuum_state"] == "steady", r
    for f in ("volume_fraction", "ux", "uy", "T"):
        assert isinstance(r[f"rms_{f}"], float) and r[f"rms_{f}"] > 0, (f, r)
md = json.load(open(f"{sys.argv[1]}/md/point-001/summary.json"))
assert abs(md["inflow"]["mach"] - 7.0) < 1e-9, md["inflow"]
print("regime points:", [(r["mach"], round(r["rms_T"], 3)) for r in rows])
PY
/usr/bin/python3 "$SRC/python/granshock/regime_map.py" --configs "$SRC/configs" --out "$OUT/map2" \
  --mach 4,7 --nu 0.018 --e 0.97 --window 0.5 --cell 4 --jobs 2 > "$OUT/log2.txt"
cmp "$OUT/map/regime.csv" "$OUT/map2/regime.csv" || { echo "FAIL: --jobs 2 changed regime.csv"; exit 1; }
if /usr/bin/python3 "$SRC/python/granshock/regime_map.py" --out "$OUT/bad0" --jobs 0 2> "$OUT/err0.txt"; then
  echo "FAIL: --jobs 0 accepted"; exit 1; fi
grep -q -- "--jobs" "$OUT/err0.txt"
if /usr/bin/python3 "$SRC/python/granshock/regime_map.py" --out "$OUT/bad" --mach two 2> "$OUT/err.txt"; then
  echo "FAIL: --mach two accepted"; exit 1; fi
grep -q -- "--mach" "$OUT/err.txt"
echo "regime map OK"
