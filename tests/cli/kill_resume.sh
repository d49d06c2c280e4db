#!/usr/bin/env bash
# A run killed with SIGKILL after it has written a checkpoint, then continued with
# `granshock md --resume DIR`, ends bitwise identical to the same run left alone.
set -euo pipefail
GS=$1; CFG=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
SETS=(--set particles.count=4000 --set run.end_time=100 --set run.checkpoint_interval=5
      --set run.collisions_per_particle=inf --set run.equilibration_collisions_per_particle=0)
"$GS" md "$CFG" --quiet "${SETS[@]}" --out "$OUT/ref" > /dev/null
"$GS" md "$CFG" --quiet "${SETS[@]}" --out "$OUT/run" > /dev/null &
pid=$!
while [ ! -f "$OUT/run/checkpoint.h5" ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done
sleep 0.3
# the kill must happen, or the test proves nothing (it used to pass either way)
kill -9 $pid 2>/dev/null || { echo "FAIL: the run finished before it could be killed"; exit 1; }
echo "killed the run after its first checkpoint"
wait $pid 2>/dev/null || true
[ ! -f "$OUT/run/summary.json" ] || { echo "FAIL: the killed run had already finished"; exit 1; }
ls "$OUT/run" | grep -v tmp > /dev/null
"$GS" md --resume "$OUT/run" --quiet > /dev/null
for d in position velocity angular_velocity id; do
  a=$(h5dump -m %.17g -d /particles/$d -y -w 0 "$OUT/ref/snapshot.h5" | sed -n '/DATA/,$p')
  b=$(h5dump -m %.17g -d /particles/$d -y -w 0 "$OUT/run/snapshot.h5" | sed -n '/DATA/,$p')
  if [ "$a" != "$b" ]; then echo "FAIL: particles/$d differs after resume"; exit 1; fi
done
if ls "$OUT/run"/*.tmp.* > /dev/null 2>&1; then echo "note: a temporary file of the killed run remains (never renamed into place)"; fi
echo "resumed run identical to the uninterrupted run"
