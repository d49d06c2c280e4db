#!/usr/bin/env bash
# The citation check (tests/docs/citations.py) on the repository, and on a synthetic tree with one
# bad reference of each kind, which it must refuse (a check that cannot fail proves nothing).
set -euo pipefail
SRC=$1; OUT=$2
/usr/bin/python3 "$SRC/tests/docs/citations.py" "$SRC"
rm -rf "$OUT"; mkdir -p "$OUT/docs" "$OUT/src"
printf '# T\n\n## 1. One\n\n### 1.2 Two\n' > "$OUT/docs/theory.md"
for bad in "see docs/theory.md 1.3" "see docs/theory.md 2" "see docs/missing.md" "as physics.md says"; do
  printf '// fine: docs/theory.md 1.2 and docs/theory.md 1\n// %s\n' "$bad" > "$OUT/src/x.cpp"
  /usr/bin/python3 "$SRC/tests/docs/citations.py" "$OUT" --expect-failure > "$OUT/log.txt" || {
    echo "FAIL: the citation check accepted '$bad'"; cat "$OUT/log.txt"; exit 1; }
done
printf '// fine: docs/theory.md 1.2 and docs/theory.md 1\n' > "$OUT/src/x.cpp"
/usr/bin/python3 "$SRC/tests/docs/citations.py" "$OUT" > /dev/null || { echo "FAIL: a good tree refused"; exit 1; }
echo "citations OK"
