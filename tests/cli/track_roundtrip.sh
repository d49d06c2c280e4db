#!/usr/bin/env bash
# Issue #8 acceptance: MD -> render -> track -> fields, against the truth and against the MD's own
# fields of the same frames.
#  1. Paper optics (12 px per sigma, 1024 x 1024, 16-bit, default noise), 40 frames: positions
#     <= 0.005 sigma rms, velocities <= 2 % of the mean speed, >= 99 % detected (touching pairs
#     included), >= 99 % of the tracks followed whole.
#  2. Round trip, 500 frames of a 512 x 512 view across the shock: rms difference of ux, uy and
#     area fraction <= 2 % in the bulk (granshock compare), bins 1 sigma, the view's interior.
#  3. Bad input: frames of different sizes, an empty directory, a truncated file.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
PY=/usr/bin/python3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.5 --quiet --out "$OUT/md" > /dev/null
# 1
# frames 0.8 ms apart, tracked without --frame-interval: the interval travels in each PNG's text
# chunks (a wrong --frame-interval used to scale every velocity silently; eval.json's velocity
# error below would be 25 % with a 1 ms interval)
"$GS" render "$OUT/md" --frames 40 --frame-interval 0.0008 --out "$OUT/frames" --quiet > /dev/null
"$GS" track "$OUT/frames" --config "$OUT/frames/calibration.toml" --quiet --out "$OUT/track" > "$OUT/track.log"
$PY -c "import h5py, sys; v = h5py.File(sys.argv[1]).attrs['frame_interval_s']; assert v == 0.0008, v" "$OUT/track/tracks.h5"
rc=0; "$GS" track "$OUT/frames" --frame-interval 0.001 --config "$OUT/frames/calibration.toml" --quiet \
  --out "$OUT/track-wrong" > /dev/null 2> "$OUT/err-dt.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "0.001 s, but the frames record 0.0008 s" "$OUT/err-dt.txt" || {
  echo "FAIL: a contradicted frame interval gave exit $rc:"; cat "$OUT/err-dt.txt"; exit 1; }
# the [detect] and [link] keys carry trackpy's names; the old ones are refused naming the new
for kv in "detect.min_mass=5:minmass" "link.search_radius=5:search_range" "detect.smoothing=5:smoothing_size" \
          "link.first_radius=9:first_range"; do
  rc=0; "$GS" track "$OUT/frames" --config "$OUT/frames/calibration.toml" --set "${kv%%:*}" --quiet \
    --out "$OUT/track-old-key" > /dev/null 2> "$OUT/err-key.txt" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "'${kv##*:}'" "$OUT/err-key.txt" && grep -q "renamed" "$OUT/err-key.txt" || {
    echo "FAIL: the old key ${kv%%:*} gave exit $rc:"; cat "$OUT/err-key.txt"; exit 1; }
done
# frames that record none (saved again by PIL, which keeps no text): --frame-interval is required
mkdir -p "$OUT/plain"
$PY -c "from PIL import Image; import sys; im = Image.open(sys.argv[1]); assert 'granshock:frame_interval_s' in im.info, im.info; im.save(sys.argv[2])" \
  "$OUT/frames/frame_000000.png" "$OUT/plain/a.png"
rc=0; "$GS" track "$OUT/plain/a.png" --pixel-size 0.1 --quiet --out "$OUT/track-plain" > /dev/null 2> "$OUT/err-dt2.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "frame-interval: required" "$OUT/err-dt2.txt" || {
  echo "FAIL: frames without an interval gave exit $rc:"; cat "$OUT/err-dt2.txt"; exit 1; }
$PY "$SRC/python/granshock/track_eval.py" "$OUT/frames/truth.h5" "$OUT/track/tracks.h5" --out "$OUT/eval.json" > /dev/null
# 2
"$GS" render "$OUT/md" --frames 500 --set camera.width=512 --set camera.height=512 --set "camera.center=[-30.0, -45.0, 0.0]" \
  --out "$OUT/frames2" --quiet > /dev/null
"$GS" track "$OUT/frames2" --frame-interval 0.001 --config "$OUT/frames2/calibration.toml" --quiet --out "$OUT/track2" > /dev/null
"$GS" fields "$OUT/track2/tracks.h5" --extent -50,-10,-65,-25 --out "$OUT/fields2" > /dev/null
"$GS" compare "$OUT/frames2/md/fields.h5" "$OUT/fields2/fields.h5" --region bulk --output "$OUT/compare2.json" > /dev/null
# shock analysis of tracked fields, which have no Mach number (it segfaulted): the
# in-plane ideal-gas Mach number is used and labelled; the side the camera did not see is null
"$GS" fields "$OUT/track2/tracks.h5" --extent -50,-10,-65,-25 --wedge-from "$OUT/frames2/md/config.effective.toml" \
  --out "$OUT/fields3" > /dev/null
"$GS" shock "$OUT/fields3/fields.h5" --output "$OUT/shock3.json" > /dev/null
grep -q '"mach_definition": "mach_ideal from T_inplane' "$OUT/shock3.json"
grep -q '"angle_right_deg": null' "$OUT/shock3.json"
# a negative gap or a NaN bin is refused (negative volume fractions were written)
for bad in "--gap -1" "--bin nan"; do
  rc=0; "$GS" fields "$OUT/track2/tracks.h5" $bad --out "$OUT/bad-fields" 2> "$OUT/err-fields.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: fields $bad exited $rc"; exit 1; }
  grep -q "expected a positive size" "$OUT/err-fields.txt"
done
# a crafted tracks file (a frame number of 2^62 made fields loop for ever; a NaN
# position poisoned the grid's extent) is refused naming the dataset and the row, in bounded time
for craft in "frame:2**62" "frame:-1" "x:float('nan')"; do
  cp "$OUT/track2/tracks.h5" "$OUT/crafted.h5"
  $PY - "$OUT/crafted.h5" "$craft" <<'PY'
import h5py, sys
name, value = sys.argv[2].split(":")
with h5py.File(sys.argv[1], "r+") as f:
    d = f[name][()]
    d[len(d) // 2] = eval(value)
    f[name][...] = d
PY
  rc=0; timeout 60 "$GS" fields "$OUT/crafted.h5" --out "$OUT/bad-fields" 2> "$OUT/err-crafted.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: fields on a tracks file with $craft exited $rc"; cat "$OUT/err-crafted.txt"; exit 1; }
  grep -q "dataset '${craft%%:*}', row" "$OUT/err-crafted.txt" || { echo "FAIL: $craft:"; cat "$OUT/err-crafted.txt"; exit 1; }
done
# 3
"$GS" render "$OUT/md" --frames 2 --set camera.width=256 --set camera.height=256 --out "$OUT/small" --quiet > /dev/null
if "$GS" track "$OUT/frames/frame_000000.png" "$OUT/small/frame_000000.png" --pixel-size 0.1 \
     --out "$OUT/bad" 2> "$OUT/err1.txt"; then echo "FAIL: frames of different sizes accepted"; exit 1; fi
grep -q "all frames must have one size" "$OUT/err1.txt"
# without --pixel-size or a [calibration], tracking works in pixels, as trackpy does: x, y are
# the pixel positions from the origin (y up), nothing in metres, and fields refuses such tracks
"$GS" track "$OUT/small" --frame-interval 0.001 --quiet --out "$OUT/track-px" > /dev/null
$PY - "$OUT/track-px/tracks.h5" <<'PY'
import h5py, numpy as np, sys
with h5py.File(sys.argv[1]) as f:
    assert f.attrs["calibrated"] == 0 and np.isnan(f.attrs["sigma_m"]), dict(f.attrs)
    assert f["x"].attrs["units"] in (b"px", "px") and f["vx"].attrs["units"] in (b"px/s", "px/s")
    x, y, xp, yp = (f[k][()] for k in ("x", "y", "x_px", "y_px"))
    assert len(x) > 0 and np.allclose(x, xp, rtol=0, atol=1e-9) and np.allclose(y, -yp, rtol=0, atol=1e-9)
    assert np.all(np.isnan(f["x_m"][()]))
PY
rc=0; "$GS" fields "$OUT/track-px/tracks.h5" --out "$OUT/bad-fields" 2> "$OUT/err-px.txt" || rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: fields on pixel tracks exited $rc"; exit 1; }
grep -q "the tracks are in pixels" "$OUT/err-px.txt"
# strict numeric options: trailing garbage and an infinite frame interval are refused
for bad in "--frame-interval 0.001 --origin-px 1051.5,91.5xyz" "--frame-interval inf"; do
  rc=0
  "$GS" track "$OUT/frames" --pixel-size 0.1 $bad --out "$OUT/bad" > /dev/null 2> "$OUT/err4.txt" || rc=$?
  [ "$rc" -eq 2 ] || { echo "FAIL: track $bad exited $rc"; exit 1; }
  opt=${bad% *}; opt=${opt##* }
  grep -q -- "$opt: expected" "$OUT/err4.txt" || { echo "FAIL: track $bad:"; cat "$OUT/err4.txt"; exit 1; }
done
mkdir -p "$OUT/empty"
if "$GS" track "$OUT/empty" --frame-interval 0.001 --pixel-size 0.1 --out "$OUT/bad" 2> "$OUT/err2.txt"; then
  echo "FAIL: empty directory accepted"; exit 1; fi
grep -q "holds no .png" "$OUT/err2.txt"
head -c 3000 "$OUT/frames/frame_000001.png" > "$OUT/cut.png"
if "$GS" track "$OUT/cut.png" --frame-interval 0.001 --pixel-size 0.1 --out "$OUT/bad" 2> "$OUT/err3.txt"; then
  echo "FAIL: truncated frame accepted"; exit 1; fi
grep -q "cut.png" "$OUT/err3.txt"
$PY - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
e = json.load(open(f"{out}/eval.json"))
c = json.load(open(f"{out}/compare2.json"))["fields"]
print(json.dumps(e, indent=1))
assert e["position_rms_error_sigma"] <= 0.005, e
assert e["velocity_rms_error_relative"] <= 0.02, e
assert e["detected_fraction"] >= 0.99, e
assert e["close_pairs_detected_fraction"] >= 0.99 or e["close_pairs_scored"] == 0, e
assert e["tracks_whole_fraction"] >= 0.99, e
for k in ("ux", "uy", "area_fraction"):
    assert c[k]["rms_relative"] <= 0.02, (k, c[k])
    assert c[k]["bins"] > 1000, (k, c[k])
print("track round trip OK: position {:.4f} sigma, velocity {:.2%}, detected {:.2%}, whole {:.2%}; "
      "round trip ux {:.2%}, uy {:.2%}, area fraction {:.2%}".format(
          e["position_rms_error_sigma"], e["velocity_rms_error_relative"], e["detected_fraction"],
          e["tracks_whole_fraction"], c["ux"]["rms_relative"], c["uy"]["rms_relative"], c["area_fraction"]["rms_relative"]))
PY
