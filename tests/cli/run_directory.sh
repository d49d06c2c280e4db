#!/usr/bin/env bash
# The run-directory contract: a finished run is not overwritten without
# --force; two runs never write into one directory at once; a killed rerun does not leave the old
# summary.json beside the new config; temporary files of killed runs are removed by the next run.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
SHORT=(md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=10 --quiet)
LONG=(md "$SRC/configs/box.toml" --set run.collisions_per_particle=1e6 --set run.end_time=1e5 --quiet)
# 1. a finished run is refused, replaced with --force
"$GS" "${SHORT[@]}" --out "$OUT/a" > /dev/null
rc=0; "$GS" "${SHORT[@]}" --out "$OUT/a" > /dev/null 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "holds a finished run" "$OUT/err.txt" || { echo "FAIL: a rerun over a finished run exited $rc"; cat "$OUT/err.txt"; exit 1; }
"$GS" "${SHORT[@]}" --set run.seed=9 --force --out "$OUT/a" > /dev/null
grep -q 'seed = 9' "$OUT/a/config.effective.toml" || { echo "FAIL: --force did not replace the run"; exit 1; }
echo "ok: finished run refused, replaced with --force"
# 2. a second run into a directory in use is refused naming the first one's pid
"$GS" "${LONG[@]}" --out "$OUT/b" > /dev/null 2>&1 &
PID=$!
for _ in $(seq 1 200); do [ -f "$OUT/b/config.effective.toml" ] && break; sleep 0.05; done
kill -0 $PID 2> /dev/null || { echo "FAIL: the long run ended before the second one could try"; exit 1; }
rc=0; "$GS" "${SHORT[@]}" --out "$OUT/b" > /dev/null 2> "$OUT/err.txt" || rc=$?
kill -9 $PID 2> /dev/null || { echo "FAIL: the long run was not running"; exit 1; }
wait $PID 2> /dev/null || true
[ "$rc" -eq 2 ] && grep -q "another granshock run (pid $PID)" "$OUT/err.txt" || { echo "FAIL: a second run into a busy directory exited $rc"; cat "$OUT/err.txt"; exit 1; }
echo "ok: a directory in use is refused"
# 3. after the kill the lock is free; a stale temporary file is removed by the next run
touch "$OUT/b/snapshot.h5.tmp.99999"
"$GS" "${SHORT[@]}" --out "$OUT/b" > /dev/null
[ ! -e "$OUT/b/snapshot.h5.tmp.99999" ] || { echo "FAIL: the stale temporary file was left"; exit 1; }
echo "ok: lock released by kill -9, temporary files cleaned"
# 4. a --force rerun that is killed leaves no summary.json claiming the old run
"$GS" "${LONG[@]}" --force --out "$OUT/b" > /dev/null 2>&1 &
PID=$!
for _ in $(seq 1 200); do grep -q "collisions_per_particle = 1000000" "$OUT/b/config.effective.toml" 2> /dev/null && break; sleep 0.05; done
kill -9 $PID 2> /dev/null || { echo "FAIL: the rerun ended before it could be killed"; exit 1; }
wait $PID 2> /dev/null || true
[ ! -f "$OUT/b/summary.json" ] || { echo "FAIL: the old summary.json sits beside the killed rerun's config"; exit 1; }
echo "run directory OK"
