#!/usr/bin/env bash
# `granshock continuum --set continuum.model=ten_moment` on the paper case (4 sigma cells, 0.6 s of
# flow): exit 0, the tensor's components in fields.h5 (T_xx, T_yy, T_zz, T_xy finite in the gas),
# and the free stream's collisionless cooling of T_yy: along the outer columns (|x| = 72 sigma)
# from 38 to 20 sigma above the tip T_yy u_y^2 stays within 5 % (the MD: +1 %; a drifting
# Gaussian in free fall keeps it; the Navier-Stokes continuum, with one temperature, cannot: its
# T_yy is its T) while T_yy itself falls by more than 30 %. Bad input is refused naming the key.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.model=ten_moment \
  --set continuum.cell=4 --set run.max_time=0.6 --quiet --out "$OUT/run" > "$OUT/log.txt"
grep -q "granshock continuum: ten-moment" "$OUT/log.txt" || { echo "FAIL: no ten-moment line"; cat "$OUT/log.txt"; exit 1; }
/usr/bin/python3 - "$OUT/run" << 'PY'
import h5py, json, numpy as np, sys
d = sys.argv[1]
f = h5py.File(f"{d}/fields.h5")
assert f.attrs["model"] in ("ten_moment", b"ten_moment"), f.attrs["model"]
gas = f["solid"][()] == 0
for n in ("T_xx", "T_yy", "T_zz", "T_xy"):
    v = f[n][()]
    assert np.all(np.isfinite(v[gas])), f"{n} not finite in the gas"
x, y, Tyy, uy = f["x"][()], f["y"][()], f["T_yy"][()], f["uy"][()]
cols = np.abs(np.abs(x) - 72) < 3
def at(yy):
    j = np.argmin(np.abs(y - yy))
    return np.mean(Tyy[j, cols]), np.mean(Tyy[j, cols] * uy[j, cols] ** 2)
(t0, i0), (t1, i1) = at(38), at(20)
print(f"T_yy {t0:.4g} -> {t1:.4g} m^2/s^2, T_yy u_y^2 {i0:.4g} -> {i1:.4g}")
assert t1 < 0.7 * t0, "T_yy did not cool along the free fall"
assert abs(i1 / i0 - 1) < 0.05, "T_yy u_y^2 not kept along the free stream"
s = json.load(open(f"{d}/summary.json"))
assert s["model"] == "ten_moment" and s["realizability_cuts"] >= 0
PY
if "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.model=twelve_moment \
    --out "$OUT/bad" 2> "$OUT/err.txt"; then echo "FAIL: an unknown model accepted"; exit 1; fi
grep -q "continuum.model" "$OUT/err.txt" || { echo "FAIL: the key not named"; cat "$OUT/err.txt"; exit 1; }
if "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.heat_flux=true \
    --out "$OUT/bad2" 2> "$OUT/err2.txt"; then echo "FAIL: heat_flux without ten_moment accepted"; exit 1; fi
grep -q "continuum.heat_flux" "$OUT/err2.txt" || { echo "FAIL: heat_flux not named"; cat "$OUT/err2.txt"; exit 1; }
echo "ten moment OK"
