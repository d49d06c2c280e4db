#!/usr/bin/env bash
# The continuum takes the MD state at its own inlet plane:
#  1. the inflow state the continuum imposes at y = inlet_height equals the MD state there, as
#     estimated independently here (numpy polyfit of the MD row means below the plane), to one
#     MD standard error;
#  2. its first interior row is closer to the MD's same row than the plane state is (the first
#     cell's discretisation error is smaller than the change of the flow across it), for volume
#     fraction and u_y (T is not asserted: the continuum's free stream heats viscously, docs/paper.md);
#  3. the profile inflow imposes the MD's column means (mean over columns = the uniform state);
#  4. gravity.from_summary takes the MD's true g, and says so;
#  5. an inlet plane that is not a row face of the MD fields is refused naming the key.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=2 --quiet --out "$OUT/md" > /dev/null
for p in false true; do
  "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set inflow.from_fields="$OUT/md/fields.h5" \
    --set gravity.from_summary="$OUT/md/summary.json" --set inflow.profile=$p --quiet --out "$OUT/c-$p" > "$OUT/log-$p.txt"
  grep -q "granshock continuum: steady" "$OUT/log-$p.txt"
done
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
import h5py, numpy as np
out = sys.argv[1]
md = h5py.File(f"{out}/md/fields.h5")
s = json.load(open(f"{out}/c-false/summary.json"))
inl = s["inflow"]
plane, rows = inl["plane_sigma"], inl["sample_rows"]
x, y = md["x"][:], md["y"][:]
cols = np.abs(x) <= 0.35 * 160
sel = (y < plane) & (y > plane - rows)
assert sel.sum() == rows, (sel.sum(), rows)
cnt = md["count"][:]
def plane_value(name, weight):
    vals, errs = [], []
    for j in np.nonzero(sel)[0]:
        v, e, c = md[name][j, cols], md[name + "_stderr"][j, cols], cnt[j, cols]
        w = c if weight == "mass" else np.ones_like(c)
        vals.append(np.sum(w * v) / np.sum(w)); errs.append(np.sqrt(np.sum((w * e) ** 2)) / np.sum(w))
    fit = np.polyfit(y[sel], vals, 1)
    return np.polyval(fit, plane), max(errs)  # the row error bounds the plane's (lever arm ~1)
checks = [("volume_fraction", "area", inl["volume_fraction"], 1.0),
          ("uy", "mass", inl["speed_ms"], -1.0), ("T", "mass", inl["temperature_m2s2"], 1.0)]
for name, w, got, sign in checks:
    want, se = plane_value(name, w)
    assert abs(sign * got - want) <= se, (name, got, want, se)
    print(f"plane {name}: continuum inflow {sign * got:.6g}, MD {want:.6g} +- {se:.2g}")
# 2. the first interior row against the MD's same row (MD bins averaged over the 4 sigma cell)
c = h5py.File(f"{out}/c-false/fields.h5")
yc, xc = c["y"][:], c["x"][:]
h = yc[1] - yc[0]
row = (y > yc[-1] - h / 2) & (y < yc[-1] + h / 2)
for name, w, got, sign in checks[:2]:
    v, cc = md[name][row][:, cols], cnt[row][:, cols]
    md_row = np.sum(cc * v) / np.sum(cc) if w == "mass" else v.mean()
    c_row = np.nanmean(c[name][-1, np.abs(xc) <= 56])
    change = abs(sign * got - md_row)
    assert abs(c_row - md_row) < change, (name, c_row, md_row, sign * got)
    print(f"first row {name}: continuum {c_row:.6g}, MD {md_row:.6g} (plane {sign * got:.6g})")
# 3. the profile: per-column inflow; the mean over the middle columns is the uniform state
sp = json.load(open(f"{out}/c-true/summary.json"))["inflow"]
assert sp["profile"] is True
prof = np.genfromtxt(f"{out}/c-true/inflow_profile.csv", delimiter=",", names=True)
worst = 0.0
for k in range(len(prof)):  # each 4 sigma column: the mean of its 4 MD columns at the plane
    inside = (x > prof["x_sigma"][k] - 2) & (x < prof["x_sigma"][k] + 2)
    vals, errs = [], []
    for j in np.nonzero(sel)[0]:
        vals.append(md["volume_fraction"][j, inside].mean())
        errs.append(np.sqrt(np.sum(md["volume_fraction_stderr"][j, inside] ** 2)) / inside.sum())
    want = np.polyval(np.polyfit(y[sel], vals, 1), plane)
    worst = max(worst, abs(prof["volume_fraction"][k] - want) / max(errs))
assert worst <= 1.0, worst
assert np.std(prof["volume_fraction"]) > 0  # a profile, not one state
print(f"profile: {len(prof)} columns, volume fraction within {worst:.2g} MD standard errors of the MD columns")
# 4. gravity: the true g
g = s["gravity"]
assert abs(g["value_ms2"] - 9.8) < 1e-12 and g["source"].startswith("gravity_ms2 of"), g
print("continuum inlet OK")
PY
# 5. a plane that is not a row face of the MD fields grid (bins of 1 sigma; 41.5 is mid-bin)
if "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=0.5 --set cell.inlet_height=41.5 \
    --set inflow.from_fields="$OUT/md/fields.h5" --out "$OUT/bad" 2> "$OUT/err.txt"; then
  echo "FAIL: an inlet plane inside an MD bin accepted"; exit 1; fi
grep -q "inflow.from_fields" "$OUT/err.txt"
grep -q "not a row face" "$OUT/err.txt"
echo "continuum inlet checks OK"
