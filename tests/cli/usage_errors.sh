#!/usr/bin/env bash
# Usage errors are bad input like any other: one line with the
# "granshock: error:" prefix and exit status 2 — an unknown command is named with the list of
# commands, an unknown flag is named; --set no longer swallows the config positional after it; a
# sweep none of whose points finished exits 2; a mistyped option names the nearest one; -o is
# --out. --help and --version still exit 0.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
expect2() {
  local rc=0; "$@" > "$OUT/stdout.txt" 2> "$OUT/err.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: exit $rc (expected 2): $*"; cat "$OUT/err.txt"; exit 1; }
  grep -q "^granshock: error: " "$OUT/err.txt" || { echo "FAIL: no error prefix: $*"; cat "$OUT/err.txt"; exit 1; }
}
expect2 "$GS" frobnicate
grep -q "unknown command 'frobnicate'; the commands are md, " "$OUT/err.txt"
expect2 "$GS" md --no-such-flag "$SRC/configs/box.toml" --out "$OUT/x"
grep -q -- "--no-such-flag" "$OUT/err.txt"
expect2 "$GS"
"$GS" --help > /dev/null
"$GS" md --help > /dev/null
"$GS" --version | grep -q "^granshock "
# --set before the positional config
"$GS" md --set run.end_time=0.2 "$SRC/configs/box.toml" --set particles.count=108 --quiet --out "$OUT/box" > /dev/null
grep -q '"particles": 108' "$OUT/box/summary.json"
# --out naming an existing file (an internal error, exit 3)
touch "$OUT/a-file"
expect2 "$GS" md "$SRC/configs/box.toml" --set particles.count=108 --set run.end_time=0.1 --quiet --out "$OUT/a-file"
grep -q "a-file" "$OUT/err.txt"
# a directory as the config (it was read as an empty file)
expect2 "$GS" md "$SRC/configs" --out "$OUT/dir"
grep -q "is a directory" "$OUT/err.txt"
# a sweep that produced nothing
expect2 "$GS" sweep "$SRC/configs/paper/wedge.toml" --param collision.restitution=1.5,2 --quiet --out "$OUT/sweep"
grep -q "none of the 2 points finished" "$OUT/err.txt"
# a mistyped option names the nearest one the command has (CLI11 said only "not expected")
expect2 "$GS" md "$SRC/configs/box.toml" --ouput "$OUT/typo"
grep -q "did you mean '--out'?" "$OUT/err.txt" || { echo "FAIL: no suggestion:"; cat "$OUT/err.txt"; exit 1; }
expect2 "$GS" compare a.h5 b.h5 --kn-mx 0.1 -o "$OUT/c.json"
grep -q "did you mean '--kn-max'?" "$OUT/err.txt" || { echo "FAIL: no suggestion:"; cat "$OUT/err.txt"; exit 1; }
# the file commands take --output FILE (--out, the older spelling, still works and is not in --help)
"$GS" shock --help > "$OUT/help.txt"
grep -q -- "-o,--output" "$OUT/help.txt" && ! grep -q -- "--out " "$OUT/help.txt" || {
  echo "FAIL: shock --help:"; cat "$OUT/help.txt"; exit 1; }
grep -q -- "--rows FLOAT=-70" "$OUT/help.txt" || { echo "FAIL: no default in shock --help"; exit 1; }
expect2 "$GS" compare a.h5 b.h5
grep -q -- "--output: required" "$OUT/err.txt" || { echo "FAIL: compare without --output:"; cat "$OUT/err.txt"; exit 1; }
# -o is --out for every command
"$GS" md "$SRC/configs/box.toml" --set particles.count=108 --set run.end_time=0.1 --quiet -o "$OUT/short" > /dev/null
test -f "$OUT/short/summary.json"
echo "usage errors OK"
