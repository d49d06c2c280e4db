#!/usr/bin/env bash
# Issue 37's edges: a one-column grid is refused before the run (it used to fail at the end,
# losing the run), for md and dsmc alike; two sweeps into one --out: the second is refused naming
# the first one's pid; a finished sweep is not overwritten without --resume or --force; sizes
# checked before allocation (continuum, dsmc, camera frames), against the machine's memory and
# any cap (ulimit -v, GRANSHOCK_MEMORY_LIMIT_GB), within seconds and naming the key.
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
# size before allocation: each refused at once (exit 2), with the estimate and what asked for it
refused() {  # WHAT PATTERN COMMAND...: exit 2 within 5 s, stderr matching PATTERN
  local what=$1 pat=$2; shift 2
  local rc=0 start; start=$(date +%s)
  "$@" > /dev/null 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] && grep -Eq "$pat" "$OUT/err.txt" && [ $(( $(date +%s) - start )) -le 5 ] || {
    echo "FAIL: $what exited $rc after $(( $(date +%s) - start )) s:"; cat "$OUT/err.txt"; exit 1; }
}
C=(continuum "$SRC/configs/paper/continuum.toml" --quiet --out "$OUT/big")
D=(dsmc "$SRC/configs/paper/dsmc_no_wall_friction.toml" --quiet --out "$OUT/big")
refused "continuum.cell=0.05" "continuum.cell = 0.05 sigma .*3200 x 3440 cells.* needs about [0-9.]+ GB" \
  "$GS" "${C[@]}" --set continuum.cell=0.05
refused "cell.width=100000 (continuum)" "50000 x 86 cells.* needs about" "$GS" "${C[@]}" --set cell.width=100000
refused "cell.width=1e7 (dsmc)" "fields grid of 10000000 x 172 bins.* needs about" "$GS" "${D[@]}" --set cell.width=1e7
refused "cell.width=1e12 (dsmc)" "dsmc.cell = 2 sigma .* collision cells; at most 2e9" "$GS" "${D[@]}" --set cell.width=1e12
# a cap binds, and the message says which: the 0.5 sigma paper continuum (about 1.3 GB) under
# ulimit -v 1 GB, the 1 sigma one (0.33 GB) under GRANSHOCK_MEMORY_LIMIT_GB=0.1
refused "continuum.cell=0.5 under ulimit -v" "needs about 1.3. GB of memory; the address-space limit \(ulimit -v\)" \
  bash -c 'ulimit -v 1000000; exec "$@"' _ "$GS" "${C[@]}" --set continuum.cell=0.5
GRANSHOCK_MEMORY_LIMIT_GB=0.1 refused "continuum.cell=1 under GRANSHOCK_MEMORY_LIMIT_GB" \
  "GRANSHOCK_MEMORY_LIMIT_GB is 0.1 GB" "$GS" "${C[@]}" --set continuum.cell=1
test ! -e "$OUT/big/fields.h5" || { echo "FAIL: a refused run wrote fields"; exit 1; }
# a decompression bomb: a valid 8-bit PNG of 16000 x 16000 zero pixels in about 250 kB needs
# about 12 GB through detection; under ulimit -v 4 GB it is refused before decoding (it aborted
# with std::bad_alloc, exit 134)
/usr/bin/python3 - "$OUT/bomb.png" <<'PY'
import struct, sys, zlib
w = h = 16000
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
z = zlib.compressobj(9)
row = bytes(w + 1)  # filter byte 0, then zeros
idat = b"".join(z.compress(row) for _ in range(h)) + z.flush()
with open(sys.argv[1], "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", idat) + chunk(b"IEND", b""))
PY
[ "$(stat -c %s "$OUT/bomb.png")" -lt 400000 ] || { echo "FAIL: the bomb is not small"; exit 1; }
refused "a 16000 x 16000 PNG under ulimit -v 4 GB" "bomb.png.*16000 x 16000 pixels.* needs about 12.3 GB.*ulimit -v" \
  bash -c 'ulimit -v 4000000; exec "$@"' _ "$GS" track "$OUT/bomb.png" --frame-interval 0.001 --out "$OUT/bomb"
echo "ok: sizes checked before allocation"
echo "edges OK"
