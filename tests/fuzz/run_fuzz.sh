#!/usr/bin/env bash
# Build a libFuzzer target with clang (+ AddressSanitizer and UBSan) and run it for a bounded time
# from its seed corpus. Fails on any crash, leak, uncaught exception or sanitizer report.
#   frame:  the PNG/TIFF frame readers (corpus tests/data/fuzz)
#   config: the TOML config parser, --set overrides and the MD config reader (corpus
#           tests/data/fuzz-config: the shipped configs)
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
      -lpng -ltiff -lfmt -o "$OUT/fuzzer"
    MAXLEN=65536 ;;
  config)
    cp "$SRC"/tests/data/fuzz-config/* "$OUT/corpus/"
    "$CLANG" "${FLAGS[@]}" -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 "$SRC/tests/fuzz/config_fuzzer.cpp" \
      "$SRC/src/core/config.cpp" "$SRC/src/md/config.cpp" "$SRC/src/core/resources.cpp" \
      -ltomlplusplus -lfmt -o "$OUT/fuzzer"
    MAXLEN=8192 ;;
  *) echo "FAIL: unknown fuzz target '$TARGET'"; exit 1 ;;
esac
"$OUT/fuzzer" -artifact_prefix="$OUT/" -max_total_time="$SECONDS_TO_RUN" -max_len=$MAXLEN -rss_limit_mb=2048 -timeout=10 \
  "$OUT/corpus" > "$OUT/fuzz.log" 2>&1 || { tail -40 "$OUT/fuzz.log"; echo "FAIL: fuzzer found a problem"; exit 1; }
runs=$(grep -o 'Done [0-9]* runs' "$OUT/fuzz.log" | grep -o '[0-9]*' || echo 0)
[ "$runs" -gt 0 ] || { tail -20 "$OUT/fuzz.log"; echo "FAIL: the fuzzer ran no inputs"; exit 1; }
echo "fuzz OK ($TARGET): $runs inputs in ${SECONDS_TO_RUN} s without a crash"
