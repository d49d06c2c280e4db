"""The Python API over granshock's library: the same functions as the CLI,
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
    # HDF5 dimension scales make x and y the coordinates of every field, so xarray
    # (and netCDF-4 tools) see (y, x) instead of phony dimensions; units and root attributes kept
    subprocess.run([GS, "continuum", os.path.join(CONFIGS, "paper", "continuum.toml"), "--set", "continuum.cell=4",
                    "--quiet", "--out", str(tmp_path / "c")], check=True, stdout=subprocess.DEVNULL)
    path = tmp_path / "c" / "fields.h5"
    ds = granshock.open_fields(path)
    f = granshock.read_fields(path)
    assert ds["ux"].dims == ("y", "x") and ds["T_stderr"].dims == ("y", "x")
    assert all(ds[v].dims == ("y", "x") for v in ds.data_vars if v != "velocity"), \
        [v for v in ds.data_vars if ds[v].dims != ("y", "x")]
    assert ds["velocity"].dims == ("y", "x", "component")  # the vector ParaView reads, labelled
    np.testing.assert_array_equal(ds["velocity"].sel(component=1).values, f["uy"])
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


def test_a_finished_run_is_not_overwritten_without_force(tmp_path):
    """Issue 35: granshock.md.run silently overwrote a finished run (and mixed a box run into a
    wedge run's directory); the CLI refused it without --force. Now both refuse."""
    box = os.path.join(CONFIGS, "box.toml")
    small = {"particles.count": 300, "run.collisions_per_particle": 5, "run.progress": False}
    out = tmp_path / "run"
    granshock.md.run(box, out=out, sets=small)
    with pytest.raises(ValueError, match="holds a finished run"):
        granshock.md.run(box, out=out, sets=small)
    with pytest.raises(ValueError, match="holds a finished run"):
        granshock.md.run(os.path.join(CONFIGS, "paper", "wedge_matched.toml"), out=out,
                         sets={"sample.window": 0.1})
    # force=True replaces it, again and again in one session (the lock is released after a run)
    s = granshock.md.run(box, out=out, sets=dict(small, **{"run.seed": 7}), force=True)
    assert "seed = 7" in open(out / "config.effective.toml").read() and s["particles"] == 300
    granshock.md.run(box, out=out, sets=small, force=True)
    # resume=True of a finished run leaves it as it is
    before = open(out / "summary.json").read()
    granshock.md.run(box, out=out, sets=small, resume=True)
    assert open(out / "summary.json").read() == before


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


def test_effective_restitution_refuses_numbers_out_of_range():
    """Issue 37: a NaN restitution or friction gave e_eff = 0, restitution 2 gave 1.92."""
    import pytest
    nan = float("nan")
    for args, key in [((nan, 0.1, 0.3), "restitution"), ((0.9, nan, 0.3), "friction"),
                      ((2.0, 0.1, 0.3), "restitution"), ((0.9, 0.1, 7.0), "tangential_restitution"),
                      ((0.9, 0.1, float("inf")), "tangential_restitution")]:
        with pytest.raises(ValueError, match=key):
            granshock.effective_restitution(*args)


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
    """Bringing one's own data: a fields file written with h5py's ordinary str attributes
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
    r = subprocess.run([GS, "shock", str(bare), "--output", str(tmp_path / "s.json")], capture_output=True, text=True)
    assert r.returncode == 2 and "--wedge" in r.stderr, r.stderr
    r = subprocess.run([GS, "shock", str(bare), "--wedge", "100,15,0", "--output", str(tmp_path / "s.json")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([GS, "compare", str(bare), str(src / "fields.h5"), "--region", "window", "--wedge", "100,15,0",
                        "--output", str(tmp_path / "c.json")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.load(open(tmp_path / "c.json"))["fields"]["ux"]["rms_relative"] == 0.0
    r = subprocess.run([GS, "shock", str(bare), "--wedge", "100,nan,0", "--output", str(tmp_path / "s.json")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "HEIGHT,HALF_ANGLE_DEG,APEX_X" in r.stderr, r.stderr
    # the same velocities in mm/s: refused naming the field and both units (was "rms 999", silently)
    with h5py.File(mine, "a") as g:
        g["ux"][...] = g["ux"][()] * 1000
        g["ux"].attrs["units"] = "mm/s"
    with pytest.raises(OSError, match="'ux' is in 'm/s' in the first file and in 'mm/s'"):
        granshock.compare(src / "fields.h5", mine)


# ---- granshock.md.Simulation: the engine in memory ----

def test_simulation_is_the_cli_engine_bit_for_bit(tmp_path):
    # the same config run by `granshock md` and driven from Python: identical particles at t = 3 tau
    subprocess.run([GS, "md", os.path.join(CONFIGS, "haff.toml"), "--set", "particles.count=500", "--set",
                    "run.end_time=3", "--quiet", "--out", str(tmp_path / "cli")], check=True, stdout=subprocess.DEVNULL)
    snap = granshock.io.read_snapshot(tmp_path / "cli" / "snapshot.h5")
    sim = granshock.md.Simulation(os.path.join(CONFIGS, "haff.toml"), sets={"particles.count": 500, "run.end_time": 3})
    assert sim.count == 500 and sim.time == 0.0
    sim.run(until=3.0)
    assert sim.time == 3.0
    o, so = np.argsort(sim.ids), np.argsort(snap["id"])
    np.testing.assert_array_equal(sim.positions[o], snap["position"][so])
    np.testing.assert_array_equal(sim.velocities[o], snap["velocity"][so])
    np.testing.assert_array_equal(sim.spins[o], snap["angular_velocity"][so])
    s = granshock.read_summary(tmp_path / "cli")
    th = sim.thermo()
    assert th["pair_collisions"] == s["collisions_total"]
    # in two legs: the same collisions; the pause brings every particle to t = 1.5 (free flight
    # computed from there), so positions differ by round-off only (measured 1e-13 sigma)
    two = granshock.md.Simulation(os.path.join(CONFIGS, "haff.toml"), sets={"particles.count": 500})
    two.run(until=1.5).run(until=3.0)
    assert two.thermo()["pair_collisions"] == th["pair_collisions"]
    np.testing.assert_allclose(two.positions[np.argsort(two.ids)], sim.positions[o], rtol=0, atol=1e-10)
    # energy: what the collisions dissipated is what the kinetic energy lost, to round-off
    # (1.5 N T0 = 750 at t = 0; e = 0.95, smooth spheres)
    assert abs(th["energy_mechanical"] + th["energy_dissipated"] - 750.0) < 1e-10 * 750.0
    assert th["max_overlap"] < 1e-9


def test_simulation_from_a_dict_and_by_collisions(tmp_path):
    sim = granshock.md.Simulation({"particles": {"count": 108, "packing_fraction": 0.1},
                                   "initial": {"lattice": "random", "temperature": 1.0},
                                   "collision": {"restitution": 0.9}, "run": {"seed": 5}})
    lo, hi = np.array(sim.box["lo"]), np.array(sim.box["hi"])
    # the box holds 108 spheres at phi = 0.1: V = 108 pi / 6 / 0.1
    assert abs(np.prod(hi - lo) - 108 * np.pi / 6 / 0.1) < 1e-9 * np.prod(hi - lo)
    sim.run(collisions=10)
    th = sim.thermo()
    assert th["collisions_per_particle"] == 10.0  # 540 pair collisions: exactly ceil(10 N / 2)
    assert abs(th["energy_mechanical"] + th["energy_dissipated"] - 1.5 * 108) < 1e-10 * 162
    r = sim.positions
    assert r.shape == (108, 3) and np.all(r >= lo) and np.all(r < hi)
    sim.write_snapshot(tmp_path / "s.h5")
    back = granshock.io.read_snapshot(tmp_path / "s.h5")
    assert back["time"] == sim.time
    with pytest.raises(ValueError, match="before the current time"):
        sim.run(until=0.0)
    with pytest.raises(ValueError, match="never ends"):
        sim.run()
    with pytest.raises(ValueError, match="particles.count"):
        granshock.md.Simulation({"particles": {"count": "many"}})
    with pytest.raises(ValueError, match="a wedge config"):
        granshock.md.Simulation(os.path.join(CONFIGS, "paper", "wedge.toml"))


def test_simulation_fields_coarse_grain_the_state(tmp_path):
    # Simulation.fields(): the present state on x-y bins, the schema every run writes
    sim = granshock.md.Simulation({"particles": {"count": 500, "packing_fraction": 0.2},
                                   "initial": {"lattice": "random", "temperature": 1.0},
                                   "collision": {"restitution": 0.9}, "run": {"seed": 11}})
    sim.run(collisions=5)
    lo, hi = np.array(sim.box["lo"]), np.array(sim.box["hi"])
    ds = sim.fields(bin=2.0, path=tmp_path / "f.h5")
    assert ds["volume_fraction"].dims == ("y", "x") and ds.sizes["x"] == int(np.ceil((hi[0] - lo[0]) / 2.0 - 1e-9))
    assert "pressure_collisional" not in ds and ds.attrs["lacks"] == "pressure_collisional"
    # every grain in one bin, and the bins' volume fractions average to the box's (equal bins)
    assert float(ds["count"].sum()) == 500
    assert abs(float(ds["volume_fraction"].fillna(0).mean()) - 0.2) < 1e-12
    # without [units] the box is in reduced units, and labelled so (it was labelled m/s, converted
    # with the default sigma and another tau)
    assert ds["ux"].attrs["units"] == "sigma/tau" and ds["T"].attrs["units"] == "sigma^2/tau^2"
    assert ds["pressure_kinetic"].attrs["units"] == "m/(sigma tau^2)"
    assert ds["ux"].attrs["long_name"] == "u_x" and "description" in ds["ux"].attrs
    assert ds["x"].attrs["axis"] == "X" and ds["y"].attrs["axis"] == "Y"
    # 2 x 2 bins (the fewest a fields file has): each bin's mean velocity and temperature are
    # those of the particles in it; with [units], in SI through one velocity unit (u = vu <v>,
    # T_xx = vu^2 var v_x) and labelled m/s
    sim = granshock.md.Simulation({"particles": {"count": 500, "packing_fraction": 0.2},
                                   "initial": {"lattice": "random", "temperature": 1.0},
                                   "collision": {"restitution": 0.9}, "run": {"seed": 11},
                                   "units": {"sigma": 1.2e-3}})
    sim.run(collisions=5)
    q = sim.fields(bin=float(np.max(hi - lo)) * 2)
    assert q["ux"].attrs["units"] == "m/s"
    assert q.sizes["x"] == 2 and q.sizes["y"] == 2
    r, v = sim.positions, sim.velocities
    mid = 0.5 * (lo + hi)
    vu = None
    for iy in range(2):
        for ix in range(2):
            sel = ((r[:, 0] >= mid[0]) == bool(ix)) & ((r[:, 1] >= mid[1]) == bool(iy))
            assert float(q["count"][iy, ix]) == sel.sum()
            vu = vu or float(q["ux"][iy, ix]) / v[sel, 0].mean()
            assert abs(float(q["ux"][iy, ix]) - vu * v[sel, 0].mean()) < 1e-10 * abs(vu)
            for k, name in enumerate(("T_xx", "T_yy", "T_zz")):
                want = vu * vu * v[sel, k].var()
                assert abs(float(q[name][iy, ix]) - want) < 1e-10 * want, name
    with pytest.raises(ValueError, match="bin: expected a finite size > 0 sigma"):
        sim.fields(bin=0.0)


def test_simulation_stops_on_a_signal_and_stays_usable():
    # Ctrl-C in a notebook: the engine polls Python's signal handlers at its heartbeat (every 65 536
    # events); the handler's exception stops the run, which ends at a consistent state
    import signal

    class Stop(Exception):
        pass

    def handler(signum, frame):
        raise Stop()

    old = signal.signal(signal.SIGALRM, handler)
    sim = granshock.md.Simulation(os.path.join(CONFIGS, "haff.toml"), sets={"collision.restitution": 1.0})
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(Stop):
            sim.run(until=1e9)  # would take days
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    assert 0 < sim.time < 1e9  # the stop happened, mid-run
    th = sim.thermo()
    assert abs(th["energy_mechanical"] - 6000.0) < 1e-9 * 6000.0 and th["max_overlap"] < 1e-9  # elastic: conserved
    t = sim.time
    sim.run(until=t + 1.0)
    assert sim.time == t + 1.0


# ---- granshock.track: locate / batch / link, trackpy's column names ----

def _spot_frames(nf=8, seed=7):
    """36 Gaussian spots (width 2 px, peak 2000 counts over 100, Poisson noise) drifting by (3, -2) px per
    frame with 0.3 px jitter, as 16-bit frames; returns the frames and the true positions."""
    rng = np.random.default_rng(seed)
    gx, gy = np.meshgrid(40 + 36 * np.arange(6), 60 + 36 * np.arange(6))
    x0, y0 = gx.ravel() + rng.uniform(-3, 3, 36), gy.ravel() + rng.uniform(-3, 3, 36)
    yy, xx = np.mgrid[0:256, 0:256]
    frames, truth = [], []
    for k in range(nf):
        x, y = x0 + 3.0 * k + rng.normal(0, 0.3, 36), y0 - 2.0 * k + rng.normal(0, 0.3, 36)
        img = np.full((256, 256), 100.0)
        for a, b in zip(x, y):
            img += 2000.0 * np.exp(-((xx - a) ** 2 + (yy - b) ** 2) / (2 * 2.0 ** 2))
        frames.append(rng.poisson(img).astype(np.uint16))
        truth.append(np.c_[x, y])
    return frames, truth


def test_float_frames_find_the_features_of_the_integer_frame():
    """Issue 35: locate on a [0, 1] float frame found 0 features, on frame / 100 451 instead of the
    true spots, silently. Both now give the integer frame's features (positions bit for bit for
    frame / 65535; frame / 100 is rescaled onto 16 bits, which moves centroids by round-off only),
    with mass in the frame's own unit."""
    frames, _ = _spot_frames(nf=1)
    f = frames[0]
    ref = granshock.track.locate(f, diameter=11)
    assert len(ref) == 36
    unit = granshock.track.locate(f.astype(float) / 65535, diameter=11)
    np.testing.assert_array_equal(unit[["x", "y"]].to_numpy(), ref[["x", "y"]].to_numpy())
    np.testing.assert_allclose(unit["mass"].to_numpy() * 65535, ref["mass"].to_numpy(), rtol=1e-12)
    hundred = granshock.track.locate(f / 100.0, diameter=11)
    assert len(hundred) == 36
    np.testing.assert_allclose(hundred[["x", "y"]].to_numpy(), ref[["x", "y"]].to_numpy(), atol=1e-3)
    np.testing.assert_allclose(hundred["mass"].to_numpy() * 100, ref["mass"].to_numpy(), rtol=1e-3)
    # minmass in the frame's unit: the same cut as on the integer frame
    cut = float(np.median(ref["mass"]))
    assert len(granshock.track.locate(f.astype(float) / 65535, diameter=11, minmass=cut / 65535)) == \
        len(granshock.track.locate(f, diameter=11, minmass=cut))
    with pytest.raises(ValueError, match="all zero"):
        granshock.track.locate(np.zeros((64, 64)), diameter=11)
    with pytest.raises(ValueError, match="NaN"):
        granshock.track.locate(np.full((64, 64), np.nan), diameter=11)


def test_locate_and_link_find_the_spots_and_their_tracks(tmp_path):
    frames, truth = _spot_frames()
    f = granshock.track.batch(frames, diameter=11)
    # trackpy's columns in trackpy's order
    assert list(f.columns) == ["y", "x", "mass", "size", "ecc", "signal", "raw_mass", "ep", "frame"]
    assert f.groupby("frame").size().tolist() == [36] * 8
    # round spots: eccentricity near 0 (noise gives a few 0.01); the static error ep is of the order
    # of the localisation error (measured rms 0.017 px below), and raw_mass exceeds the band-passed
    # mass by the background under the mask
    assert f["ecc"].median() < 0.1 and (f["ecc"] >= 0).all() and (f["ecc"] <= 1).all()
    assert 0.001 < f["ep"].median() < 0.1
    assert (f["raw_mass"] > f["mass"]).all()
    lean = granshock.track.locate(frames[0], diameter=11, characterize=False)
    assert list(lean.columns) == ["y", "x", "mass"]
    assert len(granshock.track.locate(frames[0], diameter=11, topn=10)) == 10
    assert len(granshock.track.locate(frames[0], diameter=11, maxsize=0.5)) == 0  # every spot is wider
    # accuracy: the centroid of a width-2 spot at signal/noise ~ 40 is good to a few 0.01 px
    # (measured rms 0.017 px, max 0.042); 0.1 px is the usual sub-pixel target of Crocker & Grier
    for k, t in enumerate(truth):
        g = f[f.frame == k][["x", "y"]].to_numpy()
        d = np.hypot(g[:, None, 0] - t[None, :, 0], g[:, None, 1] - t[None, :, 1])
        assert d.min(axis=1).max() < 0.1
    tr = granshock.track.link(f, search_range=6)
    assert tr.index.equals(f.index)  # the caller's index and row order are kept, as trackpy keeps them
    assert tr["particle"].nunique() == 36  # every spot one track of 8 frames
    assert (tr.groupby("particle").size() == 8).all()
    for _, g in tr.groupby("particle"):  # a track follows one spot: steps of (3, -2) +- jitter
        step = np.diff(g.sort_values("frame")[["x", "y"]].to_numpy(), axis=0)
        assert np.all(np.abs(step - [3.0, -2.0]) < 2.0)
    # the same frames through `granshock track`: the same features and ids, bit for bit
    from PIL import Image
    for k, fr in enumerate(frames):
        Image.fromarray(fr).save(tmp_path / f"frame_{k:03d}.png")
    subprocess.run([GS, "track", str(tmp_path), "--frame-interval", "0.001", "--pixel-size", "0.1", "--quiet",
                    "--out", str(tmp_path / "t")], check=True, stdout=subprocess.DEVNULL)
    cli = granshock.read_tracks(tmp_path / "t" / "tracks.h5")
    assert cli.attrs["format"] == "granshock-tracks-1" and cli.attrs["units"]["vx_ms"] == "m/s"
    # read_tracks' x, y are locate()'s pixel positions (they were the calibrated ones, in sigma)
    np.testing.assert_array_equal(cli["x"].to_numpy(), tr["x"].to_numpy())
    np.testing.assert_array_equal(cli["y"].to_numpy(), tr["y"].to_numpy())
    assert cli.attrs["units"]["x"] == "px" and cli.attrs["units"]["x_sigma"] == "sigma"
    for c in ("ecc", "raw_mass", "ep"):  # the trackpy columns, as locate gives them
        np.testing.assert_array_equal(cli[c].to_numpy(), f[c].to_numpy())
    np.testing.assert_array_equal(cli["particle"].to_numpy(), tr["particle"].to_numpy())
    # tracks.h5 opens in xarray: every column a variable over the one dimension `row` (without the
    # dimension scale xarray refused it; a root attribute named 'coordinates' turned columns into
    # coordinates, as CF reads it)
    import xarray as xr
    with xr.open_dataset(tmp_path / "t" / "tracks.h5", engine="h5netcdf") as ds:
        assert dict(ds.sizes) == {"row": len(cli)}
        assert set(ds.coords) == {"row"}, set(ds.coords)
        np.testing.assert_array_equal(ds["x_px"].to_numpy(), cli["x"].to_numpy())
        np.testing.assert_array_equal(ds["id"].to_numpy(), cli["particle"].to_numpy())
        assert ds["vx_ms"].attrs["units"] == "m/s"
    with pytest.raises(ValueError, match="diameter"):
        granshock.track.locate(frames[0], diameter=10)
    with pytest.raises(ValueError, match="2-D"):
        granshock.track.locate(np.zeros(5), diameter=11)
    with pytest.raises(ValueError, match="'frame' column"):
        granshock.track.link(f.drop(columns="frame"), search_range=6)
    # well separated spots: greedy and optimal linking agree; a misspelt strategy is named
    # gap closing: every spot missing from frames 3, 4 and 5 (occluded). Without memory each track
    # breaks in two; memory=3 closes the 3-frame gap (trackpy's meaning), memory=2 does not
    gap = f[~f["frame"].isin([3, 4, 5])]
    assert granshock.track.link(gap, search_range=6)["particle"].nunique() == 72
    closed = granshock.track.link(gap, search_range=6, memory=3)
    assert closed["particle"].nunique() == 36 and (closed.groupby("particle").size() == 5).all()
    for _, g in closed.groupby("particle"):  # the same spot on both sides of the gap
        s = g.sort_values("frame")[["x", "y"]].to_numpy()
        assert np.all(np.abs(s[-1] - s[0] - 7 * np.array([3.0, -2.0])) < 2.0)
    assert granshock.track.link(gap, search_range=6, memory=2)["particle"].nunique() == 72
    # trackpy's pos_columns and t_column; predictor="none" (trackpy's plain linking) follows these
    # 3.6 px steps within a 6 px search range too
    renamed = f.rename(columns={"x": "px", "y": "py", "frame": "t"})
    r = granshock.track.link(renamed, search_range=6, pos_columns=["px", "py"], t_column="t")
    np.testing.assert_array_equal(r["particle"].to_numpy(), tr["particle"].to_numpy())
    plain = granshock.track.link(f, search_range=6, predictor="none")
    assert plain["particle"].nunique() == 36
    with pytest.raises(ValueError, match="predictor"):
        granshock.track.link(f, search_range=6, predictor="kalman")
    greedy = granshock.track.link(f, search_range=6, strategy="greedy")
    np.testing.assert_array_equal(greedy["particle"].to_numpy(), tr["particle"].to_numpy())
    with pytest.raises(ValueError, match="strategy.*hungarian"):
        granshock.track.link(f, search_range=6, strategy="hungarian")


# ---- the fields schema (docs/formats.md) ----

def _check_schema(path, method):
    import xml.etree.ElementTree as ET
    import h5py
    with h5py.File(path, "r") as f:
        gridded = [k for k in f if isinstance(f[k], h5py.Dataset) and f[k].ndim == 2]
        ny, nx = f["count"].shape
        for k in gridded:  # every field says what it is and in which units, and is compressed
            assert "units" in f[k].attrs and "long_name" in f[k].attrs, (method, k)
            assert f[k].compression == "gzip" and f[k].shape == (ny, nx), (method, k)
        solid = f["solid"][()]
        assert set(np.unique(solid)) == {0.0, 1.0}, (method, np.unique(solid))
        # the solid bins are the wedge: no samples there, and inside the triangle of the recorded geometry
        assert np.all(f["count"][()][solid == 1] == 0), method
        H, a = f.attrs["wedge_height_sigma"], np.radians(f.attrs["wedge_half_angle_deg"])
        X, Y = np.meshgrid(f["x"][()], f["y"][()])
        inside = (Y < 0) & (Y > -H) & (np.abs(X - f.attrs["wedge_apex_x_sigma"]) < -Y * np.tan(a))
        assert np.mean(inside == (solid == 1)) > 0.99, method  # bins cut by the faces may go either way
        assert f.attrs["bin_dx_sigma"] == f["x"][1] - f["x"][0] and f.attrs["sigma_m"] == 0.0012
        # the XDMF beside it: every HDF reference names a dataset of the stated shape; a velocity vector
        xd = ET.parse(str(path).replace(".h5", ".xdmf"))
        names = set()
        for item in xd.iter("DataItem"):
            if item.get("Format") != "HDF":
                continue
            file, ds = item.text.strip().split(":/")
            assert file == "fields.h5" and ds in f, (method, item.text)
            dims = tuple(int(d) for d in item.get("Dimensions").split())
            # the grid is a slab one cell deep: [1, ny, nx] over a dataset [ny, nx]
            assert dims == (1,) + f[ds].shape, (method, ds, dims)
            names.add(ds)
        assert names >= set(gridded) - {"solid_stderr"}, (method, set(gridded) - names)
        # cell-centred attributes on a 3-D uniform grid of (ny + 1) x (nx + 1) x 2 nodes
        topo = next(xd.iter("Topology"))
        assert topo.get("TopologyType") == "3DCoRectMesh" and topo.get("Dimensions") == f"2 {ny + 1} {nx + 1}"
        assert all(a.get("Center") == "Cell" for a in xd.iter("Attribute")), method
        vec = [a for a in xd.iter("Attribute") if a.get("Name") == "velocity"]
        assert len(vec) == 1 and vec[0].get("AttributeType") == "Vector"
        assert vec[0].find("DataItem").get("Dimensions") == f"1 {ny} {nx} 3"
        np.testing.assert_array_equal(f["velocity"][()][..., 0], f["ux"][()])


def test_fields_files_follow_the_schema(tmp_path):
    subprocess.run([GS, "md", os.path.join(CONFIGS, "paper", "wedge_no_wall_friction.toml"), "--set", "sample.window=0.1",
                    "--set", "run.warmup_time=0.3", "--quiet", "--out", str(tmp_path / "md")], check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run([GS, "continuum", os.path.join(CONFIGS, "paper", "continuum.toml"), "--set", "continuum.cell=4",
                    "--quiet", "--out", str(tmp_path / "c")], check=True, stdout=subprocess.DEVNULL)
    _check_schema(tmp_path / "md" / "fields.h5", "md")
    _check_schema(tmp_path / "c" / "fields.h5", "continuum")
    import h5py
    with h5py.File(tmp_path / "md" / "fields.h5", "r") as f:  # the MD's mask is its accumulator's
        np.testing.assert_array_equal(f["solid"][()], f["raw/solid"][()])


def test_dsmc_run_equals_the_cli(tmp_path):
    # the DSMC from Python: the CLI's run, bit for bit (one seed, one random stream per step)
    cfg = os.path.join(CONFIGS, "paper", "dsmc_no_wall_friction.toml")
    sets = {"sample.window": 0.2, "run.warmup_time": 0.5}
    s = granshock.dsmc.run(cfg, out=tmp_path / "py", sets=sets)
    assert s["command"] == "dsmc (wedge)" and abs(s["energy_balance_error"]) < 1e-12
    subprocess.run([GS, "dsmc", cfg, "--set", "sample.window=0.2", "--set", "run.warmup_time=0.5", "--quiet", "--out",
                    str(tmp_path / "cli")], check=True, stdout=subprocess.DEVNULL)
    a = granshock.read_fields(tmp_path / "py" / "fields.h5")
    b = granshock.read_fields(tmp_path / "cli" / "fields.h5")
    for k in ("volume_fraction", "ux", "uy", "T"):
        np.testing.assert_array_equal(a[k], b[k])
    with pytest.raises(ValueError, match="dsmc.weight"):
        granshock.dsmc.run(cfg, out=tmp_path / "bad", sets={"dsmc.weight": 0})
