#!/usr/bin/env bash
# Every CSV granshock writes opens in the readers users have, as it is: pandas.read_csv(path) and
# numpy.genfromtxt(path, delimiter=",", names=True) give the header's columns and every data row,
# and the JSON sidecar PATH.json names the same columns and carries the description and units
# (issue 35: each CSV began with a "# units:" line, so pd.read_csv returned a frame of garbage).
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=10 --quiet --out "$OUT/box" > /dev/null
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.3 --set run.warmup_time=0.3 --quiet --out "$OUT/wedge" > /dev/null
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set inflow.from_fields="$OUT/wedge/fields.h5" \
  --set inflow.profile=true --quiet --out "$OUT/cont" > /dev/null
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.model=ten_moment --set continuum.cell=4 \
  --set run.max_time=0.2 --quiet --out "$OUT/ten" > /dev/null
"$GS" sweep "$SRC/configs/box.toml" --param particles.count=300,400 --set run.collisions_per_particle=5 --quiet --out "$OUT/sweep" > /dev/null
"$GS" profile "$OUT/wedge/fields.h5" --from -60,-40 --to 60,-40 --output "$OUT/cut.csv" > /dev/null
"$GS" streamlines "$OUT/wedge/fields.h5" --count 4 --output "$OUT/streamlines.csv" > /dev/null
/usr/bin/python3 - "$OUT" << 'PY'
import glob, json, os, sys
import numpy as np
import pandas as pd
out = sys.argv[1]
want = {"thermo.csv", "profiles.csv", "wall_profiles.csv", "residuals.csv", "inflow_profile.csv",
        "sweep.csv", "cut.csv", "streamlines.csv"}
seen = set()
for path in sorted(glob.glob(f"{out}/**/*.csv", recursive=True)):
    name = os.path.basename(path)
    seen.add(name)
    raw = open(path).read().strip().split("\n")
    header, rows = raw[0].split(","), len(raw) - 1
    assert not raw[0].startswith("#"), f"{path}: starts with a comment"
    df = pd.read_csv(path)
    assert list(df.columns) == header, (path, list(df.columns), header)
    assert len(df) == rows and rows > 0, (path, len(df), rows)
    a = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(a.dtype.names) == len(header), (path, a.dtype.names)  # numpy sanitises "a.b" to "ab"
    assert a.size == rows, (path, a.size, rows)
    side = json.load(open(path + ".json"))
    assert side["table"] == name and side["columns"] == header, (path, side)
    assert isinstance(side["description"], list), path
print(f"{len(seen)} kinds of CSV read by pandas and numpy: {sorted(seen)}")
missing = want - seen
assert not missing, f"not written by this test's runs: {missing}"
PY
echo "csv readers OK"
