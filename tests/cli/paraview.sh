#!/usr/bin/env bash
# fields.xdmf in ParaView's default reader (OpenDataFile picks Xdmf3ReaderS): every field a cell
# array of the grid's nx x ny cells (a slab one cell deep), the velocity a 3-component cell vector
# equal to (ux, uy, uz) of fields.h5, the grid's bounds the bins' faces (not edge-on); no HDF5-DIAG
# noise on stderr. Skipped (exit 0, "skipped" printed) where pvbatch is not installed.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
PV=$(command -v pvpython || command -v pvbatch || command -v pvbatch3.11 || true)
if [ -z "$PV" ]; then echo "paraview: pvpython/pvbatch not installed, skipped"; echo "paraview OK"; exit 0; fi
"$GS" md "$SRC/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.3 --set run.warmup_time=0.3 \
  --quiet --out "$OUT/wedge" > /dev/null
cat > "$OUT/read.py" << 'PY'
import sys
from paraview.simple import OpenDataFile, UpdatePipeline, servermanager
src = OpenDataFile(sys.argv[1])
print("reader", src.GetXMLName())
UpdatePipeline(proxy=src)
data = servermanager.Fetch(src)
if data.IsA("vtkMultiBlockDataSet"):
    data = data.GetBlock(0)
cd = data.GetCellData()
names = [cd.GetArrayName(k) for k in range(cd.GetNumberOfArrays())]
v = cd.GetArray("velocity")
print("cells", data.GetNumberOfCells(), "arrays", len(names), "velocity", v is not None and v.GetNumberOfComponents())
print("bounds", " ".join(f"{b:.6g}" for b in data.GetBounds()))
import numpy as np
from vtk.util.numpy_support import vtk_to_numpy
np.save(sys.argv[2], vtk_to_numpy(v))
np.save(sys.argv[3], vtk_to_numpy(cd.GetArray("ux")))
PY
"$PV" --force-offscreen-rendering "$OUT/read.py" "$OUT/wedge/fields.xdmf" "$OUT/vel.npy" "$OUT/ux.npy" > "$OUT/pv.txt" 2> "$OUT/pv.err" || { cat "$OUT/pv.err"; exit 1; }
cat "$OUT/pv.txt"
if grep -q "HDF5-DIAG" "$OUT/pv.err"; then echo "FAIL: HDF5-DIAG on stderr"; head "$OUT/pv.err"; exit 1; fi
/usr/bin/python3 - "$OUT" << 'PY'
import sys, h5py, numpy as np
out = sys.argv[1]
txt = open(f"{out}/pv.txt").read().split("\n")
f = h5py.File(f"{out}/wedge/fields.h5")
ny, nx = f["ux"].shape
cells = int(next(l for l in txt if l.startswith("cells")).split()[1])
assert cells == nx * ny, (cells, nx, ny)
assert "velocity 3" in next(l for l in txt if l.startswith("cells")), txt
b = [float(x) for x in next(l for l in txt if l.startswith("bounds")).split()[1:]]
x, y = f["x"][()], f["y"][()]
dx, dy = x[1] - x[0], y[1] - y[0]
assert np.allclose(b[:4], [x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2]), b
assert np.isclose(b[4], 0) and b[5] > 0, b  # the slab: one cell across the gap
vel, ux = np.load(f"{out}/vel.npy"), np.load(f"{out}/ux.npy")
want = np.stack([f["ux"][()], f["uy"][()], f["uz"][()]], axis=-1).reshape(-1, 3)
np.testing.assert_array_equal(vel, want)
np.testing.assert_array_equal(ux, f["ux"][()].reshape(-1))
print(f"ParaView: {cells} cells, velocity (3 components) equal to fields.h5's")
PY
echo "paraview OK"
