#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The tracking module's test binary (linked against granshock_track alone) maps no PETSc and no
# MPI library (issue 34: tracking and fields no longer reach the continuum). The PETSc plugin is
# the positive control: ldd must show PETSc there, so a broken ldd or pattern cannot pass.
# Then the tracking tests themselves run from that binary.
set -u
TRACK=$1
PLUGIN=$2
pat='libpetsc|libmpi'
ldd "$PLUGIN" > /tmp/links.$$ 2>&1 || { echo "FAIL: ldd $PLUGIN failed"; cat /tmp/links.$$; exit 1; }
grep -Eq "$pat" /tmp/links.$$ || { echo "FAIL: the control $PLUGIN shows no PETSc/MPI under ldd"; exit 1; }
ldd "$TRACK" > /tmp/links.$$ 2>&1 || { echo "FAIL: ldd $TRACK failed"; cat /tmp/links.$$; exit 1; }
if grep -E "$pat" /tmp/links.$$; then echo "FAIL: $TRACK maps PETSc or MPI"; rm -f /tmp/links.$$; exit 1; fi
rm -f /tmp/links.$$
"$TRACK" --gtest_brief=1 || { echo "FAIL: the tracking tests failed"; exit 1; }
echo "link check OK"
