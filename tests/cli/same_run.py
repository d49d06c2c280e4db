#!/usr/bin/python3
"""Two run directories hold the same run: every dataset of snapshot.h5 and fields.h5 (NaN equal to
NaN), thermo.csv, and the numeric physics entries of summary.json (wall-clock ones skipped).
Shared by the kill campaign and the resume-at-the-end test.

    /usr/bin/python3 tests/cli/same_run.py REF RUN WHAT    (WHAT names the case in a failure)
"""
import json
import os
import sys

import h5py
import numpy as np

SKIP = ("second", "wall", "elapsed", "per_s", "rate_events", "git", "resumed", "threads")


def same_run(ref, run, what):
    for f in ("snapshot.h5", "fields.h5"):
        if not os.path.exists(f"{ref}/{f}"):
            continue
        a, b = h5py.File(f"{ref}/{f}"), h5py.File(f"{run}/{f}")

        def cmp(name, obj):
            if isinstance(obj, h5py.Dataset):
                x, y = obj[()], b[name][()]
                same = np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else np.array_equal(x, y)
                assert same, f"{f}:{name} differs {what}"
        a.visititems(cmp)
    if os.path.exists(f"{ref}/thermo.csv"):
        assert open(f"{ref}/thermo.csv").read() == open(f"{run}/thermo.csv").read(), f"thermo.csv differs {what}"
    sa, sb = json.load(open(f"{ref}/summary.json")), json.load(open(f"{run}/summary.json"))
    # the event counts must agree too (events_total was one short per resume)
    for k, v in sa.items():
        if isinstance(v, (int, float)) and not any(s in k for s in SKIP):
            assert k in sb and (v == sb[k] or (v != v and sb[k] != sb[k])), f"summary {k}: {v} vs {sb.get(k)} {what}"


if __name__ == "__main__":
    same_run(sys.argv[1], sys.argv[2], sys.argv[3])
