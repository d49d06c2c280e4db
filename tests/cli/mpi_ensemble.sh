#!/usr/bin/env bash
# Issue #7 acceptance under `mpirun -n 2` (as root with the Open MPI variables set):
#  1. the merged fields of 2 replicas equal `granshock fields --merge` of the two replica
#     directories to 1e-12 (they are in fact bit-identical), and no two replicas share a seed;
#  2. a 3-point sweep gives one output per point, sweep.json and sweep.csv; a failing point is
#     recorded with its error and the sweep goes on;
#  3. one rank killed mid-sweep: the finished points stay intact, --resume names the lost point
#     and runs only what is missing;
#  4. without mpirun the same binary runs replicas serially.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
PY=/usr/bin/python3
CFG="$SRC/configs/paper/wedge_no_wall_friction.toml"
rm -rf "$OUT"; mkdir -p "$OUT"
# 1
mpirun -n 2 "$GS" md "$CFG" --set sample.window=0.5 --replicas 2 --quiet --out "$OUT/rep" > "$OUT/rep.log"
"$GS" fields --merge "$OUT/rep/replica-0" "$OUT/rep/replica-1" --out "$OUT/merged" > /dev/null
# 4
"$GS" md "$CFG" --set sample.window=0.5 --replicas 2 --quiet --out "$OUT/rep-serial" > /dev/null
# 2
mpirun -n 2 "$GS" sweep "$CFG" --set sample.window=0.3 --param collision.restitution=0.90,1.5,0.97 --quiet \
  --out "$OUT/sweep" > "$OUT/sweep.log"
# continuum points too
OMP_NUM_THREADS=1 mpirun -n 2 "$GS" sweep "$SRC/configs/continuum/oblique_shock.toml" --set continuum.cell=2 \
  --param wedge.half_angle_deg=10,15 --quiet --out "$OUT/sweep-continuum" > /dev/null
# 3
mpirun -n 2 "$GS" sweep "$CFG" --param sample.window=1,8,8 --quiet --out "$OUT/kill" > "$OUT/kill.log" 2>&1 &
MPIRUN=$!
killed=""
for _ in $(seq 1 600); do
  if grep -qs '"done"' "$OUT/kill/point-000/status.json"; then
    for s in "$OUT"/kill/point-00[12]/status.json; do
      if grep -qs '"running"' "$s"; then
        pid=$($PY -c "import json,sys; print(json.load(open(sys.argv[1]))['pid'])" "$s")
        kill -9 "$pid"; killed=$s; break
      fi
    done
  fi
  [ -n "$killed" ] && break
  sleep 0.1
done
[ -n "$killed" ] || { echo "FAIL: no running point to kill"; kill $MPIRUN || true; exit 1; }
if wait $MPIRUN; then echo "FAIL: mpirun did not report the killed rank"; exit 1; fi
test -s "$OUT/kill/point-000/summary.json"
stat -c %Y "$OUT/kill/point-000/summary.json" > "$OUT/mtime0"
mpirun -n 2 "$GS" sweep "$CFG" --param sample.window=1,8,8 --quiet --resume --out "$OUT/kill" > "$OUT/resume.log"
grep -q "never finished (lost)" "$OUT/resume.log"
grep -q "point 0 (sample.window=1) finished before: kept" "$OUT/resume.log"
test "$(stat -c %Y "$OUT/kill/point-000/summary.json")" = "$(cat "$OUT/mtime0")"
# a resume with another --param list is refused (old points kept under new labels)
rc=0; "$GS" sweep "$CFG" --param sample.window=2,8,8 --quiet --resume --out "$OUT/kill" > /dev/null 2> "$OUT/m4.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "sweep --resume refused" "$OUT/m4.txt" || { echo "FAIL: a changed --param list on resume exited $rc"; cat "$OUT/m4.txt"; exit 1; }
test "$(stat -c %Y "$OUT/kill/point-000/summary.json")" = "$(cat "$OUT/mtime0")"
$PY - "$OUT" <<'PY'
import json, sys
import h5py, numpy as np
out = sys.argv[1]
a, b = h5py.File(f"{out}/rep/fields.h5", "r"), h5py.File(f"{out}/merged/fields.h5", "r")
worst = 0.0
for k in a.keys():
    if not isinstance(a[k], h5py.Dataset):
        continue
    x, y = a[k][()], b[k][()]
    m = np.isfinite(x)
    assert np.array_equal(m, np.isfinite(y)), k
    if m.any():
        worst = max(worst, float(np.max(np.abs(x[m] - y[m]) / np.maximum(np.abs(x[m]), 1e-300))))
assert worst <= 1e-12, worst
assert np.array_equal(a["raw/sums"][()], b["raw/sums"][()])
seeds = [json.load(open(f"{out}/rep/replica-{k}/replica.json"))["seed"] for k in (0, 1)]
assert len(set(seeds)) == 2, seeds
ranks = {json.load(open(f"{out}/rep/replica-{k}/replica.json"))["rank"] for k in (0, 1)}
assert ranks == {0, 1}, ranks
s = json.load(open(f"{out}/rep/summary.json"))
assert s["ranks"] == 2 and s["mpi"] and s["replicas"] == 2, s
ser = json.load(open(f"{out}/rep-serial/summary.json"))
assert ser["ranks"] == 1 and not ser["mpi"], ser
assert np.array_equal(h5py.File(f"{out}/rep-serial/fields.h5", "r")["raw/sums"][()], a["raw/sums"][()])
sw = json.load(open(f"{out}/sweep/sweep.json"))
assert sw["points"] == 3 and sw["done"] == 2 and sw["failed"] == 1, sw
bad = [r for r in sw["results"] if r["state"] == "failed"][0]
assert bad["params"]["collision.restitution"] == "1.5" and "collision.restitution" in bad["error"], bad
for r in sw["results"]:
    if r["state"] == "done":
        assert r["results"]["free_stream_acceleration_ms2"] > 9, r
lines = open(f"{out}/sweep/sweep.csv").read().strip().split("\n")
assert len(lines) == 4, lines
sc = json.load(open(f"{out}/sweep-continuum/sweep.json"))
assert sc["done"] == 2 and all(r["results"]["steps"] > 0 for r in sc["results"]), sc
k = json.load(open(f"{out}/kill/sweep.json"))
assert k["done"] == 3 and k["lost"] == 0, k
print(f"mpi ensemble OK: merged = fields --merge (max rel diff {worst:.1e}), seeds {seeds}, sweep 2 done + 1 failed, "
      f"killed rank recovered with --resume")
PY
