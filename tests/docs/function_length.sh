#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# scripts/check-function-length.py on the repository (no function in src/ or apps/ over 120 lines
# without a '// long function:' reason), and on a synthetic tree where it must refuse a 130-line
# function, a 130-line member function defined in its class, and accept the same with the reason.
set -u
SRC=$1
OUT=$2
PY=/usr/bin/python3
CHECK="$SRC/scripts/check-function-length.py"
rm -rf "$OUT" && mkdir -p "$OUT"
"$PY" "$CHECK" "$SRC" || exit 1
body() { for i in $(seq 1 128); do echo "  x += $i;  // \"{ a brace in a string\" '{'"; done; }
mkdir -p "$OUT/long/src" "$OUT/member/src" "$OUT/ok/src"
{ echo "int f(int x) {"; body; echo "  return x;"; echo "}"; } > "$OUT/long/src/a.cpp"
{ echo "struct S {"; echo "  int g(int x) const {"; body; echo "    return x;"; echo "  }"; echo "};"; } > "$OUT/member/src/b.hpp"
{ echo "// long function: one flat table of values, split it and the table is gone"; echo "int f(int x) {"; body; echo "  return x;"; echo "}";
  echo "const int table[] = {"; for i in $(seq 1 130); do echo "  $i,"; done; echo "};"; } > "$OUT/ok/src/c.cpp"
for t in long member; do
  if "$PY" "$CHECK" "$OUT/$t" > "$OUT/$t.txt"; then echo "FAIL: the $t case passed"; cat "$OUT/$t.txt"; exit 1; fi
  grep -q "131 lines\|132 lines" "$OUT/$t.txt" || { echo "FAIL: the $t case did not name the length"; cat "$OUT/$t.txt"; exit 1; }
done
"$PY" "$CHECK" "$OUT/ok" > "$OUT/ok.txt" || { echo "FAIL: a reasoned long function (or a long initializer) was refused"; cat "$OUT/ok.txt"; exit 1; }
echo "function length check OK"
