#!/usr/bin/env bash
# A resume continues the checkpointed system or nothing:
# - a change of any key that defines the system or the sampling is refused (exit 2), naming the
#   key and both values, and leaves config.effective.toml as it was;
# - the keys declared safe (the stopping rule of a box run) are accepted and extend the run;
# - resuming a finished run is a no-op that says so: no output is rewritten;
# - a wedge run writes a final checkpoint, and lists checkpoint.h5 only when it writes one.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
refused() {  # refused PATTERN -- ARGS: granshock ARGS must exit 2 with PATTERN on stderr
  local pattern=$1; shift 2
  local rc=0
  "$GS" "$@" > /dev/null 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: $* exited $rc (expected 2)"; cat "$OUT/err.txt"; exit 1; }
  grep -q -- "$pattern" "$OUT/err.txt" || { echo "FAIL: $*: no '$pattern' in:"; cat "$OUT/err.txt"; exit 1; }
  echo "ok: refused $*"
}
# --- box
B="$OUT/box"
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=20 \
  --set run.checkpoint_interval=0.5 --quiet --out "$B" > /dev/null
cfg_md5=$(md5sum < "$B/config.effective.toml")
refused "particles.count = 500 in the checkpoint, 400 now" -- md --resume "$B" --set particles.count=400
refused "collision.restitution" -- md --resume "$B" --set collision.restitution=0.9
refused "run.seed" -- md --resume "$B" --set run.seed=7
[ "$(md5sum < "$B/config.effective.toml")" = "$cfg_md5" ] || { echo "FAIL: a refused resume rewrote config.effective.toml"; exit 1; }
# finished: a no-op, every output unchanged
before=$(cat "$B"/summary.json "$B"/snapshot.h5 "$B"/thermo.csv "$B"/checkpoint.h5 | md5sum)
"$GS" md --resume "$B" > /dev/null 2> "$OUT/err.txt"
grep -q "is complete" "$OUT/err.txt" || { echo "FAIL: the finished-run resume did not say so"; cat "$OUT/err.txt"; exit 1; }
[ "$(cat "$B"/summary.json "$B"/snapshot.h5 "$B"/thermo.csv "$B"/checkpoint.h5 | md5sum)" = "$before" ] ||
  { echo "FAIL: resuming a finished box run rewrote its outputs"; exit 1; }
echo "ok: finished box run left as it was"
# a safe change: more collisions continue the run
"$GS" md --resume "$B" --set run.collisions_per_particle=30 --quiet > /dev/null
grep -q '"collisions_total": 7500,' "$B/summary.json" || { echo "FAIL: the extended run did not reach 7500 collisions"; exit 1; }
grep -qx "# Source: $SRC/configs/box.toml" "$B/config.effective.toml" ||
  { echo "FAIL: the resume replaced the config's recorded source (L7)"; grep Source "$B/config.effective.toml"; exit 1; }
echo "ok: run.collisions_per_particle extended on resume, the original source kept"
# --- wedge
W="$OUT/wedge"
WARGS=(--set sample.window=0.1 --set run.warmup_time=0.2 --set run.checkpoint_interval=0.1)
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" "${WARGS[@]}" --quiet --out "$W" > /dev/null
/usr/bin/python3 - "$W" << 'PY'
import h5py, json, sys
d = sys.argv[1]
assert h5py.File(f"{d}/checkpoint.h5")["driver"].attrs["finished"] == 1, "no final checkpoint"
assert "checkpoint.h5" in json.load(open(f"{d}/summary.json"))["outputs"]
PY
for kv in collision.restitution=0.9 sample.interval=0.002 run.seed=5 cell.gap=1.7 sample.kernel=\"gaussian\" sample.window=0.05; do
  refused "${kv%%=*}" -- md --resume "$W" --set "$kv"
done
before=$(cat "$W"/summary.json "$W"/fields.h5 "$W"/snapshot.h5 | md5sum)
"$GS" md --resume "$W" > /dev/null 2> "$OUT/err.txt"
grep -q "is complete" "$OUT/err.txt" || { echo "FAIL: the finished wedge resume did not say so"; cat "$OUT/err.txt"; exit 1; }
[ "$(cat "$W"/summary.json "$W"/fields.h5 "$W"/snapshot.h5 | md5sum)" = "$before" ] ||
  { echo "FAIL: resuming a finished wedge run rewrote its outputs"; exit 1; }
echo "ok: finished wedge run left as it was"
# no checkpoint written, none listed
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.05 --set run.warmup_time=0.1 \
  --set run.checkpoint_interval=0 --quiet --out "$OUT/nock" > /dev/null
[ ! -f "$OUT/nock/checkpoint.h5" ] || { echo "FAIL: checkpoint_interval = 0 wrote a checkpoint"; exit 1; }
! grep -q checkpoint.h5 "$OUT/nock/summary.json" || { echo "FAIL: summary.json lists a checkpoint that was not written"; exit 1; }
# L2: a checkpoint changed after it was written is refused (the particle checksum)
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=1e9 --set run.end_time=2 \
  --set run.checkpoint_interval=0.5 --quiet --out "$OUT/corrupt" > /dev/null
rm "$OUT/corrupt/summary.json"
/usr/bin/python3 - "$OUT/corrupt/checkpoint.h5" << 'PY'
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    v = f["particles/velocity"]
    a = v[()]
    a[17, 1] = a[17, 1] * (1 + 1e-12)  # one value, in its last bits
    v[...] = a
PY
refused "changed or damaged after it was written" -- md --resume "$OUT/corrupt"
# a snapshot edited in place with h5py (the GSD/HOOMD habit: here every velocity doubled) is refused
# as damaged unless the user says so; with initial.allow_modified = true it starts from the edited
# state (its kinetic energy 4x the written one's, thermo.csv's first row) with a note (checkpoints
# are never read so: state_io.cpp)
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.end_time=1 --quiet --out "$OUT/snap" > /dev/null
cp "$OUT/snap/snapshot.h5" "$OUT/edited.h5"
/usr/bin/python3 - "$OUT/edited.h5" << 'PY'
import h5py, sys
with h5py.File(sys.argv[1], "r+") as f:
    f["particles/velocity"][...] = 2 * f["particles/velocity"][()]
PY
refused "initial.allow_modified = true" -- md "$SRC/configs/box.toml" --set initial.lattice=snapshot \
  --set initial.snapshot="$OUT/edited.h5" --set run.end_time=2 --out "$OUT/from-edited"
"$GS" md "$SRC/configs/box.toml" --set initial.lattice=snapshot --set initial.snapshot="$OUT/edited.h5" \
  --set initial.allow_modified=true --set run.end_time=1.5 --quiet --out "$OUT/from-edited" > /dev/null 2> "$OUT/edited-err.txt"
grep -q "was changed after granshock wrote it" "$OUT/edited-err.txt" || { echo "FAIL: no note for an edited snapshot"; cat "$OUT/edited-err.txt"; exit 1; }
/usr/bin/python3 - "$OUT/snap" "$OUT/from-edited" << 'PY'
import sys, h5py, numpy as np
def ke(path):
    with h5py.File(path) as f:
        return 0.5 * np.sum(f["particles/velocity"][()] ** 2)
rows = np.genfromtxt(f"{sys.argv[2]}/thermo.csv", delimiter=",", names=True)
k0 = ke(f"{sys.argv[1]}/snapshot.h5")
e0 = rows["energy_mechanical"][0]  # no gravity, no spin: all translational
assert abs(e0 - 4 * k0) < 1e-9 * k0, (e0, 4 * k0)
PY
# L5: a run that ended before its equilibration collisions reports Z as null, not 0
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=20 \
  --set run.equilibration_collisions_per_particle=50 --quiet --out "$OUT/noz" > /dev/null
/usr/bin/python3 -c "
import json, sys
s = json.load(open(sys.argv[1]))
assert s['compressibility_factor'] is None and s['compressibility_factor_stderr'] is None, s['compressibility_factor']
assert 'compressibility_not_measured' in s
" "$OUT/noz/summary.json"
echo "ok: corrupted checkpoint refused, unmeasured Z is null"
echo "resume checks OK"
