#!/usr/bin/env bash
# Makes `import granshock` work from any directory with Debian's /usr/bin/python3: a granshock.pth
# naming this checkout's python/ directory in the interpreter's site directory.
#
#   install-python-path.sh           (make build) writes it when there is none, when it already
#                                    names this checkout, or when the checkout it names is gone;
#                                    a granshock.pth of another live checkout is left as it is and
#                                    said (with two checkouts the last one built used to win,
#                                    silently)
#   install-python-path.sh --claim   (make develop) makes it this checkout's, saying what it named
#
# Needs write access there (root, as the README's commands run); otherwise says what to set.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CLAIM=0; [ "${1:-}" = "--claim" ] && CLAIM=1
SITE=$(/usr/bin/python3 -c "import site; print(site.getsitepackages()[0])")
PTH="$SITE/granshock.pth"
if ! { mkdir -p "$SITE" 2>/dev/null && [ -w "$SITE" ]; }; then
  echo "[python] $SITE is not writable: use PYTHONPATH=$ROOT/python /usr/bin/python3"
  exit 0
fi
OLD=""; [ -f "$PTH" ] && OLD=$(head -n 1 "$PTH")
if [ "$CLAIM" = 0 ] && [ -n "$OLD" ] && [ "$OLD" != "$ROOT/python" ] && [ -f "$OLD/granshock/__init__.py" ]; then
  echo "[python] import granshock gives $OLD ($PTH: another checkout, or an installed granshock); left as it is:"
  echo "[python]   'make develop' here makes it this checkout's, or use PYTHONPATH=$ROOT/python"
  exit 0
fi
echo "$ROOT/python" > "$PTH.tmp" && mv "$PTH.tmp" "$PTH"
if [ -n "$OLD" ] && [ "$OLD" != "$ROOT/python" ]; then
  echo "[python] import granshock: $PTH -> $ROOT/python (it named $OLD)"
else
  echo "[python] import granshock: $PTH -> $ROOT/python"
fi
