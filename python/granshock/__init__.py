"""granshock from Python: the same library functions as the `granshock` CLI, plus readers and figures.

Run with Debian's /usr/bin/python3 (numpy, h5py, matplotlib). After `make` (the README's commands)
`import granshock` works from any directory: the build writes granshock.pth into the interpreter's
site directory. The compiled core is BUILD/python/granshock/_granshock*.so (env GRANSHOCK_BUILD
names another build directory).

    import granshock
    s = granshock.md.run("configs/paper/wedge_no_wall_friction.toml", out="runs/nf", sets={"sample.window": 3})
    c = granshock.continuum.solve("configs/paper/continuum.toml", out="runs/c",
                                  sets={"continuum.cell": 4, "inflow.from_fields": "runs/nf/fields.h5"})
    d = granshock.compare("runs/nf/fields.h5", "runs/c/fields.h5", region="window")
    f = granshock.read_fields("runs/c/fields.h5")      # dict: x, y, fields, <name>_stderr, attrs
    granshock.effective_restitution(0.97, 0.15, 0.35)  # {'e_eff': 0.802..., ...}
    sim = granshock.md.Simulation(f"{granshock.CONFIGS}/haff.toml"); sim.run(until=1.0); sim.positions
    f = granshock.track.batch(frames, diameter=11); t = granshock.track.link(f, search_range=6)

Errors: ValueError for a bad config or input (what the CLI exits 2 for, with the same message),
OSError for files, RuntimeError for a simulation that failed.
"""
import atexit
import os
import types

_HERE = os.path.dirname(os.path.abspath(__file__))
_ROOT = os.path.abspath(os.path.join(_HERE, "..", ".."))
# the compiled module lives in the build tree: make it a part of this package
for _d in (os.environ.get("GRANSHOCK_BUILD", ""), os.path.join(_ROOT, "build")):
    _p = os.path.join(_d, "python", "granshock") if _d else ""
    if _p and os.path.isdir(_p) and _p not in __path__:
        __path__.append(_p)
try:
    from . import _granshock as _core
except ImportError as _err:  # readers and figures still work without the build
    _core = None
    _core_error = _err

from . import io  # noqa: E402

__version__ = _core.__version__ if _core else "unbuilt"
# the shipped configs: the checkout's, or beside an installed package
# (PREFIX/lib/python3/dist-packages/granshock -> PREFIX/share/granshock/configs, `cmake --install`)
CONFIGS = os.path.join(_ROOT, "configs")
if not os.path.isdir(CONFIGS):
    CONFIGS = os.path.abspath(os.path.join(_HERE, "..", "..", "..", "..", "share", "granshock", "configs"))


def _need_core():
    if _core is None:
        raise ImportError(f"granshock: the compiled core is not built (run `make` in {_ROOT}): {_core_error}")
    return _core


def _sets(sets):
    """{'section.key': value} or ['section.key=value'] -> ['section.key=value', ...]"""
    if sets is None:
        return []
    if isinstance(sets, dict):
        out = []
        for k, v in sets.items():
            if isinstance(v, bool):
                v = "true" if v else "false"
            out.append(f"{k}={v}")
        return out
    return [str(s) for s in sets]


def _run_md(config, out, sets=None, quiet=True, resume=False, force=False):
    """`granshock md CONFIG --out OUT --set k=v ...` (wedge or homogeneous MD); returns summary.json as a dict.
    As the command: a finished run in `out` is refused (ValueError) unless force=True replaces it or
    resume=True continues it; a directory another run is writing is refused. The summary's
    'warnings' (inelastic collapse in a box) are also issued as RuntimeWarning."""
    import warnings
    s = _need_core().run_md(os.fspath(config), os.fspath(out), _sets(sets), quiet, resume, force)
    for w in s.get("warnings", []) if isinstance(s, dict) else []:
        warnings.warn(f"granshock.md.run: {w}", RuntimeWarning, stacklevel=2)
    return s


def _solve(config, out, sets=None, quiet=True, resume=False, force=False):
    """`granshock continuum CONFIG --out OUT --set k=v ...`; returns summary.json as a dict (force= as md.run)."""
    return _need_core().run_continuum(os.fspath(config), os.fspath(out), _sets(sets), quiet, resume, force)


def _toml_value(v, key):
    import json
    import math
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return ("inf" if v > 0 else "-inf") if math.isinf(v) else "nan" if math.isnan(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string (the same escapes)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x, key) for x in v) + "]"
    try:  # numpy scalars and arrays
        import numpy as np
        if isinstance(v, np.ndarray):
            return _toml_value(v.tolist(), key)
        if isinstance(v, np.generic):
            return _toml_value(v.item(), key)
    except ImportError:
        pass
    raise ValueError(f"config key '{key}': a value TOML can hold (bool, int, float, str, list) expected, "
                     f"found {type(v).__name__}")


def _toml(config):
    """{'section': {'key': value}} -> TOML text (one level of tables, as granshock's configs)."""
    lines = []
    for section, table in config.items():
        if not isinstance(table, dict):
            raise ValueError(f"config: '{section}' must be a table (a dict of keys), found {type(table).__name__}")
        lines.append(f"[{section}]")
        lines += [f"{k} = {_toml_value(v, f'{section}.{k}')}" for k, v in table.items()]
        lines.append("")
    return "\n".join(lines)


class Simulation:
    """A homogeneous MD system in memory, driven from Python (HOOMD-style):

        sim = granshock.md.Simulation(f"{granshock.CONFIGS}/haff.toml", sets={"particles.count": 500})
        sim.run(until=2.0)                # to t = 2 tau (or collisions=10: per particle)
        r, v = sim.positions, sim.velocities   # (N, 3) numpy arrays [sigma], [sigma/tau]
        sim.thermo()                      # T_trans, T_rot, energies, collisions, max overlap

    `config` is a config file or a dict of tables ({'particles': {'count': 500}, ...}, the same
    keys as a file; a dict without run.end_time or run.collisions_per_particle gets
    run.end_time = 1e300: [run]'s stopping rule and intervals are not used, `run` is driven by the
    caller); `sets` overrides keys as `--set` does. The engine is the one `granshock md`
    runs, with the same config checks (ValueError naming the key). Wedge and continuum configs are
    run with granshock.md.run / granshock.continuum.solve. Arrays are copies taken at the end of
    the last `run` (an event-driven engine moves each particle only when it collides), in the
    engine's slot order; `ids` gives each row's particle id.
    """

    def __init__(self, config, sets=None):
        core = _need_core()
        if isinstance(config, dict):
            run = config.get("run", {})
            if "end_time" not in run and "collisions_per_particle" not in run and not any(
                    str(k).startswith(("run.end_time", "run.collisions_per_particle")) for k in _sets(sets)):
                # the stopping rule a config file must have; run() is the caller's, so any finite one
                config = dict(config, run=dict(run, end_time=1e300))
            self._sim = core.Simulation(_toml(config), True, _sets(sets))
        else:
            self._sim = core.Simulation(os.fspath(config), False, _sets(sets))

    def run(self, until=None, collisions=None):
        """Advance to simulated time `until` [tau], or by `collisions` pair collisions per particle,
        whichever comes first. Ctrl-C stops the engine at its next heartbeat (KeyboardInterrupt)."""
        inf = float("inf")
        self._sim.run(inf if until is None else float(until), inf if collisions is None else float(collisions))
        return self

    time = property(lambda self: self._sim.time, doc="simulated time [tau]")
    count = property(lambda self: self._sim.count, doc="number of particles")
    positions = property(lambda self: self._sim.positions(), doc="(N, 3) positions [sigma]")
    velocities = property(lambda self: self._sim.velocities(), doc="(N, 3) velocities [sigma/tau]")
    spins = property(lambda self: self._sim.spins(), doc="(N, 3) angular velocities [1/tau]")
    ids = property(lambda self: self._sim.ids(), doc="(N,) particle ids of the rows")
    box = property(lambda self: self._sim.box(), doc="{'lo', 'hi', 'periodic'} [sigma]")
    effective_config = property(lambda self: self._sim.effective_config, doc="the config as run (TOML text)")

    def thermo(self):
        """time, T_trans, T_rot, energy_mechanical, energy_dissipated, collisions, max_overlap (reduced units)."""
        return self._sim.thermo()

    def fields(self, bin=1.0, path=None):
        """The present state coarse-grained on x-y bins of about `bin` [sigma] over the box's whole
        depth (one sample, the fields schema of every run: volume_fraction, ux, uy, uz [m/s],
        T_xx ... T [m^2/s^2], pressure_kinetic [Pa], ...; no collisional pressure, which needs a
        time average) as an xarray.Dataset with dims (y, x). The library writes it as fields.h5
        (and fields.xdmf) at `path`, or in a temporary directory that is removed."""
        import tempfile
        import xarray as xr
        if path is not None:
            self._sim.write_fields(os.fspath(path), float(bin))
            return open_fields(path)
        with tempfile.TemporaryDirectory(prefix="granshock-fields-") as d:
            p = os.path.join(d, "fields.h5")
            self._sim.write_fields(p, float(bin))
            with xr.open_dataset(p, engine="h5netcdf") as ds:
                return ds.load()

    def write_snapshot(self, path):
        """snapshot.h5 as `granshock md` writes it (initial.lattice = "snapshot" starts from it)."""
        self._sim.write_snapshot(os.fspath(path))

    def __repr__(self):
        return f"<granshock.md.Simulation N={self.count} t={self.time:.6g} tau>"


def _run_dsmc(config, out, sets=None, quiet=True, force=False):
    """`granshock dsmc CONFIG --out OUT --set k=v ...` (a wedge config with [dsmc]); returns summary.json as a dict
    (force= as md.run)."""
    return _need_core().run_dsmc(os.fspath(config), os.fspath(out), _sets(sets), quiet, force)


dsmc = types.SimpleNamespace(run=_run_dsmc, __doc__="granshock.dsmc.run(config, out, sets=None, quiet=True, force=False)")

md = types.SimpleNamespace(run=_run_md, Simulation=Simulation,
                           __doc__="granshock.md.run(config, out, sets=None, quiet=True, resume=False, force=False); "
                                   "granshock.md.Simulation(config, sets=None)")
continuum = types.SimpleNamespace(solve=_solve,
                                  __doc__="granshock.continuum.solve(config, out, sets=None, quiet=True, resume=False)")


def _frame_array(frame):
    """The frame as the detector's counts, and the factor from the frame's intensity unit to them.
    Integer frames are counts (factor 1). A float frame is scaled onto the 16-bit range and rounded,
    as the detector's noise estimate works in whole counts: a frame in [0, 1] (the convention of
    skimage and ImageJ) by 65535, so that `frame / 65535` is the 16-bit frame exactly; any other
    float frame by 65535 / its largest |value|. (Float frames used to find no features, or the wrong
    ones, silently: issue 35.)"""
    import numpy as np
    if isinstance(frame, (str, os.PathLike)):
        raise ValueError("granshock.track.locate: give the frame as a 2-D array (read it with "
                         "imageio/tifffile/PIL, or run `granshock track` on files)")
    a = np.asarray(frame)
    if a.dtype.kind != "f" or a.ndim != 2:  # counts, or a shape the detector refuses by name
        return np.ascontiguousarray(a, dtype=np.float32), 1.0
    if not np.all(np.isfinite(a)):
        raise ValueError("granshock.track.locate: the float frame holds NaN or infinite pixels")
    top = float(np.max(np.abs(a))) if a.size else 0.0
    if not top > 0:
        raise ValueError("granshock.track.locate: the float frame is all zero")
    scale = 65535.0 if top <= 1.0 else 65535.0 / top
    return np.ascontiguousarray(np.rint(a * scale), dtype=np.float32), scale


def _whole(where, name, v, allow_none=True):
    """A whole-number argument in [0, 2^31) (None: 0 where allowed), else ValueError naming it."""
    import numpy as np
    if v is None and allow_none:
        return 0
    if isinstance(v, (bool, np.bool_)) or not (isinstance(v, (int, np.integer)) or
                                                (isinstance(v, float) and v.is_integer())):
        raise ValueError(f"granshock.track.{where}: {name}: expected a whole number, found {v!r}")
    if not 0 <= v < 2**31:
        raise ValueError(f"granshock.track.{where}: {name}: expected a whole number in [0, 2^31), found {v!r}")
    return int(v)


def _locate(raw_image, diameter, minmass=None, maxsize=None, separation=None, noise_size=1,
            smoothing_size=None, threshold=None, invert=False, percentile=0, topn=None,
            preprocess=True, characterize=True, refine="centroid", frame_no=None):
    """Features of one frame (a 2-D array, rows = y) as a pandas DataFrame, trackpy.locate's
    arguments and columns: y, x [px, origin at the centre of pixel (0, 0)], mass, size (radius of
    gyration), ecc, signal, raw_mass, ep (static error, px) (only y, x, mass with
    characterize=False; width too with refine="gaussian"; frame when frame_no is given).

    The arguments mean what trackpy's mean: diameter [px, odd]; minmass, threshold in the frame's
    intensity unit (None: 0 and 4.5 x the band-passed noise); maxsize [px]; separation [px] (None:
    diameter/2 + 1, where trackpy takes diameter + 1: grains that touch, 1 diameter apart, stay
    two features); noise_size [px]; smoothing_size, the boxcar's side [px, odd] (None: diameter);
    percentile (trackpy's default 64 floors the maxima; 0, granshock's default: the noise
    threshold alone); topn; preprocess (False: the frame is already band-passed); invert.
    refine: "centroid" or "gaussian" (joint Gaussian fits of overlapping spots). Float frames are
    scaled onto 16-bit counts (see _frame_array). The same detection as `granshock track`'s
    [detect] keys, which have these names."""
    import pandas as pd
    if not isinstance(refine, str):
        raise ValueError(f"granshock.track.locate: refine: expected \"centroid\" or \"gaussian\", found {refine!r}")
    opts = dict(diameter=_whole("locate", "diameter", diameter, allow_none=False),
                separation=_whole("locate", "separation", separation),
                smoothing_size=_whole("locate", "smoothing_size", smoothing_size),
                topn=_whole("locate", "topn", topn), noise_size=float(noise_size), percentile=float(percentile),
                maxsize=0.0 if maxsize is None else float(maxsize), preprocess=bool(preprocess), invert=bool(invert), refine=refine)
    counts, scale = _frame_array(raw_image)
    # threshold and minmass are in the frame's own intensity unit, as the mass and signal returned
    opts["threshold"] = (0.0 if threshold is None else float(threshold)) * scale
    opts["minmass"] = (0.0 if minmass is None else float(minmass)) * scale
    d = _need_core().locate(counts, opts)
    stats = d.pop("stats")
    if scale != 1.0:
        for k in ("mass", "signal", "raw_mass"):
            d[k] = d[k] / scale
        stats = dict(stats, intensity_scale=scale)
    if refine != "gaussian":
        d.pop("width")
    if not characterize:
        for k in ("size", "ecc", "signal", "raw_mass", "ep", "width"):
            d.pop(k, None)
    df = pd.DataFrame(d)
    if frame_no is not None:
        df["frame"] = int(frame_no)
    df.attrs["detection"] = stats
    return df


def _batch(frames, diameter, **kw):
    """locate() over a sequence of frames; one DataFrame with a frame column (0, 1, ...)."""
    import pandas as pd
    parts = [_locate(f, diameter, frame_no=k, **kw) for k, f in enumerate(frames)]
    if parts:
        return pd.concat(parts, ignore_index=True)
    cols = ["y", "x", "mass"] + ([] if kw.get("characterize", True) is False else
                                 ["size", "ecc", "signal", "raw_mass", "ep"])
    return pd.DataFrame(columns=cols + ["frame"])


def _link(f, search_range, pos_columns=None, t_column="frame", memory=0, predictor="flow",
          flow_cell=64.0, first_range=0.0, strategy="optimal"):
    """Link features into tracks, trackpy.link's arguments: f a DataFrame with the frame column
    t_column and the positions pos_columns (default ["x", "y"], px); returns a copy (its index
    kept) with a 'particle' column. memory: a track unseen for up to this many frames may take a
    feature again (gap closing, trackpy's meaning). predictor: "flow" (granshock's: each feature
    looked for where its own last step or the local mean flow puts it, whichever has predicted
    its track better; first_range for the first step, 0: 3 x search_range) or "none" (trackpy's
    default: within search_range of where it was). strategy "optimal" solves each subnetwork of
    competing features for the least sum of squared distances (trackpy's criterion); "greedy"
    takes pairs in order of distance. The same linker as `granshock track`'s [link] keys."""
    import numpy as np
    if not hasattr(f, "columns"):
        raise TypeError("granshock.track.link: f must be a pandas DataFrame with frame, x, y "
                        f"columns (as batch() returns), found {type(f).__name__}")
    if predictor is not None and not isinstance(predictor, str):
        raise ValueError("granshock.track.link: predictor: expected \"flow\" or \"none\" (trackpy's "
                         f"predictor objects are not taken), found {predictor!r}")
    pos = list(pos_columns) if pos_columns is not None else ["x", "y"]
    if len(pos) != 2:
        raise ValueError(f"granshock.track.link: pos_columns: expected two columns (x, y), found {pos!r}")
    for c in [t_column] + pos:
        if c not in f.columns:
            raise ValueError(f"granshock.track.link: the features need a '{c}' column (batch() gives frame, x, y)")
    mem = _whole("link", "memory", memory)
    df = f.copy()
    frames = df[t_column].to_numpy()
    if len(frames) and (np.any(frames < 0) or np.any(frames != np.round(frames))):
        raise ValueError(f"granshock.track.link: '{t_column}' must hold whole numbers >= 0")
    order = np.argsort(frames, kind="stable")
    first = int(frames.min()) if len(frames) else 0
    last = int(frames.max()) if len(frames) else -1
    xy = df[pos].to_numpy(dtype=float).reshape(-1, 2)
    groups, rows = [], []
    sorted_frames = frames[order]
    for k in range(first, last + 1):  # every frame between the first and the last, empty ones too
        lo, hi = np.searchsorted(sorted_frames, [k, k + 1])
        idx = order[lo:hi]
        rows.append(idx)
        groups.append(xy[idx])
    ids = _need_core().link(groups, float(search_range), float(flow_cell), float(first_range),
                            str(strategy), mem, "flow" if predictor is None else predictor)
    particle = np.empty(len(df), dtype=np.int64)
    for idx, got in zip(rows, ids):
        particle[idx] = got
    df["particle"] = particle
    return df


track = types.SimpleNamespace(locate=_locate, batch=_batch, link=_link,
                              __doc__="granshock.track.locate(raw_image, diameter, ...), batch(frames, diameter, ...), "
                                      "link(f, search_range, memory=0, ...): trackpy's arguments and column names")


def read_tracks(path):
    """tracks.h5 (`granshock track`) as a pandas DataFrame: frame, particle (the track id), x, y [px,
    as locate() gives them], mass, size, ecc, signal, raw_mass, ep, x_sigma, y_sigma [sigma],
    vx_sigma_s, vy_sigma_s [sigma/s] (x_origin_px ... vy_px_s when tracked without a pixel size),
    x_m, y_m [m], vx_ms, vy_ms [m/s]; the file's attributes (frame_interval_s, sigma_m,
    calibration, coordinate_system) and the columns' units in .attrs (granshock.io.read_tracks)."""
    return io.read_tracks(path)


def read_trajectory(path):
    """trajectory.h5 (H5MD 1.1) as a dict of numpy arrays: time, step, id [T, N], position, velocity,
    angular_velocity [T, N, 3], box, parameters (see granshock.io.read_trajectory)."""
    return io.read_trajectory(path)


def _wedge_arg(wedge):
    if wedge is None:
        return []
    try:
        v = [float(x) for x in wedge]
    except TypeError:
        raise TypeError(f"wedge: expected (height, half_angle_deg, apex_x) in (sigma, deg, sigma), "
                        f"found {wedge!r}") from None
    return v


def run_regime_map(out, mach=(2, 4, 7), nu=(0.018, 0.05, 0.1), e=(0.97, 0.90), window=2.0, cell=2.0,
               kn_max=0.1, jobs=1, resume=False, configs=None, figure=True):
    """The regime map in this process (what `granshock paper` runs beside its stages): the
    theory-matched MD over inflow Mach x volume fraction x e against the Jenkins-Richman continuum,
    rms differences in the Fig. 2 window (all bins, and Kn < kn_max). `window` [s] is the MD's
    averaging window, `cell` [sigma] the continuum's; `jobs` points' continuum runs at a time
    (forked processes). Writes OUT/regime.csv, regime.json and, with figure=True, regime_map.png;
    returns regime.json as a dict."""
    reg = _need_core().regime_map(os.fspath(configs or CONFIGS), os.fspath(out), [float(v) for v in mach],
                                  [float(v) for v in nu], [float(v) for v in e], window=float(window),
                                  cell=float(cell), kn_max=float(kn_max), jobs=int(jobs), resume=bool(resume))
    if figure:
        from .regime_map import figure as _figure
        _figure(reg["points"], reg["axes"], os.path.join(os.fspath(out), "regime_map.png"))
    return reg


def compare(a, b, region="all", kn_max=0.0, wedge=None, distance=5.0, tip_radius=5.0):
    """`granshock compare A B --region R --kn-max K [--wedge H,ANGLE,APEX_X]`: compare.json as a dict
    (per-field metrics under 'fields'). `wedge=(height, half_angle_deg, apex_x)` [sigma, deg, sigma]
    for files that record none (a region other than 'all' needs one)."""
    return _need_core().compare(os.fspath(a), os.fspath(b), region, float(kn_max), _wedge_arg(wedge),
                                float(distance), float(tip_radius))


def shock(path, wedge=None, rows=-70.0):
    """`granshock shock FIELDS [--wedge H,ANGLE,APEX_X] [--rows Y0]`: shock.json as a dict (angles
    [deg], jumps, stand-off [sigma], fans). `wedge=` as for compare."""
    return _need_core().shock(os.fspath(path), _wedge_arg(wedge), float(rows))


def effective_restitution(restitution, friction, tangential_restitution, samples=200000, seed=2002):
    """e_eff of rough frictional grains (Jenkins & Zhang's definition, docs/theory.md 10)."""
    return _need_core().effective_restitution(restitution, friction, tangential_restitution, samples, seed)


def read_fields(path):
    """fields.h5 as a dict of numpy arrays (x, y, count, every field and <name>_stderr) plus 'attrs'."""
    return io.read_fields(path)


def open_fields(path):
    """fields.h5 as an xarray.Dataset: dimensions (y, x) with their coordinates (bin centres, sigma
    from the wedge tip; the file's HDF5 dimension scales), every field and <name>_stderr a data
    variable with its 'units' attribute, the file's root attributes (format, source, config,
    averaging_window_s, samples, ...) as the Dataset's. The same as
    xarray.open_dataset(path, engine="h5netcdf") (Debian: python3-xarray, python3-h5netcdf)."""
    import xarray as xr
    return xr.open_dataset(path, engine="h5netcdf")


def read_summary(run_dir):
    return io.read_summary(run_dir)


if _core is not None:
    atexit.register(_core._finalize)
