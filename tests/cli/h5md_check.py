"""The structure H5MD 1.1 requires of a granshock trajectory.h5, shared by the MD and DSMC
trajectory tests (tests/cli/trajectory.sh, tests/cli/dsmc.sh)."""
import h5py
import numpy as np


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)

# ---- the structure H5MD 1.1 requires (nongnu.org/h5md, version 1.1: "H5MD metadata",
# "Time-dependent data", "Particles group", "Simulation box")
def check_h5md(path, n_frames=None):
    f = h5py.File(path, "r")
    h = f["h5md"]
    v = h.attrs["version"]
    assert v.dtype.kind == "i" and v.shape == (2,) and list(v) == [1, 1], v
    for grp, attrs in (("author", ["name"]), ("creator", ["name", "version"])):
        for a in attrs:
            x = h[grp].attrs[a]
            assert h5py.check_string_dtype(h[grp].attrs.get_id(a).dtype) is not None and len(text(x)) > 0, (grp, a, x)
            assert h[grp].attrs.get_id(a).shape == (), (grp, a)  # scalar dataspace
    assert text(h["creator"].attrs["name"]) == "granshock"
    g = f["particles/all"]
    box = g["box"]
    assert box.attrs["dimension"] == 3 and box.attrs.get_id("dimension").shape == ()
    b = [text(x) for x in box.attrs["boundary"]]
    assert len(b) == 3 and set(b) <= {"periodic", "none"}, b
    pos = g["position"]
    T, N, D = pos["value"].shape
    # the box edges as a time-dependent element on the position's steps and times (H5MD allows a
    # fixed dataset too; MDAnalysis's reader needs box/edges/value)
    e = box["edges"]
    assert isinstance(e, h5py.Group) and e["value"].shape == (T, 3, 3)
    ev = e["value"][()]
    assert np.all(np.diagonal(ev, axis1=1, axis2=2) > 0) and np.count_nonzero(ev) == 3 * T  # diagonal
    for link in ("step", "time"):
        assert h5py.h5o.get_info(e[link].id).addr == h5py.h5o.get_info(pos[link].id).addr, link
    # the reduced units: fixed-length ASCII strings in the H5MD units grammar, as granshock_unit
    # (H5MD's `unit` is the SI units module's; readers refuse one they cannot translate)
    for ds, unit in (("position/value", "sigma"), ("position/time", "tau"),
                     ("velocity/value", "sigma tau-1"), ("angular_velocity/value", "tau-1"),
                     ("box/edges/value", "sigma")):
        tid = g[ds].attrs.get_id("granshock_unit").get_type()
        assert tid.get_cset() == h5py.h5t.CSET_ASCII and not tid.is_variable_str(), ds
        assert text(g[ds].attrs["granshock_unit"]) == unit, (ds, g[ds].attrs["granshock_unit"])
        assert "unit" not in g[ds].attrs, ds
    assert D == 3 and T >= 2
    assert pos["step"].dtype.kind == "i" and pos["step"].shape == (T,)
    assert pos["time"].dtype.kind == "f" and pos["time"].shape == (T,)
    assert np.all(np.diff(pos["step"][()]) > 0) and np.all(np.diff(pos["time"][()]) > 0)  # monotonically increasing
    for el, shape in (("velocity", (T, N, 3)), ("angular_velocity", (T, N, 3)), ("id", (T, N))):
        assert g[el]["value"].shape == shape, (el, g[el]["value"].shape)
        for link in ("step", "time"):  # hard links to position's datasets (the same object)
            assert h5py.h5o.get_info(g[el][link].id).addr == h5py.h5o.get_info(pos[link].id).addr, (el, link)
    assert g["id/value"].dtype.kind == "i" and g["id/value"].fillvalue == -1
    if n_frames is not None:
        assert T == n_frames, (T, n_frames)
    return f
