#!/usr/bin/env bash
# trajectory.h5 opens in MDAnalysis (Debian's python3-mdanalysis, H5MDReader): a periodic box run
# and a wedge run (a varying particle number, padded rows); positions, velocities, the box and the
# times equal granshock's own reader frame by frame, read with convert_units=False (the values
# are in reduced units, sigma and tau, named in granshock_unit; MDAnalysis converts only SI ones).
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" md "$SRC/configs/box.toml" --set particles.count=500 --set run.collisions_per_particle=inf \
  --set run.end_time=2 --set output.trajectory_interval=0.5 --quiet --out "$OUT/box" > /dev/null
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.2 --set run.warmup_time=0.2 \
  --set output.trajectory_interval=0.05 --quiet --out "$OUT/wedge" > /dev/null
PYTHONPATH="$SRC/python${PYTHONPATH:+:$PYTHONPATH}" /usr/bin/python3 - "$OUT" << 'PY'
import sys, warnings
import numpy as np
warnings.filterwarnings("ignore")
import MDAnalysis as mda
from MDAnalysis.coordinates.H5MD import H5MDReader
from granshock import io
out = sys.argv[1]
for run in ("box", "wedge"):
    path = f"{out}/{run}/trajectory.h5"
    ours = io.read_trajectory(path)
    # the interval as the config gave it (tau for the box, seconds for the wedge), and in seconds
    import h5py
    with h5py.File(path) as f:
        par = f["parameters"].attrs
        s_given = {"box": 0.5 * par["tau_s"], "wedge": 0.05}[run]
        assert abs(par["frame_interval_s"] - s_given) <= 1e-12 * s_given, (run, par["frame_interval_s"])
        assert abs(par["frame_interval_s"] - par["frame_interval_tau"] * par["tau_s"]) <= 1e-12 * s_given
    # the default (convert_units=True) finds no SI units and says to set convert_units=False
    try:
        H5MDReader(path)
        raise AssertionError("MDAnalysis converted reduced units")
    except ValueError as e:
        assert "readable units" in str(e), e
    r = H5MDReader(path, convert_units=False)
    T, N = ours["position"].shape[:2]
    assert r.n_frames == T and r.n_atoms == N, (r.n_frames, r.n_atoms, T, N)
    u = mda.Universe.empty(N, trajectory=True)
    u.load_new(path, format="H5MD", convert_units=False)
    assert len(u.trajectory) == T
    for k, ts in enumerate(u.trajectory):
        assert np.allclose(ts.time, ours["time"][k], rtol=1e-12, atol=0), (run, k)
        np.testing.assert_array_equal(ts.positions, ours["position"][k].astype(np.float32))
        np.testing.assert_array_equal(ts.velocities, ours["velocity"][k].astype(np.float32))
        assert np.allclose(ts.dimensions[:3], ours["box"]["edges"], rtol=1e-6), (ts.dimensions, ours["box"])
        assert np.allclose(ts.dimensions[3:], 90.0)
    print(f"{run}: {T} frames of {N} rows read by MDAnalysis {mda.__version__}, equal to granshock's reader")
PY
echo "mdanalysis OK"
