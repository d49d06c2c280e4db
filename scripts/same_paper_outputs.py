#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Are two `granshock paper` output trees the same run? For refactors that must not change results.

    /usr/bin/python3 scripts/same_paper_outputs.py OLD_DIR NEW_DIR

Compares report.json (every value, timings, versions and paths aside) and, for every .h5 file in
OLD_DIR, every dataset of the same file in NEW_DIR bit for bit (NaN equal to NaN; attributes are
not compared: they hold paths and commit ids). Prints each difference; exit 0 when there is none,
1 otherwise, 2 on a missing directory.
"""
import json
import os
import sys

import h5py
import numpy as np

SKIP = ("time_s", "wall_s", "seconds", "timing", "git", "version", "path", "dir", "command",
        "date", "elapsed", "file", "host")


def skipped(key):
    k = key.lower()
    return any(s in k for s in SKIP) or k in ("out", "output", "started")


def diff_json(a, b, where, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if skipped(k):
                continue
            if k not in a or k not in b:
                out.append(f"{where}/{k}: only in {'new' if k not in a else 'old'}")
            else:
                diff_json(a[k], b[k], f"{where}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: {len(a)} items against {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            diff_json(x, y, f"{where}[{i}]", out)
    elif a != b and not (isinstance(a, float) and isinstance(b, float) and a != a and b != b):
        out.append(f"{where}: {a!r} against {b!r}")


def diff_h5(pa, pb, out):
    with h5py.File(pa, "r") as fa, h5py.File(pb, "r") as fb:
        names = []
        fa.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for n in names:
            if n not in fb:
                out.append(f"{pb}: no dataset {n}")
                continue
            x, y = fa[n][()], fb[n][()]
            if isinstance(x, np.ndarray) and x.dtype.kind == "f":
                same = x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
            else:
                same = np.array_equal(np.asarray(x), np.asarray(y))
            if not same:
                out.append(f"{pb}: dataset {n} differs")


def main():
    if len(sys.argv) != 3 or not all(os.path.isdir(d) for d in sys.argv[1:]):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    old, new = sys.argv[1:]
    out = []
    ja, jb = (json.load(open(os.path.join(d, "report.json"))) for d in (old, new))
    diff_json(ja, jb, "report.json", out)
    n = 0
    for root, _, files in os.walk(old):
        for f in sorted(files):
            if f.endswith(".h5"):
                pa = os.path.join(root, f)
                pb = os.path.join(new, os.path.relpath(pa, old))
                n += 1
                if not os.path.exists(pb):
                    out.append(f"{pb}: missing")
                else:
                    diff_h5(pa, pb, out)
    for line in out:
        print(line)
    print(f"same_paper_outputs: {n} HDF5 files and report.json compared; {len(out)} differences")
    return 1 if out else 0


if __name__ == "__main__":
    sys.exit(main())
