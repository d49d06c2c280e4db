#!/usr/bin/env bash
# docs/formats.md "Bringing your own data" as it stands: its Python block writes mine.h5 and its
# shell block runs compare and shock on it (issue 35 item 7: the documented minimal file failed
# both with "no Mach number and no T_inplane"). The shock found must be the 30-degree front the
# example draws, within one bin's slope on the fitted rows (4 sigma over 50 sigma: 4.6 deg; found
# 30.69), and the Python calls must give the same numbers as the CLI.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"; cd "$OUT"
/usr/bin/python3 - "$SRC/docs/formats.md" << 'PY'
import re, sys
text = open(sys.argv[1]).read()
part = text[text.index("### Bringing your own data"):]
part = part[:part.index("\n### ", 1)]
blocks = re.findall(r"```(python|sh)\n(.*?)```", part, re.S)
assert [b[0] for b in blocks] == ["python", "sh"], [b[0] for b in blocks]
open("mine.py", "w").write(blocks[0][1])
open("run.sh", "w").write(blocks[1][1])
PY
/usr/bin/python3 mine.py
PATH="$(dirname "$GS"):$PATH" bash -euo pipefail run.sh > run.log
cat run.log
/usr/bin/python3 - << 'PY'
import json, h5py
import granshock
c = json.load(open("cmp.json")); s = json.load(open("shock.json"))
for f in ("volume_fraction", "ux", "uy", "T"):
    assert c["fields"][f]["rms_relative"] == 0.0 and c["fields"][f]["bins"] == 40 * 42, (f, c["fields"][f])
for side in ("angle_left_deg", "angle_right_deg"):
    assert abs(s[side] - 30.0) < 4.6, s[side]
assert s["mach_definition"].startswith("mach_ideal from T"), s["mach_definition"]
# density jump as drawn: 0.15 / 0.05 within the bins the front cuts
assert 2.5 < s["density_ratio"] <= 3.0, s["density_ratio"]
# the same from Python, and the wedge given when the file records none
p = granshock.shock("mine.h5")
assert p["angle_left_deg"] == s["angle_left_deg"] and p["density_ratio"] == s["density_ratio"]
with h5py.File("mine.h5", "a") as f:
    del f.attrs["config"]
q = granshock.shock("mine.h5", wedge=(100, 15, 0))
assert q["angle_right_deg"] == s["angle_right_deg"], (q["angle_right_deg"], s["angle_right_deg"])
d = granshock.compare("mine.h5", "mine.h5", region="window", wedge=(100, 15, 0))
assert d["fields"]["uy"]["rms_relative"] == 0.0 and 0 < d["fields"]["uy"]["bins"] < 40 * 42
for bad, match in (((100, 90, 0), "HEIGHT,HALF_ANGLE_DEG,APEX_X"), ((100, 15), "HEIGHT,HALF_ANGLE_DEG")):
    try:
        granshock.shock("mine.h5", wedge=bad)
        raise SystemExit(f"wedge={bad} accepted")
    except ValueError as e:
        assert match in str(e), e
try:
    granshock.compare("mine.h5", "mine.h5", region="window")
    raise SystemExit("a window without a wedge accepted")
except ValueError as e:
    assert "wedge" in str(e), e
# a T in other units than the velocity's squared: refused, naming both
with h5py.File("mine.h5", "a") as f:
    f["T"].attrs["units"] = "K"
try:
    granshock.shock("mine.h5", wedge=(100, 15, 0))
    raise SystemExit("T in K accepted")
except OSError as e:
    assert "'m^2/s^2' was expected, found 'K'" in str(e), e
PY
echo "formats example OK"
