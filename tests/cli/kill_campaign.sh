#!/usr/bin/env bash
# kill -9 campaign: a box run, a wedge run, a DSMC run and an implicit continuum run are each
# killed at 10 pseudo-random
# moments (a fixed seed, so the campaign is the same every time) and continued with --resume (or
# started again where no checkpoint existed yet); every kill is proven (the process was alive
# when SIGKILL was sent). The finished runs must equal the uninterrupted ones bit for bit (every
# dataset of snapshot.h5 and fields.h5, thermo.csv, the physics entries of summary.json) and no
# temporary file may be left.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3; KILLS=${4:-10}
rm -rf "$OUT"; mkdir -p "$OUT"
RANDOM=1983
campaign() {  # campaign NAME SECONDS [COMMAND] ARGS...: the reference, then the killed-and-resumed run
  local name=$1 span=$2 cmd=md; shift 2
  case $1 in md|dsmc|continuum) cmd=$1; shift ;; esac
  "$GS" $cmd "$@" --quiet --out "$OUT/$name-ref" > /dev/null
  local dir="$OUT/$name-run" kills=0 starts=0
  while [ ! -f "$dir/summary.json" ]; do
    if [ -f "$dir/checkpoint.h5" ]; then
      "$GS" $cmd --resume "$dir" --quiet > /dev/null 2> "$OUT/err.txt" &
    else
      "$GS" $cmd "$@" --quiet --out "$dir" > /dev/null 2> "$OUT/err.txt" &
    fi
    local pid=$!
    starts=$((starts + 1))
    if [ "$kills" -lt "$KILLS" ]; then
      # a delay in [0.05, span] s, from the seeded generator
      sleep "$(awk -v r=$RANDOM -v s="$span" 'BEGIN { printf "%.3f", 0.05 + s * r / 32767 }')"
      if kill -9 $pid 2> /dev/null; then kills=$((kills + 1)); fi
    fi
    local rc=0; wait $pid 2> /dev/null || rc=$?
    if [ "$rc" -ne 0 ] && [ "$rc" -ne 137 ]; then echo "FAIL: $name exited $rc"; cat "$OUT/err.txt"; exit 1; fi
    [ "$starts" -lt 200 ] || { echo "FAIL: $name did not finish in 200 starts"; exit 1; }
  done
  [ "$kills" -eq "$KILLS" ] || { echo "FAIL: only $kills of $KILLS kills of $name hit a running process"; exit 1; }
  local left; left=$(find "$dir" -name '*.tmp.*' | wc -l)
  [ "$left" -eq 0 ] || { echo "FAIL: $left temporary files left in $name"; exit 1; }
  /usr/bin/python3 "$SRC/tests/cli/same_run.py" "$OUT/$name-ref" "$dir" "after the kill campaign"
  echo "ok: $name identical after $kills kills ($starts starts)"
}
# the box run lasts ~5.5 s (2.2 s per 400 tau on this engine): long enough that all 10 kills
# (0.05-0.55 s after each start, about 3 s in all) land
campaign box 0.5 "$SRC/configs/box.toml" --set particles.count=2000 --set run.end_time=1000 \
  --set run.checkpoint_interval=5 --set run.collisions_per_particle=inf --set run.equilibration_collisions_per_particle=0
# a run started from a snapshot at t = 3.37 tau, off the thermo grid: a resume must keep the
# fresh run's grid of rows (origin + k dt), not one from t = 0
"$GS" md "$SRC/configs/box.toml" --set particles.count=2000 --set run.end_time=3.37 --quiet --out "$OUT/snap" > /dev/null
campaign box-from-snapshot 0.3 "$SRC/configs/box.toml" --set particles.count=2000 --set initial.lattice=\"snapshot\" \
  --set initial.snapshot=\"$OUT/snap/snapshot.h5\" --set run.end_time=600 --set run.checkpoint_interval=3 \
  --set run.collisions_per_particle=inf --set run.equilibration_collisions_per_particle=0
campaign wedge 0.5 "$SRC/configs/paper/wedge.toml" --set sample.window=4.0 --set run.warmup_time=0.5 \
  --set run.checkpoint_interval=0.25
# the DSMC (one thread: its timing is what the spans were set on) and the implicit continuum
export OMP_NUM_THREADS=1
campaign dsmc 0.4 dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set sample.window=3.0 \
  --set run.warmup_time=0.5 --set run.checkpoint_interval=0.1
campaign continuum 0.6 continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=2 \
  --set continuum.grid_sequence=false --set run.checkpoint_every=5
echo "kill campaign OK"
