"""The lean process (issue #36): only the implicit continuum maps PETSc. The MD, DSMC, tracking
and the explicit continuum run without it; the first implicit solve opens the plugin
(src/continuum/implicit_plugin.hpp). Checked in a fresh interpreter's /proc/self/maps and, for the
executable, in the dynamic linker's own record of what it loaded (LD_DEBUG=files)."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CONFIGS = os.path.join(ROOT, "configs")
BUILD = os.environ.get("GRANSHOCK_BUILD", os.path.join(ROOT, "build"))
GS = os.path.join(BUILD, "granshock")

PROBE = r"""
import json, sys, granshock
def mapped():
    with open("/proc/self/maps") as f:
        libs = {l.split()[-1] for l in f if ".so" in l}
    return {"petsc": any("libpetsc" in l for l in libs), "plugin": any("libgranshock_implicit" in l for l in libs),
            "hdf5": sorted({os.path.basename(l).split(".so")[0] for l in libs if "libhdf5" in l and "_hl" not in l})}
import os
out = sys.argv[1]
seen = {}
granshock.md.run(os.path.join(sys.argv[2], "box.toml"), out=os.path.join(out, "md"),
                 sets={"run.end_time": 2.0, "run.progress": False})
seen["md"] = mapped()
granshock.continuum.solve(os.path.join(sys.argv[2], "paper", "continuum.toml"), out=os.path.join(out, "explicit"),
                          sets={"continuum.cell": 4, "continuum.solver": "explicit", "run.max_time": 0.01,
                                "run.progress": False})
seen["explicit"] = mapped()
granshock.continuum.solve(os.path.join(sys.argv[2], "paper", "continuum.toml"), out=os.path.join(out, "implicit"),
                          sets={"continuum.cell": 4, "run.progress": False})
seen["implicit"] = mapped()
print(json.dumps(seen))
"""


def test_python_maps_petsc_only_for_the_implicit_solve(tmp_path):
    import json
    r = subprocess.run([sys.executable, "-c", PROBE, str(tmp_path), CONFIGS], capture_output=True, text=True,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert r.returncode == 0, r.stderr
    seen = json.loads(r.stdout.strip().splitlines()[-1])
    assert not seen["md"]["petsc"] and not seen["md"]["plugin"], seen
    assert not seen["explicit"]["petsc"], seen
    # the test can fail the other way too: the implicit solve did load it
    assert seen["implicit"]["petsc"] and seen["implicit"]["plugin"], seen
    assert seen["md"]["hdf5"] == ["libhdf5_serial"], seen  # one HDF5 library, not two


def loaded_by(cmd, tmp_path):
    """The shared objects the dynamic linker opened for `cmd` (its LD_DEBUG=files record)."""
    log = tmp_path / "ld"
    env = dict(os.environ, LD_DEBUG="files", LD_DEBUG_OUTPUT=str(log), OMP_NUM_THREADS="1")
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    text = "".join(open(tmp_path / f).read() for f in os.listdir(tmp_path) if f.startswith("ld."))
    for f in os.listdir(tmp_path):
        if f.startswith("ld."):
            os.remove(tmp_path / f)
    assert "file=" in text, "LD_DEBUG recorded nothing"
    return text


def test_the_executable_opens_petsc_only_for_the_implicit_solve(tmp_path):
    md = loaded_by([GS, "md", os.path.join(CONFIGS, "box.toml"), "--set", "run.end_time=2", "--quiet",
                    "--out", str(tmp_path / "md")], tmp_path)
    assert "libpetsc" not in md and "libgranshock_implicit" not in md
    assert "libhdf5_openmpi" not in md
    cont = loaded_by([GS, "continuum", os.path.join(CONFIGS, "paper", "continuum.toml"), "--set", "continuum.cell=4",
                      "--quiet", "--out", str(tmp_path / "c")], tmp_path)
    assert "libgranshock_implicit" in cont and "libpetsc" in cont


def test_a_missing_plugin_is_a_clear_error(tmp_path):
    """Without the plugin an implicit solve fails (exit 2, as every error) naming it, the folder
    tried and the explicit solver; the explicit solver still runs."""
    env = dict(os.environ, GRANSHOCK_PLUGIN_DIR=str(tmp_path / "nowhere"), OMP_NUM_THREADS="1")
    args = [GS, "continuum", os.path.join(CONFIGS, "paper", "continuum.toml"), "--set", "continuum.cell=4", "--quiet"]
    r = subprocess.run(args + ["--out", str(tmp_path / "c")], capture_output=True, text=True, env=env)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "libgranshock_implicit.so" in r.stderr and str(tmp_path / "nowhere") in r.stderr, r.stderr
    assert 'continuum.solver = "explicit"' in r.stderr, r.stderr
    r = subprocess.run(args + ["--set", "continuum.solver=explicit", "--set", "run.max_time=0.01",
                               "--out", str(tmp_path / "e")], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
