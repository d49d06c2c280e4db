#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# scripts/check-includes.py on the repository (every include within docs/architecture.md's module
# dependencies), and on a synthetic tree with the same table where core includes md and the
# continuum includes wedge: both must be refused, named by file and line.
set -u
SRC=$1
OUT=$2
PY=/usr/bin/python3
CHECK="$SRC/scripts/check-includes.py"
rm -rf "$OUT" && mkdir -p "$OUT/docs"
"$PY" "$CHECK" "$SRC" || exit 1
cp "$SRC/docs/architecture.md" "$OUT/docs/"
for m in core md dsmc fields continuum wedge parallel track; do mkdir -p "$OUT/src/$m"; done
mkdir -p "$OUT/apps/granshock"
printf '#include "core/io.hpp"\n#include "md/engine.hpp"\n' > "$OUT/src/core/bad.cpp"
printf '#include "core/io.hpp"\n\n#include "wedge/wedge.hpp"\n' > "$OUT/src/continuum/bad.hpp"
printf '#include "md/engine.hpp"\n#include "core/io.hpp"\n' > "$OUT/src/dsmc/good.cpp"
if "$PY" "$CHECK" "$OUT" > "$OUT/out.txt"; then echo "FAIL: forbidden includes passed"; exit 1; fi
grep -q "src/core/bad.cpp:2: module 'core' includes 'md/'" "$OUT/out.txt" || { echo "FAIL: core -> md not named"; cat "$OUT/out.txt"; exit 1; }
grep -q "src/continuum/bad.hpp:3: module 'continuum' includes 'wedge/'" "$OUT/out.txt" || { echo "FAIL: continuum -> wedge not named"; cat "$OUT/out.txt"; exit 1; }
if grep -q "dsmc/good.cpp" "$OUT/out.txt"; then echo "FAIL: an allowed include was refused"; cat "$OUT/out.txt"; exit 1; fi
echo "include check OK"
