#!/usr/bin/env bash
# Issue 37's edges: a one-column grid is refused before the run (it used to fail at the end,
# losing the run), for md and dsmc alike; two sweeps into one --out: the second is refused naming
# the first one's pid; a finished sweep is not overwritten without --resume or --force.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
for cmd in "md $SRC/configs/paper/wedge_no_wall_friction.toml" "dsmc $SRC/configs/paper/dsmc_no_wall_friction.toml"; do
  rc=0; start=$(date +%s)
  $GS $cmd --set sample.bin=100 --quiet --out "$OUT/bin" > /dev/null 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "sample.bin" "$OUT/err.txt" || { echo "FAIL: ${cmd%% *} with sample.bin=100 exited $rc"; cat "$OUT/err.txt"; exit 1; }
  [ $(( $(date +%s) - start )) -le 5 ] || { echo "FAIL: ${cmd%% *} refused the grid only after running"; exit 1; }
  rm -rf "$OUT/bin"
done
echo "ok: a one-column grid refused before the run"
SWEEP=(sweep "$SRC/configs/box.toml" --param particles.count=300,400 --set run.collisions_per_particle=5 --quiet)
LONG=(sweep "$SRC/configs/box.toml" --param run.seed=1,2,3,4,5,6,7,8 --set run.collisions_per_particle=1e6 --set run.end_time=1e5 --quiet)
"$GS" "${LONG[@]}" --out "$OUT/busy" > /dev/null 2>&1 &
PID=$!
for _ in $(seq 1 200); do [ -e "$OUT/busy/.granshock.lock" ] && break; sleep 0.05; done
kill -0 $PID 2> /dev/null || { echo "FAIL: the long sweep ended before the second one could try"; exit 1; }
rc=0; "$GS" "${SWEEP[@]}" --out "$OUT/busy" > /dev/null 2> "$OUT/err.txt" || rc=$?
kill -9 $PID 2> /dev/null || { echo "FAIL: the long sweep was not running"; exit 1; }
wait $PID 2> /dev/null || true
[ "$rc" -eq 2 ] && grep -q "another granshock run (pid $PID)" "$OUT/err.txt" || { echo "FAIL: a second sweep into a busy directory exited $rc"; cat "$OUT/err.txt"; exit 1; }
echo "ok: a sweep's directory in use is refused"
"$GS" "${SWEEP[@]}" --out "$OUT/done" > /dev/null
rc=0; "$GS" "${SWEEP[@]}" --out "$OUT/done" > /dev/null 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "holds a finished sweep" "$OUT/err.txt" || { echo "FAIL: a rerun over a finished sweep exited $rc"; cat "$OUT/err.txt"; exit 1; }
"$GS" "${SWEEP[@]}" --force --out "$OUT/done" > /dev/null
"$GS" "${SWEEP[@]}" --resume --out "$OUT/done" > /dev/null
echo "ok: a finished sweep refused, replaced with --force, continued with --resume"
echo "edges OK"
