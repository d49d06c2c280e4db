#!/usr/bin/env bash
# Runs that used to never end now end: each command runs under a
# timeout, so a hang fails the test (timeout's exit 124 is not the expected code), and each
# stopped run is checked for the one-line error that names the cause.
set -uo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
fail=0
n=0
# expect CODE PATTERN -- ARGS: run granshock md ARGS (60 s at most), check the exit code and stderr
expect() {
  local code=$1 pattern=$2; shift 3
  local rc=0
  n=$((n + 1))
  timeout 60 "$GS" md "$@" --out "$OUT/run$n" --quiet > "$OUT/stdout.txt" 2> "$OUT/stderr.txt" || rc=$?
  if [ "$rc" -ne "$code" ]; then
    echo "FAIL: md $* exited $rc (expected $code)"; cat "$OUT/stderr.txt"; fail=1
  elif [ -n "$pattern" ] && ! grep -q -- "$pattern" "$OUT/stderr.txt"; then
    echo "FAIL: md $*: stderr lacks '$pattern':"; cat "$OUT/stderr.txt"; fail=1
  else
    echo "ok: md $* -> $rc"
  fi
}
C="$SRC/configs"
# H2: perfectly inelastic grains (e = 0) used to livelock in the grazing branch; now it runs
expect 0 "" -- "$C/box.toml" --set collision.restitution=0 --set particles.count=2000 --set run.collisions_per_particle=100
grep -q '"collisions_total": 100000,' "$OUT/run1/summary.json" || { echo "FAIL: e = 0 run did not do its 100000 collisions"; fail=1; }
# H3: inelastic collapse (Haff gas at e = 0.1; a ball coming to rest on a floor without the TC
# model) stops with the stall watchdog's message instead of freezing simulated time
expect 4 "simulated time stopped advancing" -- "$C/haff.toml" --set collision.restitution=0.1
expect 4 "resting contact" -- "$C/bounce.toml" --set collision.tc_time=0
# M12: a wall with restitution 0 under gravity, TC model on: the ball comes to rest on the floor
sed 's/^restitution = 0.9/restitution = 0.0/' "$C/bounce.toml" > "$OUT/bounce_e0.toml"
expect 4 "came to rest on 'floor'" -- "$OUT/bounce_e0.toml"
# M8: a position 1e17 sigma along a periodic axis is wrapped at once (it hung in r -= L)
expect 0 "" -- "$C/bounce.toml" --set 'initial.positions=[[1e17,2,1.5]]' --set run.end_time=1
# M9: no collision can ever happen, or intervals that make the run endless, are refused up front
expect 2 "initial.temperature" -- "$C/box.toml" --set initial.temperature=0
expect 2 "run.thermo_interval" -- "$C/box.toml" --set run.thermo_interval=1e-300
expect 2 "run.checkpoint_interval" -- "$C/box.toml" --set run.end_time=10 --set run.checkpoint_interval=1e-9
expect 2 "run.checkpoint_interval" -- "$C/box.toml" --set run.checkpoint_interval=1e-9
expect 2 "sample.interval" -- "$C/paper/wedge.toml" --set sample.interval=1e-9
expect 2 "run.checkpoint_interval" -- "$C/paper/wedge.toml" --set run.checkpoint_interval=1e-9
# M10: what cannot fit in memory is refused before it is allocated (the wedge case under a 4 GB
# address-space limit, so that a regression fails here instead of exhausting the machine)
expect 2 "particles.count = 100000000 needs about" -- "$C/box.toml" --set particles.count=100000000
( ulimit -v 4000000; expect 2 "needs about" -- "$C/paper/wedge.toml" --set sample.bin=0.05 ) || fail=1
expect 2 "more than 16 MB, not a config" -- /dev/zero
# M11: a given start must be a hard-sphere state
expect 2 "initial particles overlap" -- "$C/bounce.toml" --set 'initial.positions=[[2,2,1.5],[2.5,2,1.5]]' \
  --set 'initial.velocities=[[0,0,0],[0,0,0]]'
# a snapshot made by hand (no digest, no checksum, as h5py writes it) with a NaN velocity is
# refused naming the dataset and the particle (found by the HDF5 reader fuzz target's recipes)
/usr/bin/python3 - "$OUT/hand_snapshot.h5" << 'PY'
import h5py, numpy as np, sys
with h5py.File(sys.argv[1], "w") as f:
    f.attrs["format"] = "granshock-snapshot-1"
    f.attrs["time"] = 0.0
    f["particles/position"] = np.array([[2.0, 2.0, 1.5], [4.0, 2.0, 1.5]])
    f["particles/velocity"] = np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]])
    f["particles/angular_velocity"] = np.zeros((2, 3))
    f["particles/id"] = np.arange(2, dtype=np.int64)
PY
expect 2 "dataset 'particles/velocity', particle 1: expected finite values, found nan" -- "$C/bounce.toml" \
  --set 'initial.lattice="snapshot"' --set "initial.snapshot=\"$OUT/hand_snapshot.h5\""
exit $fail
