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
CONFIGS = os.path.join(_ROOT, "configs")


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


def _run_md(config, out, sets=None, quiet=True, resume=False):
    """`granshock md CONFIG --out OUT --set k=v ...` (wedge or homogeneous MD); returns summary.json as a dict."""
    return _need_core().run_md(os.fspath(config), os.fspath(out), _sets(sets), quiet, resume)


def _solve(config, out, sets=None, quiet=True, resume=False):
    """`granshock continuum CONFIG --out OUT --set k=v ...`; returns summary.json as a dict."""
    return _need_core().run_continuum(os.fspath(config), os.fspath(out), _sets(sets), quiet, resume)


md = types.SimpleNamespace(run=_run_md, __doc__="granshock.md.run(config, out, sets=None, quiet=True, resume=False)")
continuum = types.SimpleNamespace(solve=_solve,
                                  __doc__="granshock.continuum.solve(config, out, sets=None, quiet=True, resume=False)")


def compare(a, b, region="all", kn_max=0.0):
    """`granshock compare A B --region R --kn-max K`: per-field metrics (dict, as compare.json's 'fields')."""
    return _need_core().compare(os.fspath(a), os.fspath(b), region, float(kn_max))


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
