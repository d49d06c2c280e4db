#!/usr/bin/env bash
# A write that fails for lack of space (here a file-size limit, SIGXFSZ ignored so that write()
# returns EFBIG as on a full disk) is an error, exit 2, naming the file; nothing is renamed over
# the previous good result, no temporary file is left, and there is no crash at exit (it
# gave exit 139, unreadable snapshot.h5 under its final name, summary.json claiming success).
# The rerun replaces the earlier run on purpose (--force), so its summary.json (the manifest of a
# complete run) is gone at once: the directory no longer claims a complete run.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
ARGS=(md "$SRC/configs/box.toml" --set run.collisions_per_particle=20 --quiet --out "$OUT/run")
"$GS" "${ARGS[@]}" > /dev/null
before=$(md5sum < "$OUT/run/snapshot.h5")
size=$(stat -c %s "$OUT/run/snapshot.h5")
[ "$size" -gt 200000 ] || { echo "FAIL: the snapshot ($size bytes) is too small for a 150 KiB limit to cut it"; exit 1; }
rc=0
(trap '' XFSZ; ulimit -f 150; exec "$GS" "${ARGS[@]}" --force) > /dev/null 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: the run out of space exited $rc (expected 2)"; cat "$OUT/err.txt"; exit 1; }
grep -Eq "snapshot.h5.tmp.[0-9]+.: (cannot write dataset|HDF5 could not write the file out)" "$OUT/err.txt" || { echo "FAIL: no message naming the failed write:"; cat "$OUT/err.txt"; exit 1; }
[ "$(md5sum < "$OUT/run/snapshot.h5")" = "$before" ] || { echo "FAIL: the good snapshot.h5 was replaced"; exit 1; }
[ ! -f "$OUT/run/summary.json" ] || { echo "FAIL: summary.json claims a complete run after the failed rerun"; exit 1; }
left=$(find "$OUT/run" -name '*.tmp.*' | wc -l)
[ "$left" -eq 0 ] || { echo "FAIL: $left temporary files left"; exit 1; }
/usr/bin/python3 -c "import h5py,sys; h5py.File(sys.argv[1])['particles']" "$OUT/run/snapshot.h5"
# a trajectory that runs out of space: one line naming it, none of HDF5's own error stack (it
# printed HDF5-DIAG lines before the error)
rc=0
(trap '' XFSZ; ulimit -f 200; exec "$GS" md "$SRC/configs/box.toml" --set particles.count=2000 --set run.end_time=5 \
  --set output.trajectory_interval=0.01 --quiet --out "$OUT/traj") > /dev/null 2> "$OUT/err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "trajectory '.*trajectory.h5'" "$OUT/err.txt" && ! grep -q "HDF5-DIAG" "$OUT/err.txt" \
  && [ "$(wc -l < "$OUT/err.txt")" -eq 1 ] || { echo "FAIL: the full trajectory exited $rc with:"; cat "$OUT/err.txt"; exit 1; }
# and the trajectory stays readable with the frames written before (it was left "truncated": the
# writer now stops, and closes the file, where a frame would not fit)
grep -q "closed with its [0-9]* frames, readable" "$OUT/err.txt" || { echo "FAIL: no 'closed ... readable':"; cat "$OUT/err.txt"; exit 1; }
(trap '' XFSZ; ulimit -f 3000; exec "$GS" md "$SRC/configs/box.toml" --set particles.count=2000 --set run.end_time=5 \
  --set output.trajectory_interval=0.01 --quiet --out "$OUT/traj2") > /dev/null 2> "$OUT/err.txt" && { echo "FAIL: a 3 MB limit did not stop the trajectory"; exit 1; }
/usr/bin/python3 - "$OUT/traj2/trajectory.h5" <<'PY'
import sys, h5py
n = h5py.File(sys.argv[1], "r")["particles/all/position/value"].shape[0]
assert n > 5, n  # the frames before the limit, readable
PY
echo "disk full OK"
