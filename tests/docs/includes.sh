#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# scripts/check-includes.py on the repository (every include and link within src/modules.toml),
# and on a synthetic tree with the same table where core includes md, the continuum includes the
# wedge setup, track includes grains (allowed only by composing track -> fields -> grains,
# which the table does not do) and track's CMakeLists.txt links the continuum: each must be
# refused, named by file (and line), while dsmc -> md passes.
set -u
SRC=$1
OUT=$2
PY=/usr/bin/python3
CHECK="$SRC/scripts/check-includes.py"
rm -rf "$OUT" && mkdir -p "$OUT/src"
"$PY" "$CHECK" "$SRC" || exit 1
cp "$SRC/src/modules.toml" "$OUT/src/"
for d in $("$PY" -c "import tomllib,sys; print(' '.join(r['dir'] for r in tomllib.load(open(sys.argv[1],'rb')).values()))" "$SRC/src/modules.toml"); do
  mkdir -p "$OUT/$d"
done
printf '#include "core/io.hpp"\n#include "md/engine.hpp"\n' > "$OUT/src/core/bad.cpp"
printf '#include "core/io.hpp"\n\n#include "setups/wedge/wedge.hpp"\n' > "$OUT/src/continuum/bad.hpp"
printf '#include "fields/schema.hpp"\n#include "grains/kinetic_theory.hpp"\n' > "$OUT/src/track/composed.cpp"
printf 'add_library(granshock_track a.cpp)\ntarget_link_libraries(granshock_track PUBLIC granshock_core granshock_continuum)\n' > "$OUT/src/track/CMakeLists.txt"
printf '#include "md/engine.hpp"\n#include "core/io.hpp"\n' > "$OUT/src/dsmc/good.cpp"
if "$PY" "$CHECK" "$OUT" > "$OUT/out.txt"; then echo "FAIL: forbidden includes passed"; exit 1; fi
grep -q "src/core/bad.cpp:2: module 'core' includes 'md/'" "$OUT/out.txt" || { echo "FAIL: core -> md not named"; cat "$OUT/out.txt"; exit 1; }
grep -q "src/continuum/bad.hpp:3: module 'continuum' includes 'setups/'" "$OUT/out.txt" || { echo "FAIL: continuum -> setups not named"; cat "$OUT/out.txt"; exit 1; }
grep -q "src/track/composed.cpp:2: module 'track' includes 'grains/'" "$OUT/out.txt" || { echo "FAIL: a composed arrow was allowed"; cat "$OUT/out.txt"; exit 1; }
grep -q "src/track/CMakeLists.txt: module 'track' links granshock_continuum" "$OUT/out.txt" || { echo "FAIL: the link track -> continuum not named"; cat "$OUT/out.txt"; exit 1; }
if grep -q "dsmc/good.cpp" "$OUT/out.txt"; then echo "FAIL: an allowed include was refused"; cat "$OUT/out.txt"; exit 1; fi
echo "include check OK"
