#!/usr/bin/env bash
# H5MD trajectories: `[output] trajectory_interval` writes trajectory.h5 with
# the structure H5MD 1.1 requires (checked below against the specification's required groups,
# attributes, shapes and links); writing it does not change the run; a run resumed twice (the
# second time from an older checkpoint, so that the file holds frames beyond it, as after a kill)
# gives the uninterrupted run's trajectory bit for bit; the frames carry the run's energy; a wedge
# run's varying particle number uses the fill values; bad intervals and a missing file on resume
# are refused naming the key or the file.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
C="$SRC/configs/haff.toml"
common=(--set particles.count=500 --set run.checkpoint_interval=1 --set run.thermo_interval=0.5 --quiet)
"$GS" md "$C" "${common[@]}" --set run.end_time=10 --set output.trajectory_interval=0.5 --out "$OUT/a" > /dev/null
"$GS" md "$C" "${common[@]}" --set run.end_time=10 --out "$OUT/b" > /dev/null
"$GS" md "$C" "${common[@]}" --set run.end_time=2 --set output.trajectory_interval=0.5 --out "$OUT/c" > /dev/null
cp "$OUT/c/checkpoint.h5" "$OUT/checkpoint-t2.h5"
"$GS" md --resume "$OUT/c" --set run.end_time=4.2 --quiet > /dev/null
cp "$OUT/checkpoint-t2.h5" "$OUT/c/checkpoint.h5"   # back to t = 2: frames 2.5 .. 4 are now beyond it
"$GS" md --resume "$OUT/c" --set run.end_time=10 --quiet > /dev/null
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.1 --set run.warmup_time=0.3 \
  --set output.trajectory_interval=0.02 --quiet --out "$OUT/w" > /dev/null
refused() {  # refused PATTERN -- ARGS: granshock ARGS must exit 2 with PATTERN on stderr
  local pattern=$1; shift 2
  local rc=0
  "$GS" "$@" > /dev/null 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: $* exited $rc (expected 2)"; cat "$OUT/err.txt"; exit 1; }
  grep -q -- "$pattern" "$OUT/err.txt" || { echo "FAIL: $*: no '$pattern' in:"; cat "$OUT/err.txt"; exit 1; }
}
# the synthetic camera draws the run's own frames instead of running it again
"$GS" render "$OUT/w" --trajectory --frames 5 --quiet --out "$OUT/frames" > /dev/null
refused "holds 17 frames, 50 asked for" -- render "$OUT/w" --trajectory --frames 50 --out "$OUT/frames-bad"
refused "frames 0.02 s apart" -- render "$OUT/w" --trajectory --frames 5 --frame-interval 0.001 --out "$OUT/frames-bad2"
refused "output.trajectory_interval: at most 1e5 frames" -- md "$C" --set output.trajectory_interval=1e-6 --out "$OUT/bad1"
refused "output.trajectory_interval" -- md "$C" --set output.trajectory_interval=-1 --out "$OUT/bad2"
"$GS" md "$C" "${common[@]}" --set run.end_time=2 --set output.trajectory_interval=0.5 --out "$OUT/d" > /dev/null
rm "$OUT/d/trajectory.h5"
refused "trajectory.h5.*missing" -- md --resume "$OUT/d" --set run.end_time=4
PYTHONPATH="$SRC/tests/cli:$SRC/python" /usr/bin/python3 - "$OUT" <<'PY'
import json
import sys
import h5py
import numpy as np
out = sys.argv[1]

from h5md_check import check_h5md, text  # tests/cli/h5md_check.py

a = check_h5md(f"{out}/a/trajectory.h5", 21)
c = check_h5md(f"{out}/c/trajectory.h5", 21)
w = check_h5md(f"{out}/w/trajectory.h5")
# frames on the grid t = step x interval (tau), from t = 0
t, st = a["particles/all/position/time"][()], a["particles/all/position/step"][()]
assert np.array_equal(st, np.arange(21)) and np.allclose(t, 0.5 * st, rtol=0, atol=1e-12), (t, st)
# resumed twice, once from before frames already written: the same file contents bit for bit
for k in ("position", "velocity", "angular_velocity", "id", "image"):
    np.testing.assert_array_equal(a[f"particles/all/{k}/value"][()], c[f"particles/all/{k}/value"][()])
# H5MD's image: the periodic box's positions unwrap with it (r + image x edges). Between frames
# 0.5 tau apart no grain moves half a box (Haff cooling from T = 1: speeds of a few sigma/tau,
# the box 16 sigma): every unwrapped step is shorter than L/2, while the wrapped positions jump
# by about L where a grain crossed; and the grains did cross (images non-zero)
L = a["particles/all/box/edges/value"][0].diagonal()
img = a["particles/all/image/value"][()]
r = a["particles/all/position/value"][()]
ids = a["particles/all/id/value"][()]
assert (ids == ids[0]).all()  # a box keeps its grains, rows in id order
unwrapped = r + img * L
steps, raw = np.abs(np.diff(unwrapped, axis=0)), np.abs(np.diff(r, axis=0))
assert np.abs(img).max() >= 1 and (raw > 0.5 * L).any(), (np.abs(img).max(), raw.max())
assert (steps < 0.5 * L).all(), steps.max()
assert a["particles/all/image/value"].dtype.kind == "i"
# granshock.read_trajectory gives it, for the unwrapping
from granshock import io as gio
tr = gio.read_trajectory(f"{out}/a/trajectory.h5")
np.testing.assert_array_equal(tr["image"], img)
np.testing.assert_array_equal(t, c["particles/all/position/time"][()])
# writing the trajectory does not change the run: the snapshot without it is the same
sa, sb = h5py.File(f"{out}/a/snapshot.h5", "r"), h5py.File(f"{out}/b/snapshot.h5", "r")
for k in ("position", "velocity", "id"):
    np.testing.assert_array_equal(sa["particles"][k][()], sb["particles"][k][()])
# the last frame is the final state (rows in id order)
o = np.argsort(sa["particles/id"][()])
np.testing.assert_array_equal(a["particles/all/id/value"][-1], sa["particles/id"][()][o])
np.testing.assert_array_equal(a["particles/all/position/value"][-1], sa["particles/position"][()][o])
# the frames carry the run's energy: 1/2 m |v|^2 summed (smooth spheres, m = 1) equals the
# mechanical energy of thermo.csv at the same times, to round-off
from granshock import io
rows = io.read_thermo(f"{out}/a")
v = a["particles/all/velocity/value"][()]
ke = 0.5 * (v ** 2).sum(axis=(1, 2))
assert len(rows["time"]) == 21
for tt, e in zip(rows["time"], rows["energy_mechanical"]):
    k = int(round(tt / 0.5))
    assert abs(ke[k] - e) < 1e-10 * e, (tt, ke[k], e)
tr = io.read_trajectory(f"{out}/a/trajectory.h5")  # the Python reader gives the same arrays
np.testing.assert_array_equal(tr["velocity"], v)
assert tr["box"]["boundary"] == ["periodic"] * 3 and tr["parameters"]["sigma_m"] == 0.0012
# the wedge: particles come and go; empty rows hold the fill values, present ones are unique and inside the cell
ids = w["particles/all/id/value"][()]
p = w["particles/all/position/value"][()]
present = ids >= 0
assert present.sum(axis=1)[0] == 0 and present.sum(axis=1)[-1] > 500, present.sum(axis=1)
assert np.isnan(p[~present]).all() and np.isfinite(p[present]).all()
for k in range(ids.shape[0]):
    row = ids[k][present[k]]
    assert len(np.unique(row)) == len(row) and np.all(np.diff(row) > 0)  # unique, in id order
# a window too short for any bin to have 50 samples: the largest |u_x| is not measured, so null
# with the reason, not 0
ws = json.load(open(f"{out}/w/summary.json"))
assert ws["max_horizontal_velocity_ms"] is None and "max_horizontal_velocity_not_measured" in ws, ws["max_horizontal_velocity_ms"]
lo = w["particles/all/box"].attrs["granshock_origin"]
hi = lo + np.diagonal(w["particles/all/box/edges/value"][0])
assert np.all(p[present] >= lo - 1e-9) and np.all(p[present] <= hi + 1e-9)
# render --trajectory: each camera frame is a trajectory frame (the last 5), truth = the file's particles in view
import json, os
rs = json.load(open(f"{out}/frames/summary.json"))
assert rs["source"] == "trajectory" and rs["frames"] == 5 and abs(rs["frame_interval_s"] - 0.02) < 1e-12, rs
assert all(os.path.exists(f"{out}/frames/frame_{k:06d}.png") for k in range(5))
truth = h5py.File(f"{out}/frames/truth.h5", "r")
tid, tfr, tx = truth["id"][()], truth["frame"][()], truth["x"][()]
for k in range(5):
    row = ids.shape[0] - 5 + k
    sel = tfr == k
    assert sel.sum() > 0
    m = dict(zip(ids[row][present[row]], p[row][present[row]][:, 0]))
    assert all(m[i] == x for i, x in zip(tid[sel], tx[sel])), k
print(f"trajectory OK: 21 frames bit-identical after two resumes; energy from frames = thermo; wedge {ids.shape[0]} frames, "
      f"up to {present.sum(axis=1).max()} particles")
PY
