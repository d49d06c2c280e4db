#!/usr/bin/env bash
# Build the frame-reader fuzz target with clang's libFuzzer (+ AddressSanitizer) and run it for a
# bounded time from the seed corpus in tests/data/fuzz. Fails on any crash, leak or sanitizer report.
set -euo pipefail
SRC=$1; BUILD=$2; OUT=$3; SECONDS_TO_RUN=${4:-20}
CLANG=$(command -v clang++ || command -v clang++-14 || true)
if [ -z "$CLANG" ]; then echo "FAIL: clang++ not found (needed for the libFuzzer target)"; exit 1; fi
rm -rf "$OUT"; mkdir -p "$OUT/corpus"
cp "$SRC"/tests/data/fuzz/* "$OUT/corpus/"
"$CLANG" -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$SRC/src" -I"$BUILD/generated" \
  "$SRC/tests/fuzz/frame_fuzzer.cpp" "$SRC/src/track/image.cpp" "$SRC/src/core/io.cpp" \
  -lpng -ltiff -lfmt -o "$OUT/frame_fuzzer"
"$OUT/frame_fuzzer" -artifact_prefix="$OUT/" -max_total_time="$SECONDS_TO_RUN" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
  "$OUT/corpus" > "$OUT/fuzz.log" 2>&1 || { tail -40 "$OUT/fuzz.log"; echo "FAIL: fuzzer found a problem"; exit 1; }
runs=$(grep -o 'Done [0-9]* runs' "$OUT/fuzz.log" | grep -o '[0-9]*' || echo 0)
echo "fuzz OK: $runs inputs in ${SECONDS_TO_RUN} s without a crash"
