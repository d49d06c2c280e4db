#!/usr/bin/env bash
# Issue 37 item 5: every number is checked where it enters, naming the key, at once (exit 2),
# for the campaign's reproducers: infinite lengths, masses and temperatures in a config, a TOML
# date where a number belongs, a g the time unit cannot resolve, a continuum cell wider than the
# gap beside the wedge (it blamed the wedge), compare's --kn-max NaN; and --force onto another
# run kind's directory removes the old run's outputs (thermo.csv stayed beside fields.h5); a resume
# with the wrong command names the right one; sweeps with a key twice or over 10 000 points; an
# unusable initial.from_fields; fields files declaring more values than fit; collapse warned;
# hand-made snapshots validated; fields of other physics not merged.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
refused() {  # WHAT PATTERN COMMAND...: exit 2 within 5 s, stderr matching PATTERN
  local what=$1 pat=$2; shift 2
  local rc=0 start; start=$(date +%s)
  "$@" > /dev/null 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] && grep -Eq -- "$pat" "$OUT/err.txt" && [ $(( $(date +%s) - start )) -le 5 ] || {
    echo "FAIL: $what exited $rc after $(( $(date +%s) - start )) s:"; cat "$OUT/err.txt"; exit 1; }
  [ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || { echo "FAIL: $what printed more than one line:"; cat "$OUT/err.txt"; exit 1; }
}
BOX=(md "$SRC/configs/box.toml" --quiet --out "$OUT/box")
refused "particles.diameter=inf" "'particles.diameter': expected a finite number >= 1e-09 \[sigma\], found inf" \
  "$GS" "${BOX[@]}" --set particles.diameter=inf
refused "initial.temperature=inf" "'initial.temperature': expected a finite number" "$GS" "${BOX[@]}" --set initial.temperature=inf
refused "particles.mass=inf" "'particles.mass': expected a finite number" "$GS" "${BOX[@]}" --set particles.mass=inf
refused "initial.temperature=nan" "'initial.temperature': expected a finite number" "$GS" "${BOX[@]}" --set initial.temperature=nan
refused "a date for a number" "'particles.mass': .* found date 1979-05-27" "$GS" "${BOX[@]}" --set particles.mass=1979-05-27
refused "box.origin with inf" "'box.origin': expected an array of 3 finite numbers" \
  "$GS" "${BOX[@]}" --set "box.origin=[inf,0,0]"
C=(continuum "$SRC/configs/paper/continuum.toml" --quiet --set continuum.solver=\"explicit\")
refused "inflow.speed=inf" "'inflow.speed': expected a finite number" "$GS" "${C[@]}" --out "$OUT/c" --set inflow.speed=inf
refused "units.sigma=inf" "'units.sigma': expected a finite number" "$GS" "${C[@]}" --out "$OUT/c" --set units.sigma=inf
refused "gravity.g=1e300 (continuum)" "'gravity.g': expected at most 1e\+06 times units.g" "$GS" "${C[@]}" --out "$OUT/c" --set gravity.g=1e300
refused "gravity.g=1e300 (md wedge)" "'gravity.g': expected at most 1e\+06 times units.g" \
  "$GS" md "$SRC/configs/paper/wedge.toml" --quiet --out "$OUT/w" --set gravity.g=1e300
refused "continuum.cell=86" "'continuum.cell': expected a cell size below the gap between the wedge's base corner and the side boundary .* 53.21 sigma" \
  "$GS" "${C[@]}" --out "$OUT/c" --set continuum.cell=86
echo "ok: config numbers refused naming the key"
# a short continuum run's fields for compare, then the same run with --force over a box run
"$GS" "${C[@]}" --set run.max_time=0.02 --out "$OUT/c0" > /dev/null 2>&1 || true
test -e "$OUT/c0/fields.h5" || { echo "FAIL: the short continuum run wrote no fields.h5"; exit 1; }
refused "compare --kn-max nan" "compare --kn-max \(kn_max\): expected a finite number >= 0, found nan" \
  "$GS" compare "$OUT/c0/fields.h5" "$OUT/c0/fields.h5" --kn-max nan --output "$OUT/cmp.json"
refused "compare --kn-max -1" "compare --kn-max \(kn_max\): expected a finite number >= 0, found -1$" \
  "$GS" compare "$OUT/c0/fields.h5" "$OUT/c0/fields.h5" --kn-max -1 --output "$OUT/cmp.json"
"$GS" md "$SRC/configs/box.toml" --set particles.count=200 --set run.collisions_per_particle=2 --quiet --out "$OUT/run" > /dev/null
test -e "$OUT/run/thermo.csv" || { echo "FAIL: the box run wrote no thermo.csv"; exit 1; }
"$GS" "${C[@]}" --set run.max_time=0.02 --force --out "$OUT/run" > /dev/null 2>&1 || true
test -e "$OUT/run/fields.h5" || { echo "FAIL: the continuum run over the box run wrote no fields.h5"; exit 1; }
for f in thermo.csv thermo.csv.json snapshot.h5 checkpoint.h5; do
  test ! -e "$OUT/run/$f" || { echo "FAIL: --force left the box run's $f beside the continuum's fields"; ls "$OUT/run"; exit 1; }
done
echo "ok: --force removed the old run's outputs"
# a resume with the wrong command names the right one (it said "unknown key 'dsmc'")
mkdir -p "$OUT/dsmcdir"; cp "$SRC/configs/paper/dsmc_no_wall_friction.toml" "$OUT/dsmcdir/config.effective.toml"
refused "md --resume of a DSMC directory" "a DSMC config \(it has a \[dsmc\] table\): run it with granshock dsmc --resume" \
  "$GS" md --resume "$OUT/dsmcdir"
# sweeps: a key in both --set and --param (the --set was dropped silently); 20 000 points
refused "--set and --param of one key" "--set particles.count=300 and --param particles.count: the key is given twice" \
  "$GS" sweep "$SRC/configs/box.toml" --param particles.count=100,200 --set particles.count=300 --out "$OUT/sw"
refused "a sweep of 20 000 points" "the --param lists make 20000 points; at most 10000" \
  "$GS" sweep "$SRC/configs/box.toml" --param run.seed=$(seq -s, 1 200) --param particles.count=$(seq -s, 100 199) --out "$OUT/sw"
test ! -e "$OUT/sw/sweep.json" || { echo "FAIL: a refused sweep wrote sweep.json"; exit 1; }
echo "ok: resumes and sweeps refused naming the cause"
# an initial.from_fields that gives no usable cell (T < 0 everywhere) is an error, not ignored
/usr/bin/python3 - "$OUT/c0/fields.h5" "$OUT/cold.h5" <<'PY'
import shutil, sys, h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "r+") as f:
    f["T"][...] = -1.0
PY
refused "initial.from_fields with T < 0 everywhere" "initial.from_fields: '.*cold.h5' gives no usable state on this grid" \
  "$GS" "${C[@]}" --out "$OUT/c1" --set initial.from_fields=\"$OUT/cold.h5\"
# fields files that declare more bin centres than fit: refused before reading them (2^31 x in a
# small deflated file filled memory)
/usr/bin/python3 - "$OUT" <<'PY'
import sys, h5py, numpy as np
for name, nx, ny in (("wide.h5", 2**31, 10), ("big.h5", 2**29, 8)):
    with h5py.File(f"{sys.argv[1]}/{name}", "w") as f:
        f.attrs["format"] = "granshock-fields-1"
        f.create_dataset("x", shape=(nx,), dtype="f8", chunks=(1 << 20,), compression="gzip")
        f.create_dataset("y", data=np.arange(ny, dtype="f8"))
PY
refused "a fields file with 2^31 x" "x and y declare 2147483648 and 10 bin centres; at most 2\^30 each" \
  "$GS" compare "$OUT/wide.h5" "$OUT/wide.h5" --output "$OUT/cmp2.json"
refused "a fields file of 2^29 x 8 bins" "the fields of '.*big.h5' \(8 x 536870912 bins\) needs about" \
  "$GS" compare "$OUT/big.h5" "$OUT/big.h5" --output "$OUT/cmp2.json"
echo "ok: unusable and oversized fields files refused"
# inelastic collapse in a periodic box (e = 0) ends with exit 0 but warns, on stderr and in the
# summary; e = 0.9 (a cooling gas, 0.4 x Enskog's rate at T0) does not
"$GS" md "$SRC/configs/box.toml" --set collision.restitution=0 --set particles.count=500 \
  --set run.collisions_per_particle=50 --quiet --out "$OUT/collapse" > /dev/null 2> "$OUT/err.txt"
grep -q "granshock: warning: inelastic collapse suspected: .* times Enskog's rate" "$OUT/err.txt" \
  || { echo "FAIL: no collapse warning:"; cat "$OUT/err.txt"; exit 1; }
"$GS" md "$SRC/configs/box.toml" --set collision.restitution=0.9 --set particles.count=500 \
  --set run.collisions_per_particle=50 --quiet --out "$OUT/cooling" > /dev/null 2> "$OUT/err.txt"
[ ! -s "$OUT/err.txt" ] || { echo "FAIL: a cooling gas warned:"; cat "$OUT/err.txt"; exit 1; }
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
c = json.load(open(f"{sys.argv[1]}/collapse/summary.json"))["collapse"]
h = json.load(open(f"{sys.argv[1]}/cooling/summary.json"))["collapse"]
assert c["suspected"] and c["ratio"] > 10, c
assert not h["suspected"] and h["ratio"] < 2, h
PY
echo "ok: collapse warned"
# hand-made snapshots (no digest, no checksum) are validated: a time beyond run.end_time (1e300
# "finished" with 0 collisions), duplicate ids (accepted)
"$GS" md "$SRC/configs/box.toml" --set particles.count=108 --set run.collisions_per_particle=1 --quiet --out "$OUT/snap" > /dev/null
/usr/bin/python3 - "$OUT" <<'PY'
import sys, h5py, numpy as np
src = h5py.File(f"{sys.argv[1]}/snap/snapshot.h5", "r")
for name, time, dup in (("late.h5", 1e300, False), ("dup.h5", 0.0, True)):
    with h5py.File(f"{sys.argv[1]}/{name}", "w") as f:
        for k, v in src.attrs.items():
            f.attrs[k] = v
        f.attrs["time"] = time
        for d in ("position", "velocity", "angular_velocity", "id"):
            a = src[f"particles/{d}"][()]
            if d == "id" and dup:
                a[5] = a[3]
            f[f"particles/{d}"] = a
PY
S=(md "$SRC/configs/box.toml" --set initial.lattice=\"snapshot\" --set particles.packing_fraction=0.2 --quiet --out "$OUT/from")
refused "a snapshot at t = 1e300" "run.end_time = 100 tau is before the start state's time 1e\+300 tau" \
  "$GS" "${S[@]}" --set initial.snapshot=\"$OUT/late.h5\" --set run.end_time=100
refused "a snapshot with a duplicate id" "dataset 'particles/id': id [0-9]+ appears more than once" \
  "$GS" "${S[@]}" --set initial.snapshot=\"$OUT/dup.h5\" --set run.end_time=100
# a DSMC checkpoint made by hand (no digest) with a duplicate id is refused at the resume
"$GS" dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --set sample.window=0.05 --set run.warmup_time=0.05 \
  --set run.checkpoint_interval=0.02 --quiet --out "$OUT/dsmc" > /dev/null
mkdir -p "$OUT/dsmc-hand"; cp "$OUT/dsmc/config.effective.toml" "$OUT/dsmc-hand/"
/usr/bin/python3 - "$OUT" <<'PY'
import sys, h5py
src = h5py.File(f"{sys.argv[1]}/dsmc/checkpoint.h5", "r")
with h5py.File(f"{sys.argv[1]}/dsmc-hand/checkpoint.h5", "w") as f:
    for k, v in src.attrs.items():
        f.attrs[k] = v
    for k in src:
        src.copy(src[k], f, name=k)
    ids = f["particles/id"][()]
    ids[1] = ids[0]
    f["particles/id"][...] = ids
    f["driver"].attrs["finished"] = 0
PY
refused "a hand-made DSMC checkpoint with a duplicate id" "checkpoint.h5': particle id [0-9]+ appears more than once" \
  "$GS" dsmc --resume "$OUT/dsmc-hand" --quiet
echo "ok: hand-made snapshots and checkpoints validated"
# an allocation that fails all the same (ulimit -v 40 MB: the particles' estimate fits, the rest
# does not) is one line and exit 2, not "internal error: std::bad_alloc" and exit 3
refused "md under ulimit -v 40 MB" "out of memory: an allocation failed; the address-space limit \(ulimit -v\)|needs about" \
  bash -c 'ulimit -v 40000; exec "$@"' _ "$GS" md "$SRC/configs/box.toml" --set particles.count=32000 \
  --set run.collisions_per_particle=1 --quiet --out "$OUT/oom"
# fields of other physics do not merge (g = 0 and g = 9.8 merged under the first one's config);
# other seeds do
W=(md "$SRC/configs/paper/wedge.toml" --set sample.window=0.05 --set run.warmup_time=0.05 --quiet)
"$GS" "${W[@]}" --out "$OUT/g1" > /dev/null
"$GS" "${W[@]}" --set run.seed=7 --set gravity.g=4.9 --out "$OUT/g2" > /dev/null
"$GS" "${W[@]}" --set run.seed=7 --out "$OUT/g3" > /dev/null
refused "a merge of g = 9.8 and 4.9" "the inputs were run with other physics \(gravity.g = 9.8 in '.*g1/fields.h5', 4.9 in" \
  "$GS" fields --merge "$OUT/g1" "$OUT/g2" --out "$OUT/gm"
"$GS" fields --merge "$OUT/g1" "$OUT/g3" --out "$OUT/gm" > /dev/null
echo "ok: fields of other physics refused by the merge"
# fields from tracks: an extent of 1e300 or a grid of one column (both ended after the whole
# accumulation in HDF5's "cannot attach the scale 'x' to 'count'"); the tracks from a short
# render of the wedge run above
"$GS" render "$OUT/g1" --frames 3 --out "$OUT/frames" --quiet > /dev/null
"$GS" track "$OUT/frames" --frame-interval 0.001 --config "$OUT/frames/calibration.toml" --quiet --out "$OUT/track" > /dev/null
refused "fields --extent to 1e300" "--extent -50,1e\+300,-65,-25 with --bin 1: 1e\+300 x 40 bins; expected 2 to 2\^30" \
  "$GS" fields "$OUT/track/tracks.h5" --extent -50,1e300,-65,-25 --out "$OUT/fx"
refused "fields of one column" "with --bin 1000: 1 x 2 bins; expected 2 to 2\^30" \
  "$GS" fields "$OUT/track/tracks.h5" --bin 1000 --out "$OUT/fx"
echo "ok: fields grids from tracks checked before the accumulation"
# track, fields and render keep the run-directory contract: a finished directory is refused
# without --force (they overwrote it), and --force replaces it
"$GS" fields "$OUT/track/tracks.h5" --extent -40,40,-60,0 --out "$OUT/ftr" > /dev/null
for cmd in "render $OUT/g1 --frames 3 --quiet --out $OUT/frames" \
           "track $OUT/frames --frame-interval 0.001 --config $OUT/frames/calibration.toml --quiet --out $OUT/track" \
           "fields $OUT/track/tracks.h5 --extent -40,40,-60,0 --out $OUT/ftr"; do
  refused "${cmd%% *} into a finished directory" "holds a finished run \(summary.json\); give --force" "$GS" $cmd
  "$GS" $cmd --force > /dev/null || { echo "FAIL: ${cmd%% *} --force exited $?"; exit 1; }
done
# a render forced over a longer one leaves none of the longer one's frames (track would take them)
"$GS" render "$OUT/g1" --frames 2 --quiet --force --out "$OUT/frames" > /dev/null
[ "$(ls "$OUT/frames"/frame_*.png | wc -l)" -eq 2 ] || { echo "FAIL: stale frames left:"; ls "$OUT/frames"; exit 1; }
echo "ok: track, fields and render refuse a finished directory without --force"
# render --trajectory with another run's trajectory (blank frames, exit 0): refused naming a key
"$GS" "${W[@]}" --set output.trajectory_interval=0.01 --out "$OUT/t1" > /dev/null
"$GS" "${W[@]}" --set output.trajectory_interval=0.01 --set wedge.half_angle_deg=20 --out "$OUT/t2" > /dev/null
"$GS" render "$OUT/t1" --trajectory --frames 2 --out "$OUT/r1" --quiet > /dev/null
cp "$OUT/t2/trajectory.h5" "$OUT/t1/trajectory.h5"
refused "render --trajectory of another run" "was written by another run than .*: wedge.half_angle_deg = 20 there, 15 in the run's config" \
  "$GS" render "$OUT/t1" --trajectory --frames 2 --out "$OUT/r2" --quiet
echo "ok: another run's trajectory refused"
echo "numbers OK"
