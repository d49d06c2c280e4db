#!/usr/bin/env bash
# A wedge run killed with SIGKILL after a checkpoint, then continued with --resume, writes
# fields identical (bit for bit) to those of the same run left alone.
set -euo pipefail
GS=$1; CFG=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
SETS=(--set sample.window=4.0 --set run.warmup_time=0.6 --set run.checkpoint_interval=0.5)
"$GS" md "$CFG" --quiet "${SETS[@]}" --out "$OUT/ref" > /dev/null
"$GS" md "$CFG" --quiet "${SETS[@]}" --out "$OUT/run" > /dev/null &
pid=$!
while [ ! -f "$OUT/run/checkpoint.h5" ] && kill -0 $pid 2>/dev/null; do sleep 0.01; done
sleep 0.4
# the kill must happen, or the test proves nothing (it used to pass either way)
kill -9 $pid 2>/dev/null || { echo "FAIL: the run finished before it could be killed"; exit 1; }
echo "killed the run after a checkpoint"
wait $pid 2>/dev/null || true
[ ! -f "$OUT/run/summary.json" ] || { echo "FAIL: the killed run had already finished"; exit 1; }
"$GS" md --resume "$OUT/run" --quiet > /dev/null
for d in count ux uy volume_fraction T pressure_collisional ux_stderr; do
  a=$(h5dump -m %.17g -d /$d -y -w 0 "$OUT/ref/fields.h5" | sed -n '/DATA/,$p')
  b=$(h5dump -m %.17g -d /$d -y -w 0 "$OUT/run/fields.h5" | sed -n '/DATA/,$p')
  if [ "$a" != "$b" ]; then echo "FAIL: fields /$d differ after resume"; exit 1; fi
done
echo "resumed wedge fields identical to the uninterrupted run"
