#!/usr/bin/env bash
# Build a libFuzzer target with clang (+ AddressSanitizer and UBSan) and run it for a bounded time
# from its seed corpus. Fails on any crash, leak, uncaught exception or sanitizer report.
#   frame:  the PNG/TIFF frame readers (corpus tests/data/fuzz)
#   config: the TOML config parser, --set overrides and the MD config reader (corpus
#           tests/data/fuzz-config: the shipped configs)
#   h5:     the fields.h5, raw-sum (merge), tracks.h5 and snapshot/checkpoint readers, from recipes
#           for well-formed HDF5 files with the wrong content (tests/fuzz/h5_fuzzer.cpp; corpus
#           tests/data/fuzz-h5)
# (the command line's options are fuzzed black-box by tests/fuzz/cli_fuzz.py, the Python module's
# arguments by python/tests/test_argument_fuzz.py)
set -euo pipefail
SRC=$1; BUILD=$2; OUT=$3; SECONDS_TO_RUN=${4:-20}; TARGET=${5:-frame}
CLANG=$(command -v clang++ || command -v clang++-14 || true)
if [ -z "$CLANG" ]; then echo "FAIL: clang++ not found (needed for the libFuzzer target)"; exit 1; fi
rm -rf "$OUT"; mkdir -p "$OUT/corpus"
FLAGS=(-std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I"$SRC/src" -I"$BUILD/generated")
case "$TARGET" in
  frame)
    cp "$SRC"/tests/data/fuzz/* "$OUT/corpus/"
    "$CLANG" "${FLAGS[@]}" "$SRC/tests/fuzz/frame_fuzzer.cpp" "$SRC/src/track/image.cpp" "$SRC/src/core/io.cpp" \
      "$SRC/src/core/resources.cpp" \
      -lpng -ltiff -lfmt -o "$OUT/fuzzer"
    MAXLEN=65536 ;;
  config)
    cp "$SRC"/tests/data/fuzz-config/* "$OUT/corpus/"
    "$CLANG" "${FLAGS[@]}" -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 "$SRC/tests/fuzz/config_fuzzer.cpp" \
      "$SRC/src/core/config.cpp" "$SRC/src/md/config.cpp" "$SRC/src/core/resources.cpp" \
      -ltomlplusplus -lfmt -o "$OUT/fuzzer"
    MAXLEN=8192 ;;
  h5)
    cp "$SRC"/tests/data/fuzz-h5/* "$OUT/corpus/"
    # the readers and what they depend on, instrumented (compiled in parallel)
    files=(core/h5.cpp core/io.cpp core/resources.cpp core/config.cpp core/progress.cpp core/run_dir.cpp fields/accumulator.cpp
           fields/analysis.cpp fields/merge.cpp fields/knudsen.cpp fields/shock.cpp md/state_io.cpp md/engine.cpp
           grains/contact_law.cpp md/prism.cpp grains/effective_restitution.cpp track/tracking.cpp track/detect.cpp
           track/gaussian_fit.cpp track/link.cpp track/image.cpp track/render.cpp grains/kinetic_theory.cpp)
    mkdir -p "$OUT/obj"
    HDF=$(pkg-config --cflags hdf5-serial 2> /dev/null || echo -I/usr/include/hdf5/serial)
    HDFL="$(pkg-config --libs hdf5-serial 2> /dev/null || echo "-L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5") -lhdf5_hl"
    objs=()
    for f in "${files[@]}"; do
      o="$OUT/obj/$(echo "$f" | tr / _).o"; objs+=("$o")
      "$CLANG" "${FLAGS[@]/-fsanitize=fuzzer,/-fsanitize=fuzzer-no-link,}" $HDF -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 \
        -c "$SRC/src/$f" -o "$o" &
      [ "$(jobs -r | wc -l)" -lt "${JOBS:-2}" ] || wait -n
    done
    wait
    "$CLANG" "${FLAGS[@]}" $HDF "$SRC/tests/fuzz/h5_fuzzer.cpp" "${objs[@]}" $HDFL -lpng -ltiff -ltomlplusplus -lfmt \
      -o "$OUT/fuzzer"
    MAXLEN=4096 ;;
  *) echo "FAIL: unknown fuzz target '$TARGET'"; exit 1 ;;
esac
"$OUT/fuzzer" -artifact_prefix="$OUT/" -max_total_time="$SECONDS_TO_RUN" -max_len=$MAXLEN -rss_limit_mb=2048 -timeout=10 \
  "$OUT/corpus" > "$OUT/fuzz.log" 2>&1 || { tail -40 "$OUT/fuzz.log"; echo "FAIL: fuzzer found a problem"; exit 1; }
runs=$(grep -o 'Done [0-9]* runs' "$OUT/fuzz.log" | grep -o '[0-9]*' || echo 0)
[ "$runs" -gt 0 ] || { tail -20 "$OUT/fuzz.log"; echo "FAIL: the fuzzer ran no inputs"; exit 1; }
if [ "$TARGET" = h5 ]; then
  # not vacuous: over the corpus the fuzzer grew, every reader accepted some files and refused others
  GRANSHOCK_FUZZ_TALLY=1 "$OUT/fuzzer" -runs=0 "$OUT/corpus" 2> "$OUT/tally.log" > /dev/null || true
  for k in 0 1 2; do
    for v in accepted refused; do
      c=$(grep -a -c "^tally kind=$k $v" "$OUT/tally.log" || true)
      [ "$c" -gt 0 ] || { echo "FAIL: no input of kind $k was $v (the recipes do not reach the readers)"; exit 1; }
      echo "kind $k $v: $c inputs"
    done
  done
fi
echo "fuzz OK ($TARGET): $runs inputs in ${SECONDS_TO_RUN} s without a crash"
