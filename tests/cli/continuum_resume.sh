#!/usr/bin/env bash
# A killed implicit continuum run resumes from its checkpoint and ends with the uninterrupted
# run's result, bit for bit (every dataset of fields.h5, the same pseudo-step count; the config
# attribute names the file it was read from). The kill is
# proven: the run is SIGKILLed after its first checkpoint on the final grid appears, and its
# directory has no summary.json then. A resume with a changed config is refused (exit 2) naming
# the key; meta.*, run.progress and run.checkpoint_every may change; the counters (Jacobians,
# residual evaluations, GMRES iterations) and the wall time cover both processes; resuming the
# finished run is a no-op that says so.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
CFG="$SRC/configs/paper/continuum.toml"
ARGS=(--set continuum.cell=2 --set run.checkpoint_every=10 --set continuum.grid_sequence=false --quiet)
OMP_NUM_THREADS=1 "$GS" continuum "$CFG" "${ARGS[@]}" --out "$OUT/whole" > /dev/null
OMP_NUM_THREADS=1 "$GS" continuum "$CFG" "${ARGS[@]}" --out "$OUT/killed" > /dev/null &
PID=$!
for _ in $(seq 1 600); do
  [ -f "$OUT/killed/checkpoint.h5" ] && break
  kill -0 $PID 2> /dev/null || break
  sleep 0.05
done
kill -9 $PID 2> /dev/null || { echo "FAIL: the run ended before it could be killed"; exit 1; }
wait $PID 2> /dev/null || true
[ ! -f "$OUT/killed/summary.json" ] || { echo "FAIL: the killed run had finished"; exit 1; }
test -f "$OUT/killed/checkpoint.h5"
# a changed config is refused
cp "$OUT/killed/config.effective.toml" "$OUT/saved.toml"
sed -i 's/^restitution = .*/restitution = 0.9/' "$OUT/killed/config.effective.toml"
rc=0; "$GS" continuum --resume "$OUT/killed" --quiet > /dev/null 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: a resume with a changed config exited $rc"; exit 1; }
grep -q "refused" "$OUT/err.txt" && grep -q "collision.restitution" "$OUT/err.txt" \
  || { echo "FAIL: the refusal does not name the changed key:"; cat "$OUT/err.txt"; exit 1; }
cp "$OUT/saved.toml" "$OUT/killed/config.effective.toml"
# keys that change neither physics nor numerics may change (as for md and dsmc)
OMP_NUM_THREADS=1 "$GS" continuum --resume "$OUT/killed" --quiet --set run.progress=false \
  --set meta.description=\"resumed\" --set run.checkpoint_every=7 > /dev/null
# resuming the finished run leaves it as it is and says so
before=$(md5sum < "$OUT/killed/summary.json")
"$GS" continuum --resume "$OUT/killed" > /dev/null 2> "$OUT/err.txt"
grep -q "is complete" "$OUT/err.txt" || { echo "FAIL: no 'complete' note:"; cat "$OUT/err.txt"; exit 1; }
[ "$(md5sum < "$OUT/killed/summary.json")" = "$before" ] || { echo "FAIL: a finished run's summary was rewritten"; exit 1; }
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
a = json.load(open(f"{out}/whole/summary.json")); b = json.load(open(f"{out}/killed/summary.json"))
assert a["steady"] and b["steady"], (a["state"], b["state"])
# the counters cover the whole run, over both processes
for k in ("iterations", "jacobians", "linear_iterations"):
    assert a["implicit"][k] == b["implicit"][k], (k, a["implicit"][k], b["implicit"][k])
# every process evaluates the residual of its starting state once: the resumed one adds one
ra, rb = a["implicit"]["residual_evaluations"], b["implicit"]["residual_evaluations"]
assert rb == ra + 1, (ra, rb)
assert b["wall_seconds"] > 0.5 * a["wall_seconds"], (a["wall_seconds"], b["wall_seconds"])
import h5py, numpy as np
fa, fb = h5py.File(f"{out}/whole/fields.h5", "r"), h5py.File(f"{out}/killed/fields.h5", "r")
n = 0
for k in fa:
    if isinstance(fa[k], h5py.Dataset):
        assert np.array_equal(fa[k][:], fb[k][:], equal_nan=True), f"{k} differs after the resume"
        n += 1
assert n > 30, n
print(f"continuum resume OK: {b['implicit']['iterations']} pseudo steps either way, fields identical")
PY
