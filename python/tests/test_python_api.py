"""The Python API over granshock's library (issue #17, item 1): the same functions as the CLI,
the same results, the same errors. Run by ctest (`make test`) with Debian's /usr/bin/python3."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import granshock

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CONFIGS = os.path.join(ROOT, "configs")
GS = os.path.join(os.environ.get("GRANSHOCK_BUILD", os.path.join(ROOT, "build")), "granshock")


def test_core_is_built_and_versioned():
    assert granshock._core is not None
    assert granshock.__version__[0].isdigit()


def test_continuum_solve_equals_the_cli(tmp_path):
    sets = {"continuum.cell": 4, "run.progress": False}
    s = granshock.continuum.solve(os.path.join(CONFIGS, "paper", "continuum.toml"), out=tmp_path / "py", sets=sets)
    assert s["state"] == "steady"
    subprocess.run([GS, "continuum", os.path.join(CONFIGS, "paper", "continuum.toml"), "--set", "continuum.cell=4",
                    "--quiet", "--out", str(tmp_path / "cli")], check=True, stdout=subprocess.DEVNULL)
    a = granshock.read_fields(tmp_path / "py" / "fields.h5")
    b = granshock.read_fields(tmp_path / "cli" / "fields.h5")
    for k in ("volume_fraction", "ux", "uy", "T"):  # deterministic: bit for bit
        np.testing.assert_array_equal(a[k], b[k])
    assert a["attrs"]["state"] == "steady"
    assert a["units"]["ux"] == "m/s"
    d = granshock.compare(tmp_path / "cli" / "fields.h5", tmp_path / "py" / "fields.h5", region="window")
    assert d["fields"]["T"]["rms_relative"] == 0.0
    assert d["fields"]["T"]["bins"] > 100


def test_fields_open_in_xarray_with_named_dimensions(tmp_path):
    # issue #17: HDF5 dimension scales make x and y the coordinates of every field, so xarray
    # (and netCDF-4 tools) see (y, x) instead of phony dimensions; units and root attributes kept
    subprocess.run([GS, "continuum", os.path.join(CONFIGS, "paper", "continuum.toml"), "--set", "continuum.cell=4",
                    "--quiet", "--out", str(tmp_path / "c")], check=True, stdout=subprocess.DEVNULL)
    path = tmp_path / "c" / "fields.h5"
    ds = granshock.open_fields(path)
    f = granshock.read_fields(path)
    assert ds["ux"].dims == ("y", "x") and ds["T_stderr"].dims == ("y", "x")
    assert all(ds[v].dims == ("y", "x") for v in ds.data_vars), [v for v in ds.data_vars if ds[v].dims != ("y", "x")]
    np.testing.assert_array_equal(ds["x"].values, f["x"])
    np.testing.assert_array_equal(ds["y"].values, f["y"])
    np.testing.assert_array_equal(ds["ux"].values, f["ux"])
    assert ds["ux"].attrs["units"] == "m/s"
    assert ds.attrs["format"] == "granshock-fields-1"
    # label-based selection works: the row nearest 20 sigma above the tip
    row = ds["volume_fraction"].sel(y=20.0, method="nearest")
    assert row.dims == ("x",) and abs(float(row["y"]) - 20.0) <= 2.0


def test_md_run_returns_the_summary(tmp_path):
    s = granshock.md.run(os.path.join(CONFIGS, "paper", "wedge_matched.toml"), out=tmp_path / "md",
                         sets={"sample.window": 0.3, "run.progress": False})
    on_disk = json.load(open(tmp_path / "md" / "summary.json"))
    assert s["inflow"] == on_disk["inflow"]
    assert abs(s["gravity_ms2"] - 9.8) < 1e-12
    # mass flux in equals mass flux out to the Poisson error of 0.3 s of flow (~4600 grains/s)
    err = 3 * np.sqrt(s["inflow_rate"] / 0.3)
    assert abs(s["inflow_rate"] - s["outflow_rate"]) < err, (s["inflow_rate"], s["outflow_rate"])


def test_bad_input_raises_value_error_naming_the_key(tmp_path):
    with pytest.raises(ValueError, match="continuum.cell"):
        granshock.continuum.solve(os.path.join(CONFIGS, "paper", "continuum.toml"), out=tmp_path / "bad",
                                  sets={"continuum.cell": 0.7})
    with pytest.raises(ValueError, match="unknown"):
        granshock.continuum.solve(os.path.join(CONFIGS, "paper", "continuum.toml"), out=tmp_path / "bad",
                                  sets={"continuum.no_such_key": 1})
    with pytest.raises(OSError):
        granshock.compare(tmp_path / "missing.h5", tmp_path / "missing.h5")
    with pytest.raises(ValueError, match="continuum config"):
        granshock.md.run(os.path.join(CONFIGS, "paper", "continuum.toml"), out=tmp_path / "x")


def test_effective_restitution_smooth_limit():
    assert granshock.effective_restitution(0.9, 0.0, 0.35)["e_eff"] == 0.9
    r = granshock.effective_restitution(0.97, 0.15, 0.35)
    assert 0.79 < r["e_eff"] < 0.81 and r["stderr"] < 0.002  # docs/theory.md 10: 0.802 +- 0.001


def test_import_from_any_directory(tmp_path):
    """After `make` the package imports from anywhere (granshock.pth); skipped where the site
    directory was not writable (the build then said so)."""
    import site
    pth = os.path.join(site.getsitepackages()[0], "granshock.pth")
    if not os.path.exists(pth):
        pytest.skip(f"{pth} not installed (not root)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(["/usr/bin/python3", "-c", "import granshock; print(granshock.__version__)"], cwd=tmp_path,
                       env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == granshock.__version__


def test_a_fields_file_written_by_h5py_is_read(tmp_path):
    """Bringing one's own data (issue #17): a fields file written with h5py's ordinary str attributes
    (variable-length UTF-8) reads as granshock's own; it used to be refused ("format is ''")."""
    import h5py
    src = tmp_path / "c"
    granshock.continuum.solve(os.path.join(CONFIGS, "paper", "continuum.toml"), out=src, sets={"continuum.cell": 4})
    mine = tmp_path / "mine.h5"
    with h5py.File(src / "fields.h5", "r") as f, h5py.File(mine, "w") as g:
        for k in ("x", "y", "count", "volume_fraction", "ux", "uy", "T", "mach"):
            g[k] = f[k][()]
            u = f[k].attrs.get("units", f[k].attrs.get("unit", b""))
            g[k].attrs["units"] = u.decode() if isinstance(u, bytes) else str(u)  # a Python str: UTF-8, variable length
        g.attrs["format"] = "granshock-fields-1"
        cfg = f.attrs["config"]
        g.attrs["config"] = cfg.decode() if isinstance(cfg, bytes) else str(cfg)
    d = granshock.compare(src / "fields.h5", mine, region="window")
    assert d["fields"]["ux"]["rms_relative"] == 0.0 and d["fields"]["ux"]["bins"] > 100
    # without a stored config, shock and compare --region take the wedge from --wedge
    bare = tmp_path / "bare.h5"
    with h5py.File(mine, "r") as f, h5py.File(bare, "w") as g:
        for k in f:
            f.copy(k, g)
        g.attrs["format"] = "granshock-fields-1"
    r = subprocess.run([GS, "shock", str(bare), "--out", str(tmp_path / "s.json")], capture_output=True, text=True)
    assert r.returncode == 2 and "--wedge" in r.stderr, r.stderr
    r = subprocess.run([GS, "shock", str(bare), "--wedge", "100,15,0", "--out", str(tmp_path / "s.json")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([GS, "compare", str(bare), str(src / "fields.h5"), "--region", "window", "--wedge", "100,15,0",
                        "--out", str(tmp_path / "c.json")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.load(open(tmp_path / "c.json"))["fields"]["ux"]["rms_relative"] == 0.0
    r = subprocess.run([GS, "shock", str(bare), "--wedge", "100,nan,0", "--out", str(tmp_path / "s.json")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "HEIGHT,HALF_ANGLE_DEG,APEX_X" in r.stderr, r.stderr
    # the same velocities in mm/s: refused naming the field and both units (was "rms 999", silently)
    with h5py.File(mine, "a") as g:
        g["ux"][...] = g["ux"][()] * 1000
        g["ux"].attrs["units"] = "mm/s"
    with pytest.raises(OSError, match="'ux' is in 'm/s' in the first file and in 'mm/s'"):
        granshock.compare(src / "fields.h5", mine)
