#!/usr/bin/env bash
# The citation check (tests/docs/citations.py) on the repository, and on a synthetic tree with one
# bad reference of each kind, which it must refuse (a check that cannot fail proves nothing).
set -euo pipefail
SRC=$1; OUT=$2
/usr/bin/python3 "$SRC/tests/docs/citations.py" "$SRC"
rm -rf "$OUT"; mkdir -p "$OUT/docs" "$OUT/src"
printf '# T\n\n## 1. One\n\n### 1.2 Two\n' > "$OUT/docs/theory.md"
# (the bad names are assembled at run time: this file must not cite them itself)
MD=md
for bad in "see docs/theory.$MD 1.3" "see docs/theory.$MD 2" "see docs/absent.$MD" "as phys""ics.$MD says"; do
  printf '// fine: docs/theory.md 1.2 and docs/theory.md 1\n// %s\n' "$bad" > "$OUT/src/x.cpp"
  /usr/bin/python3 "$SRC/tests/docs/citations.py" "$OUT" --expect-failure > "$OUT/log.txt" || {
    echo "FAIL: the citation check accepted '$bad'"; cat "$OUT/log.txt"; exit 1; }
done
printf '// fine: docs/theory.md 1.2 and docs/theory.md 1\n' > "$OUT/src/x.cpp"
/usr/bin/python3 "$SRC/tests/docs/citations.py" "$OUT" > /dev/null || { echo "FAIL: a good tree refused"; exit 1; }
echo "citations OK"
