#!/usr/bin/env bash
# The analysis commands and the wedge figure on a tiny wedge run: each writes what it promises,
# compare of a file with itself is zero, and the figure is a non-empty PNG of the expected size.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --quiet --set sample.window=0.5 \
     --set run.warmup_time=0.5 --out "$OUT/run" > /dev/null
F="$OUT/run/fields.h5"
"$GS" profile "$F" --from -60,-40 --to 60,-40 --points 121 --output "$OUT/profile.csv" > /dev/null
test "$(grep -vc '^#' "$OUT/profile.csv")" -eq 122
"$GS" profile "$F" --cut fan --points 50 --output "$OUT/fan.csv" > /dev/null
printf '[cuts]\nmine = [[-50.0, -30.0, 0.0], [50.0, -60.0, 0.0]]\n' > "$OUT/cuts.toml"
"$GS" profile "$F" --cut mine --config "$OUT/cuts.toml" --points 30 --output "$OUT/mine.csv" > /dev/null
test "$(grep -vc '^#' "$OUT/mine.csv")" -eq 31
# hostile arguments: NaN points and steps are refused with exit 2 naming the
# option (they used to reach the grid as a bin index: a crash); a summary that is not JSON is
# named, not an internal error
expect2() { local rc=0; "$@" > /dev/null 2> "$OUT/err.txt" || rc=$?; [ "$rc" -eq 2 ] || { echo "FAIL: exit $rc: $*"; exit 1; }; }
expect2 "$GS" profile "$F" --from nan,0 --to 1,1 --output "$OUT/p.csv"; grep -q -- "--from" "$OUT/err.txt"
expect2 "$GS" profile "$F" --from 1,2xyz --to 1,1 --output "$OUT/p.csv"; grep -q -- "--from" "$OUT/err.txt"
expect2 "$GS" streamlines "$F" --step nan --output "$OUT/s.csv"; grep -q -- "--step" "$OUT/err.txt"
# M5: merged windows add up; a file merged with itself is refused (its spread would be 0)
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --quiet --set sample.window=0.2 --set run.warmup_time=0.5 \
     --set run.seed=2 --out "$OUT/run2" > /dev/null
"$GS" fields --merge "$OUT/run" "$OUT/run2" --out "$OUT/merged" > /dev/null
/usr/bin/python3 -c "
import h5py, sys
w = [h5py.File(p).attrs['averaging_window_s'] for p in sys.argv[1:]]
assert abs(w[2] - (w[0] + w[1])) < 1e-12 * w[2], w
" "$OUT/run/fields.h5" "$OUT/run2/fields.h5" "$OUT/merged/fields.h5"
expect2 "$GS" fields --merge "$OUT/run" "$OUT/run" --out "$OUT/merged2"; grep -q "holds exactly the samples of" "$OUT/err.txt"
# L4: out-of-range arguments that gave all-NaN output with exit 0
expect2 "$GS" shock "$F" --rows 1e9 --output "$OUT/sh.json"; grep -q -- "--rows (rows): expected a row below" "$OUT/err.txt"
expect2 "$GS" profile "$F" --from 1000,1000 --to 2000,2000 --output "$OUT/p.csv"; grep -q "lies outside the fields grid" "$OUT/err.txt"
expect2 "$GS" streamlines "$F" --count -1 --output "$OUT/s.csv"; grep -q -- "--count" "$OUT/err.txt"
expect2 "$GS" shock "$F" --wedge 100,15,0abc --output "$OUT/sh.json"; grep -q -- "--wedge: expected" "$OUT/err.txt"
echo "not json" > "$OUT/bad.json"
expect2 "$GS" continuum "$SRC/configs/paper/continuum.toml" --set gravity.from_summary="$OUT/bad.json" --out "$OUT/bg"
grep -q "gravity.from_summary: '$OUT/bad.json' is not a JSON summary" "$OUT/err.txt"
if "$GS" profile "$F" --cut nosuch --output "$OUT/x.csv" 2> "$OUT/err2.txt"; then echo "FAIL: unknown cut accepted"; exit 1; fi
grep -q "no such cut" "$OUT/err2.txt"
"$GS" compare "$F" "$F" --region bulk --output "$OUT/compare.json" > /dev/null
"$GS" compare "$F" "$F" --region window --output "$OUT/compare-window.json" > /dev/null
"$GS" shock "$F" --output "$OUT/shock.json" > /dev/null
"$GS" shock "$F" --out "$OUT/shock-old-spelling.json" > /dev/null   # the older spelling still works
diff <(grep -v '"fields"' "$OUT/shock.json") <(grep -v '"fields"' "$OUT/shock-old-spelling.json")
"$GS" streamlines "$F" --count 8 --output "$OUT/streamlines.csv" > /dev/null
if "$GS" profile "$F" --from 1 --to 2,3 --output "$OUT/bad.csv" 2> "$OUT/err.txt"; then echo "FAIL: bad --from accepted"; exit 1; fi
grep -q "expected X,Y" "$OUT/err.txt"
/usr/bin/python3 "$SRC/python/granshock/plot_wedge.py" "$OUT/run" "$OUT/wedge.png" > /dev/null
"$GS" figures "$OUT/run" "$OUT/run" --out "$OUT/figs" > /dev/null
/usr/bin/python3 - "$OUT" <<'PY'
import json, struct, sys
out = sys.argv[1]
c = json.load(open(f"{out}/compare.json"))
assert all(v["rms_relative"] == 0 and v["max_relative"] == 0 and v["bins"] > 0 for v in c["fields"].values()), c
cw = json.load(open(f"{out}/compare-window.json"))
# the window is a strict part of the bulk: fewer bins, none of them empty
assert cw["region"] == "window", cw
for k, v in cw["fields"].items():
    assert 0 < v["bins"] < c["fields"][k]["bins"], (k, v["bins"], c["fields"][k]["bins"])
s = json.load(open(f"{out}/shock.json"))
for k in ["angle_left_deg", "angle_right_deg", "standoff_sigma", "mach_upstream", "density_ratio",
          "temperature_ratio", "speed_ratio", "fan_found"]:
    assert k in s, k
assert 10 < s["angle_left_deg"] < 40 and 10 < s["angle_right_deg"] < 40, s
png = open(f"{out}/wedge.png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000, len(png)
w, h = struct.unpack(">II", png[16:24])
assert (w, h) == (1440, 468), (w, h)
for name, size in [("fig1_snapshot", (1200, 810)), ("fig2_ux", (1410, 660)), ("fig3_fan", (1200, 540)),
                   ("fig4_profiles", (2550, 570)), ("maps", (1680, 552))]:
    png = open(f"{out}/figs/{name}.png", "rb").read()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000, (name, len(png))
    wh = struct.unpack(">II", png[16:24])
    assert abs(wh[0] - size[0]) <= 60 and abs(wh[1] - size[1]) <= 60, (name, wh)
print("analysis commands and figure OK")
PY
