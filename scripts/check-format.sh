#!/usr/bin/env bash
# Fails if any C++ file in the repository differs from .clang-format's style (clang-format 14),
# naming each file and its first differing lines; `make format` rewrites them. Run by `make test`.
set -uo pipefail
cd "$(dirname "$0")/.."
CF=$(command -v clang-format-14 || command -v clang-format || true)
[ -n "$CF" ] || { echo "check-format: clang-format not found (Debian: apt-get install clang-format)"; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
bad=0
for f in "${files[@]}"; do
  if ! "$CF" --dry-run -Werror "$f" > /dev/null 2>&1; then
    echo "check-format: $f is not formatted (first differences below; make format fixes it)"
    "$CF" "$f" | diff -u "$f" - | sed -n '3,14p'
    bad=$((bad + 1))
  fi
done
if [ "$bad" -gt 0 ]; then echo "check-format: $bad of ${#files[@]} files differ from .clang-format"; exit 1; fi
echo "check-format: all ${#files[@]} C++ files follow .clang-format"
