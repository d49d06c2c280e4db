#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# granshock paper's regime map runs in a forked child process beside the stages (src/paper/paper.cpp,
# RegimeMapRun; src/paper/regime_map.cpp). When a stage fails, the paper must stop the map and its runs, not leave them
# running or hang waiting for them: a continuum config with an unknown key fails stage 7 after
# the MD and DSMC stages (~25 s), by which time the map's MD sweep is running. Checked: exit 2
# within the timeout, the error names the key, the map had started (its log and sweep log exist)
# and did not finish (no regime.json), and no process of the map is left afterwards.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
cp -r "$SRC/configs" "$OUT/cfg"
sed -i 's/^\[continuum\]$/[continuum]\nbogus_key = 1/' "$OUT/cfg/paper/continuum.toml"
grep -q '^bogus_key = 1$' "$OUT/cfg/paper/continuum.toml"
set +e
timeout 300 "$GS" paper --configs "$OUT/cfg" --out "$OUT/p" --no-figures --quiet > "$OUT/log.txt" 2>&1
rc=$?
set -e
cat "$OUT/log.txt"
[ "$rc" -eq 2 ] || { echo "FAIL: granshock paper exited $rc (expected 2; 124 is a hang)"; exit 1; }
grep -q "continuum.bogus_key" "$OUT/log.txt" || { echo "FAIL: the error does not name the key"; exit 1; }
test -s "$OUT/p/regime.log" || { echo "FAIL: the regime map never started"; exit 1; }
test -e "$OUT/p/regime/sweep.log" || { echo "FAIL: the regime map's sweep never started"; exit 1; }
[ ! -e "$OUT/p/regime/regime.json" ] || { echo "FAIL: the regime map finished: nothing was stopped"; exit 1; }
sleep 1
# the map and its point processes are forks of the paper (no exec): any process still carrying the
# paper's command line is one of them
if pgrep -f -- "--out $OUT/p --no-figures" > "$OUT/left.txt"; then
  echo "FAIL: processes of the regime map are still running:"; ps -o pid,args -p "$(paste -sd, "$OUT/left.txt")"; exit 1
fi
echo "paper regime stop OK"
