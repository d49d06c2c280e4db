#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Run a command and pass only if it exits with the expected status AND its output (stdout and
# stderr together) has a line matching the expected extended regular expression.
#   bash tests/cli/expect.sh EXIT_STATUS REGEX -- COMMAND [ARGS...]
# CTest's PASS_REGULAR_EXPRESSION alone would ignore the exit status: a script that printed its
# "OK" line and then failed, or a command that crashed after writing the expected message, would
# pass. This wrapper checks both; an empty REGEX checks the exit status alone.
set -u
if [[ $# -lt 4 || $3 != "--" ]]; then
  echo "usage: expect.sh EXIT_STATUS REGEX -- COMMAND [ARGS...]" >&2
  exit 2
fi
want=$1
regex=$2
shift 3
# every figure a test draws is checked for titles, colour bars and legends over the data, and
# for text below 8 pt (python/granshock/figure_check.py); a problem fails the figure script
export GRANSHOCK_FIGURE_CHECK=1
log=$(mktemp "${TMPDIR:-/tmp}/granshock-expect.XXXXXX")
trap 'rm -f "$log"' EXIT
"$@" 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
fail=0
if [[ $rc -ne $want ]]; then
  echo "expect.sh: FAILED: exit status $rc, expected $want: $*" >&2
  fail=1
fi
if [[ -n $regex ]] && ! grep -Eq -- "$regex" "$log"; then
  echo "expect.sh: FAILED: no output line matches /$regex/: $*" >&2
  fail=1
fi
if [[ $fail -eq 0 ]]; then
  echo "expect.sh: exit status $rc and /$regex/ as expected"
fi
exit $fail
