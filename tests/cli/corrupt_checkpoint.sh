#!/usr/bin/env bash
# A damaged checkpoint never resumes silently (31 of 40 random byte corruptions of
# checkpoint.h5 resumed, one with T = NaN). 40 single-bit flips at seeded random offsets: each
# resume must be refused (exit 2, naming the file) or, where the flipped bit is not read (the
# padding of the digest block), end bit for bit like the resume of the undamaged checkpoint. Then
# two bits of every byte of the digest's tag and value: each refused, naming the digest.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=1e9 --set run.end_time=2 \
  --set run.thermo_interval=0.1 --set run.checkpoint_interval=2 --quiet --out "$OUT/base" > /dev/null
rm "$OUT/base/summary.json"  # as if killed after its last checkpoint
cp -r "$OUT/base" "$OUT/clean"
"$GS" md --resume "$OUT/clean" --set run.end_time=3 --quiet > /dev/null
/usr/bin/python3 - "$GS" "$OUT" << 'PY'
import os, random, shutil, subprocess, sys
gs, out = sys.argv[1], sys.argv[2]
rng = random.Random(1983)
size = os.path.getsize(f"{out}/base/checkpoint.h5")
refused = identical = 0
for k in range(40):
    d = f"{out}/c{k}"
    shutil.copytree(f"{out}/base", d)
    data = bytearray(open(f"{d}/checkpoint.h5", "rb").read())
    pos = rng.randrange(size)
    data[pos] ^= 1 << rng.randrange(8)
    open(f"{d}/checkpoint.h5", "wb").write(data)
    r = subprocess.run([gs, "md", "--resume", d, "--set", "run.end_time=3", "--quiet"], capture_output=True, text=True,
                       timeout=60)
    if r.returncode == 2:
        assert "checkpoint.h5" in r.stderr, (pos, r.stderr)
        refused += 1
    elif r.returncode == 0:
        same = all(open(f"{out}/clean/{f}", "rb").read() == open(f"{d}/{f}", "rb").read()
                   for f in ("thermo.csv", "snapshot.h5"))
        assert same, f"a bit flip at byte {pos} of {size} resumed silently with another result"
        identical += 1
    else:
        raise AssertionError(f"bit flip at byte {pos}: exit {r.returncode}: {r.stderr[-300:]}")
    shutil.rmtree(d)
# the digest's own tag and value: a flip of any of their bits is damage too (a flipped tag byte was
# read as "no digest", which switched the check off)
head = open(f"{out}/base/checkpoint.h5", "rb").read(64)
end = head.index(b"\n")  # the tag, 16 hex digits, newline
assert head.startswith(b"granshock-") and end > 16, head[:40]
for pos in range(end):
    for bit in (0, 5):
        d = f"{out}/t{pos}"
        shutil.copytree(f"{out}/base", d)
        data = bytearray(open(f"{d}/checkpoint.h5", "rb").read())
        data[pos] ^= 1 << bit
        open(f"{d}/checkpoint.h5", "wb").write(data)
        r = subprocess.run([gs, "md", "--resume", d, "--set", "run.end_time=3", "--quiet"], capture_output=True,
                           text=True, timeout=60)
        assert r.returncode == 2 and "checkpoint.h5" in r.stderr and "digest" in r.stderr, \
            (pos, bit, r.returncode, r.stderr[-300:])
        shutil.rmtree(d)
print(f"corrupt checkpoints OK: {refused} refused, {identical} resumed identically (flipped bits not read); "
      f"{2 * end} flips of the digest's tag and value refused")
PY
