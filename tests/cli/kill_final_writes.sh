#!/usr/bin/env bash
# Issue 37: kills during the final writes. A reference run logs the names of the outputs it commits,
# in order (GRANSHOCK_COMMIT_LOG); its final writes are every commit after its last periodic
# checkpoint up to, not including, the finish marker (summary.json, or a sweep's sweep.json), the
# final checkpoint among them. The same run
# is then killed right after each of those commits (GRANSHOCK_KILL_AFTER=NAME#K, SIGKILL from inside
# the process: the kill is proven by exit status 137 and by the missing finish marker) and resumed;
# every output must equal the reference's (every dataset of fields.h5 and snapshot.h5, thermo.csv,
# the physics entries of summary.json; a sweep's points and sweep.csv), with no temporary file left.
# For md on the wedge and in a box, the DSMC, the implicit continuum and a sweep.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
SAME=(/usr/bin/python3 "$SRC/tests/cli/same_run.py")
same_sweep() {  # REF RUN: every point the same run, sweep.csv the same but for wall-clock columns
  for p in "$1"/point-*; do "${SAME[@]}" "$p" "$2/$(basename "$p")" "in sweep point $(basename "$p")"; done
  /usr/bin/python3 - "$1/sweep.csv" "$2/sweep.csv" <<'PY'
import sys, pandas as pd
a, b = (pd.read_csv(p) for p in sys.argv[1:])
cols = [c for c in a.columns if not any(s in c for s in ("second", "wall", "per_s"))]
assert list(a.columns) == list(b.columns) and a[cols].equals(b[cols]), "sweep.csv differs"
PY
}
final_kills() {  # NAME MARKER "FRESH COMMAND" "RESUME COMMAND" COMPARE
  local name=$1 marker=$2 fresh=$3 resume=$4 compare=$5 ref="$OUT/$1-ref" n=0
  GRANSHOCK_COMMIT_LOG="$OUT/$name.log" $GS $fresh --out "$ref" > /dev/null
  [ "$(tail -n 1 "$OUT/$name.log")" = "$marker" ] || { echo "FAIL: $name: the last write is not $marker"; exit 1; }
  # from the commit after the last periodic checkpoint (the second-to-last checkpoint.h5) on:
  # the DSMC writes its fields before its final checkpoint, md after it
  local last; last=$(grep -n '^checkpoint.h5$' "$OUT/$name.log" | tail -n 2 | head -n 1 | cut -d: -f1)
  [ "$(grep -c '^checkpoint.h5$' "$OUT/$name.log")" -ge 2 ] || { echo "FAIL: $name wrote under 2 checkpoints"; exit 1; }
  last=$((last + 1))
  local total; total=$(wc -l < "$OUT/$name.log")
  for i in $(seq "$last" $((total - 1))); do
    local file k dir="$OUT/$name-$i" rc=0
    file=$(sed -n "${i}p" "$OUT/$name.log")
    k=$(head -n "$i" "$OUT/$name.log" | grep -cx -- "$file")
    { GRANSHOCK_KILL_AFTER="$file#$k" $GS $fresh --out "$dir" > /dev/null 2>&1; } 2> /dev/null || rc=$?
    [ "$rc" -eq 137 ] && [ ! -e "$dir/$marker" ] || {
      echo "FAIL: $name was not killed after $file#$k (exit $rc)"; exit 1; }
    # shellcheck disable=SC2086
    $GS ${resume//DIR/$dir} > /dev/null
    [ -e "$dir/$marker" ] || { echo "FAIL: $name: the resume after $file#$k wrote no $marker"; exit 1; }
    [ "$(find "$dir" -name '*.tmp.*' | wc -l)" -eq 0 ] || { echo "FAIL: $name: temporary files left"; exit 1; }
    $compare "$ref" "$dir" "after a kill after $file#$k"
    n=$((n + 1))
  done
  [ "$n" -ge 2 ] || { echo "FAIL: $name: only $n final writes"; exit 1; }
  echo "ok: $name: killed after each of its $n final writes, resumed to the same run"
}
final_kills box summary.json \
  "md $SRC/configs/box.toml --set particles.count=500 --set run.collisions_per_particle=20 --set run.equilibration_collisions_per_particle=5 --set run.checkpoint_interval=2 --quiet" \
  "md --resume DIR --quiet" "${SAME[*]}"
final_kills wedge summary.json \
  "md $SRC/configs/paper/wedge_no_wall_friction.toml --set sample.window=0.3 --set run.warmup_time=0.3 --set run.checkpoint_interval=0.2 --quiet" \
  "md --resume DIR --quiet" "${SAME[*]}"
final_kills dsmc summary.json \
  "dsmc $SRC/configs/paper/dsmc_no_wall_friction.toml --set sample.window=0.3 --set run.warmup_time=0.3 --set run.checkpoint_interval=0.2 --quiet" \
  "dsmc --resume DIR --quiet" "${SAME[*]}"
OMP_NUM_THREADS=1 final_kills continuum summary.json \
  "continuum $SRC/configs/paper/continuum.toml --set continuum.cell=4 --set run.checkpoint_every=10 --set continuum.grid_sequence=false --quiet" \
  "continuum --resume DIR --quiet" "${SAME[*]}"
final_kills sweep sweep.json \
  "sweep $SRC/configs/box.toml --param particles.count=108,256 --set run.collisions_per_particle=20 --set run.checkpoint_interval=2 --quiet" \
  "sweep $SRC/configs/box.toml --param particles.count=108,256 --set run.collisions_per_particle=20 --set run.checkpoint_interval=2 --quiet --resume --out DIR" \
  same_sweep
echo "kill final writes OK"
