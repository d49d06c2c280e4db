#!/usr/bin/env bash
# granshock dsmc on the paper's frictionless-plate wedge against the MD of the same config (issue
# #15): the same fields.h5 schema; the inflow arrives at the rate the sampler promises; energy is
# booked to round-off; the free-stream acceleration agrees with the MD's; and over the paper's
# window MD and DSMC differ by at most twice the MD's noise floor per field (the issue's target:
# molecular chaos holds at the paper's conditions); bad [dsmc] values are refused naming the key;
# a run killed with -9 resumes to the uninterrupted run's fields bit for bit; a DSMC config runs
# as a `sweep` point.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=2 --quiet --out "$OUT/md" > /dev/null
"$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set sample.window=2 --set run.warmup_time=1.5 \
  --set dsmc.weight=0.5 --quiet --out "$OUT/dsmc" > "$OUT/log.txt"
grep -q "granshock dsmc: 2 s of flow averaged" "$OUT/log.txt"
"$GS" compare "$OUT/md/fields.h5" "$OUT/dsmc/fields.h5" --region window --output "$OUT/cmp.json" > /dev/null
"$GS" shock "$OUT/dsmc/fields.h5" --output "$OUT/shock.json" > /dev/null
for bad in "dsmc.weight=0" "dsmc.cell=0.1" "dsmc.dt=-1"; do
  rc=0; "$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set "$bad" --out "$OUT/bad" 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: dsmc --set $bad exited $rc"; exit 1; }
  grep -q "${bad%%=*}" "$OUT/err.txt" || { echo "FAIL: dsmc --set $bad:"; cat "$OUT/err.txt"; exit 1; }
done
rc=0; "$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set dsmc.position_shift=true \
  --set collision.restitution=0.3 --out "$OUT/bad" 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "dsmc.position_shift" "$OUT/err.txt" || { echo "FAIL: the position shift at e = 0.3 ran ($rc)"; exit 1; }
rc=0; "$GS" dsmc "$SRC/configs/paper/wedge_no_wall_friction.toml" --out "$OUT/bad" 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "\[dsmc\] table" "$OUT/err.txt" || { echo "FAIL: a config without [dsmc] ran ($rc)"; exit 1; }
# kill -9 mid-run and resume: the same fields bit for bit as an uninterrupted run; the kill must
# have happened (no summary.json, a checkpoint); a finished run resumes as a no-op; a resume with
# other physics is refused naming the key (a 2 s window: the whole run takes ~2.5 s, so the kill at
# 1.5 s lands mid-run; 1 s ran out in 1.5 s once the engine got faster)
# (one thread: the timing of the kill was set on one)
K=(--set sample.window=2 --set dsmc.weight=0.5 --set run.checkpoint_interval=0.1 --set output.trajectory_interval=0.05 --quiet)
OMP_NUM_THREADS=1 "$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" "${K[@]}" --out "$OUT/whole" > /dev/null
# the same run on two threads is the one-thread run bit for bit (a random stream per chunk of cells,
# sums in fixed chunks), and two runs on two threads are one run: fields, trajectory, counters. At weight
# 0.05 (about 15 000 simulated particles: the steps run threaded from 8 192)
T=(--set dsmc.weight=0.05 --set sample.window=0.1 --set run.warmup_time=0.4 --set output.trajectory_interval=0.1 --quiet)
for d in one:1 two-a:2 two-b:2; do
  OMP_NUM_THREADS=${d#*:} "$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" "${T[@]}" --out "$OUT/${d%:*}" > /dev/null
done
/usr/bin/python3 - "$OUT" <<'PY' || exit 1
import json, sys
one, two = (json.load(open(f"{sys.argv[1]}/{d}/summary.json"))["method"] for d in ("one", "two-a"))
# the comparison proves something only if the second run's steps did run on two threads
assert one["openmp_threads"] == 1 and one["steps_on_threads"] == 0, one
assert two["openmp_threads"] == 2 and two["steps_on_threads"] > 0, two
PY
/usr/bin/python3 "$SRC/tests/cli/same_run.py" "$OUT/one" "$OUT/two-a" "on two threads against one"
/usr/bin/python3 "$SRC/tests/cli/same_run.py" "$OUT/two-a" "$OUT/two-b" "between two runs on two threads"
h5diff "$OUT/one/trajectory.h5" "$OUT/two-a/trajectory.h5" /particles /particles > "$OUT/diff.txt" || {
  echo "FAIL: the two-thread DSMC trajectory differs"; head "$OUT/diff.txt"; exit 1; }
rc=0; OMP_NUM_THREADS=1 timeout -s KILL 1.5 "$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" "${K[@]}" --out "$OUT/killed" \
  > /dev/null 2>&1 || rc=$?
[ "$rc" -eq 137 ] && [ ! -e "$OUT/killed/summary.json" ] && [ -e "$OUT/killed/checkpoint.h5" ] || {
  echo "FAIL: the DSMC run was not killed mid-run (rc $rc; the test proves nothing)"; exit 1; }
rc=0; "$GS" dsmc --resume "$OUT/killed" --set collision.restitution=0.9 --quiet > /dev/null 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "collision.restitution" "$OUT/err.txt" || { echo "FAIL: a resume with other physics ran"; exit 1; }
t0=$(date +%s.%N)
OMP_NUM_THREADS=1 "$GS" dsmc --resume "$OUT/killed" --quiet > /dev/null
echo "$t0 $(date +%s.%N)" > "$OUT/resume_elapsed.txt"
h5diff "$OUT/whole/fields.h5" "$OUT/killed/fields.h5" > "$OUT/diff.txt" || { echo "FAIL: resumed fields differ"; head "$OUT/diff.txt"; exit 1; }
/usr/bin/python3 "$SRC/tests/cli/same_run.py" "$OUT/whole" "$OUT/killed" "after a kill -9 and resume"
# the trajectory (H5MD) of the killed and resumed run is the uninterrupted run's, frame for frame
h5diff "$OUT/whole/trajectory.h5" "$OUT/killed/trajectory.h5" /particles /particles > "$OUT/diff.txt" || {
  echo "FAIL: the resumed DSMC trajectory differs"; head "$OUT/diff.txt"; exit 1; }
before=$(md5sum < "$OUT/killed/fields.h5")
"$GS" dsmc --resume "$OUT/killed" > /dev/null 2> "$OUT/err.txt"
grep -q "complete; nothing to resume" "$OUT/err.txt" && [ "$(md5sum < "$OUT/killed/fields.h5")" = "$before" ] || {
  echo "FAIL: resuming a finished DSMC run changed it"; exit 1; }
# a DSMC config is a sweep point like any other: the point's fields equal a direct run's bit for bit
# a trajectory without checkpoints is listed among the outputs too
"$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set dsmc.weight=0.5 --set sample.window=0.2 \
  --set run.warmup_time=0.2 --set run.checkpoint_interval=0 --set output.trajectory_interval=0.1 --quiet \
  --out "$OUT/traj-only" > /dev/null
grep -q '"trajectory.h5"' "$OUT/traj-only/summary.json" && test -s "$OUT/traj-only/trajectory.h5" || {
  echo "FAIL: a DSMC trajectory without checkpoints is missing from the outputs"; exit 1; }
"$GS" sweep "$SRC/configs/paper/dsmc_no_wall_friction.toml" --param dsmc.weight=0.5 --set sample.window=0.3 \
  --quiet --out "$OUT/sweep" > /dev/null
"$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set dsmc.weight=0.5 --set sample.window=0.3 \
  --quiet --out "$OUT/direct" > /dev/null
h5diff "$OUT/direct/fields.h5" "$OUT/sweep/point-000/fields.h5" > "$OUT/diff.txt" || {
  echo "FAIL: the DSMC sweep point differs from the direct run"; head "$OUT/diff.txt"; exit 1; }
grep -q '^0,done,' "$OUT/sweep/sweep.csv" || { echo "FAIL: the DSMC sweep point did not finish"; cat "$OUT/sweep/sweep.csv"; exit 1; }
PYTHONPATH="$SRC/tests/cli" /usr/bin/python3 - "$OUT" <<'PY'
import json, math, sys
import h5py
import numpy as np
from h5md_check import check_h5md
out = sys.argv[1]
s = json.load(open(f"{out}/dsmc/summary.json"))
m = json.load(open(f"{out}/md/summary.json"))
# the DSMC's trajectory: H5MD 1.1's structure; a frame at the first step at or after each
# t = k x 0.05 s (steps of the config's dsmc.dt), its particles inside the box, ids unique
import tomllib
ws = json.load(open(f"{out}/whole/summary.json"))
dt = tomllib.load(open(f"{out}/whole/config.effective.toml", "rb"))["dsmc"]["dt"]
t = check_h5md(f"{out}/whole/trajectory.h5")
tau = ws["units"]["time_unit_s"]
st, tm = t["particles/all/position/step"][()], t["particles/all/position/time"][()]
assert "trajectory.h5" in ws["outputs"] and len(st) >= int(ws["time_final_s"] / 0.05), (len(st), ws["time_final_s"])
assert np.all((tm * tau >= st * 0.05 - 1e-9) & (tm * tau < st * 0.05 + dt + 1e-9)), (st[:5], tm[:5] * tau, dt)
edges, lo = np.diagonal(t["particles/all/box/edges/value"][0]), t["particles/all/box"].attrs["granshock_origin"]
ids, pos = t["particles/all/id/value"][-1], t["particles/all/position/value"][-1]
live = ids >= 0
assert live.sum() > 100 and len(np.unique(ids[live])) == live.sum()
assert np.all(pos[live] >= lo - 1e-9) and np.all(pos[live] <= lo + edges + 1e-9)
with h5py.File(f"{out}/dsmc/fields.h5", "r") as f:
    assert f.attrs["format"] in (b"granshock-fields-1", "granshock-fields-1")
    assert f.attrs["method"] in (b"dsmc", "dsmc") and f.attrs["dsmc_weight"] == 0.5
    assert "solid" in f and f["ux"].attrs["units"] in (b"m/s", "m/s")
# the inflow: Poisson arrivals at the expected rate (3 standard deviations of the count over the window)
n_exp = s["inflow_rate_expected"] * s["averaging_window_s"]
n_got = s["inflow_rate"] * s["averaging_window_s"]
assert abs(n_got - n_exp) < 3 * math.sqrt(n_exp / 0.5) * 0.5, (n_got, n_exp)
# the cell holds what comes in: outflow balances inflow (same bound)
assert abs(s["outflow_rate"] - s["inflow_rate"]) * s["averaging_window_s"] < 4 * math.sqrt(n_exp), s
assert abs(s["energy_balance_error"]) < 1e-12, s["energy_balance_error"]
# the free stream accelerates as in the MD (the plates are smooth: gravity and a little pressure);
# each fit's noise is ~0.1 %, 1 % allows for the different windows
assert abs(s["free_stream_acceleration_ms2"] / m["free_stream_acceleration_ms2"] - 1) < 0.01, \
    (s["free_stream_acceleration_ms2"], m["free_stream_acceleration_ms2"])
# the thin cell's collision rate: the DSMC's restricted geometry against the MD's own (measured 1.006 at
# weight 0.5, 2 sigma cells, since the first g_max estimate is generous; 0.987 before)
rate_md = m["collisions_in_window"] / m["averaging_window_s"]
ratio = s["grain_collision_rate"] / rate_md
assert 0.95 < ratio < 1.2, ratio
c = json.load(open(f"{out}/cmp.json"))["fields"]
for k in ("volume_fraction", "ux", "uy", "T"):
    assert c[k]["rms_relative"] < 2 * c[k]["noise_floor"], (k, c[k]["rms_relative"], c[k]["noise_floor"])
    print(f"  MD vs DSMC {k}: rms {c[k]['rms_relative']:.4f}, MD noise floor {c[k]['noise_floor']:.4f}")
w, k = json.load(open(f"{out}/whole/summary.json")), json.load(open(f"{out}/killed/summary.json"))
assert k["resumed"] and w["collisions_total"] == k["collisions_total"], (w["collisions_total"], k["collisions_total"])
# the diagnostic counters cover the whole run (position_shifts_skipped restarted at 0: 25 for 882),
# and so does the wall time (it covered the resumed process only: 0.68 s for 1.70 s)
for key, v in w["method"].items():
    if isinstance(v, (int, float)) and "threads" not in key:
        assert k["method"][key] == v, (key, v, k["method"][key])
# measured against the resumed process's own elapsed time, not against another run's (a ratio of
# two runs' wall times failed under ctest -j2 load): the killed process ran 1.5 s, checkpointing
# about every 0.1 s, so at least 0.5 s of it must be in the total beyond the resumed process
a, b = (float(x) for x in open(f"{sys.argv[1]}/resume_elapsed.txt").read().split())
assert k["wall_seconds"] > (b - a) + 0.5, (k["wall_seconds"], b - a)
print(f"dsmc OK: collision rate {ratio:.3f} x the MD's, acceleration {s['free_stream_acceleration_ms2']:.3f} vs "
      f"{m['free_stream_acceleration_ms2']:.3f} m/s^2")
PY
