#!/usr/bin/env bash
# A run killed after its end-of-run checkpoint but before its outputs (fields.h5, summary.json)
# leaves only checkpoint.h5 and config.effective.toml: a resume must write the outputs of the
# simulation as it ended, not simulate one more sample (wedge, DSMC) or collision (box). Each run A is
# copied, outputs removed, into B; B is resumed and every dataset of B's fields.h5 / snapshot.h5
# must equal A's, and the physics entries of summary.json too (issue 37).
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
check() {  # check NAME COMMAND ARGS...: run A, copy its checkpoint into B, resume B, compare
  local name=$1 cmd=$2; shift 2
  "$GS" "$cmd" "$@" --quiet --out "$OUT/$name-A" > /dev/null
  mkdir -p "$OUT/$name-B"
  cp "$OUT/$name-A/checkpoint.h5" "$OUT/$name-A/config.effective.toml" "$OUT/$name-B/"
  "$GS" "$cmd" --resume "$OUT/$name-B" --quiet > /dev/null
  [ -f "$OUT/$name-B/summary.json" ] || { echo "FAIL: $name: the resume wrote no summary.json"; exit 1; }
  /usr/bin/python3 "$SRC/tests/cli/same_run.py" "$OUT/$name-A" "$OUT/$name-B" "after a resume from the end-of-run checkpoint"
  echo "ok: $name"
}
check wedge md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.5 \
  --set run.warmup_time=0.5 --set run.checkpoint_interval=0.25
check box md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=20 \
  --set run.equilibration_collisions_per_particle=5 --set run.checkpoint_interval=5
check dsmc dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set sample.window=0.5 \
  --set run.warmup_time=0.5 --set run.checkpoint_interval=0.25
echo "resume at the end OK"
