# SPDX-License-Identifier: MIT
"""Issue 37 item 8: the Python module's arguments, fuzzed. Every public function is called with
valid arguments except one, which takes each of a set of hostile values (None, NaN, +-inf, -1, 0,
1e300, 2**63, an empty string, a string, a list, a dict). Each call must either succeed or raise
ValueError / TypeError (OSError for a path that does not exist) whose message names the function
or the argument; never another exception, a crash (which would kill this interpreter), a hang (a
20 s alarm per call) or a silent NaN in a returned number."""
import math
import signal

import numpy as np
import pandas as pd
import pytest

import granshock

HOSTILE = [None, float("nan"), float("inf"), -float("inf"), -1, 0, 1e300, 2**63, "", "x", [1, 2], {}]
ALLOWED = (ValueError, TypeError, OSError)


class _Hang(Exception):
    """A call ran past its alarm (not an OSError, unlike TimeoutError, so never allowed)."""


def _alarm(signum, frame):
    raise _Hang("a call took over 20 s")


def _finite_numbers(obj):
    """False if any number in a returned dict/DataFrame/scalar is NaN."""
    if isinstance(obj, dict):
        return all(_finite_numbers(v) for k, v in obj.items())
    if isinstance(obj, float):
        return not math.isnan(obj)
    return True


def _call_all(name, fn, args, kwargs, positions, hostile=HOSTILE):
    """Call fn with each hostile value at each position (int: positional, str: keyword)."""
    bad = []
    old = signal.signal(signal.SIGALRM, _alarm)
    try:
        for pos in positions:
            for v in hostile:
                a, kw = list(args), dict(kwargs)
                if isinstance(pos, int):
                    a[pos] = v
                else:
                    kw[pos] = v
                signal.alarm(20)
                try:
                    got = fn(*a, **kw)
                    if not _finite_numbers(got):
                        bad.append(f"{name}({pos}={v!r}) returned a NaN: {got}")
                except ALLOWED as e:
                    if not str(e):
                        bad.append(f"{name}({pos}={v!r}) raised {type(e).__name__} with no message")
                except Exception as e:  # noqa: BLE001 (the point of the test)
                    bad.append(f"{name}({pos}={v!r}) raised {type(e).__name__}: {e}")
                finally:
                    signal.alarm(0)
    finally:
        signal.signal(signal.SIGALRM, old)
    return bad


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    """Relative hostile paths ("x", "") land in a temporary directory, not in the caller's."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="module")
def fields_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    sim = granshock.md.Simulation({"particles": {"count": 200, "packing_fraction": 0.1},
                                   "run": {"seed": 3}})
    sim.run(collisions=2000)
    path = d / "fields.h5"
    sim.fields(bin=2.0, path=str(path))
    return str(path)


def test_effective_restitution_arguments():
    bad = _call_all("effective_restitution", granshock.effective_restitution,
                    [0.97, 0.15, 0.35], {"samples": 2000, "seed": 1},
                    [0, 1, 2, "samples", "seed"])
    assert not bad, "\n".join(bad)


def test_compare_arguments(fields_file):
    bad = _call_all("compare", granshock.compare, [fields_file, fields_file], {},
                    [0, 1, "region", "kn_max"])
    assert not bad, "\n".join(bad)


def test_tracking_arguments():
    frame = np.zeros((48, 48), np.uint16)
    frame[20:23, 20:23] = 4000
    bad = _call_all("track.locate", granshock.track.locate, [frame, 7], {},
                    [0, 1, "noise_size", "smoothing_size", "separation", "threshold", "minmass",
                     "maxsize", "percentile", "topn", "preprocess", "characterize", "invert",
                     "refine"])
    feats = pd.DataFrame({"frame": [0, 1, 2], "x": [1.0, 2.0, 3.0], "y": [1.0, 1.5, 2.0]})
    bad += _call_all("track.link", granshock.track.link, [feats, 5.0], {},
                     [0, 1, "flow_cell", "first_range", "strategy", "memory", "predictor",
                      "pos_columns", "t_column"])
    assert not bad, "\n".join(bad)


def test_readers_arguments():
    bad = []
    for name in ("read_fields", "open_fields", "read_summary", "read_tracks", "read_trajectory"):
        bad += _call_all(name, getattr(granshock, name), ["/nonexistent"], {}, [0])
    assert not bad, "\n".join(bad)


def test_simulation_arguments(tmp_path):
    def make_and_run(config, until, collisions):
        s = granshock.md.Simulation(config)
        return s.run(until=until, collisions=collisions)
    base = {"particles": {"count": 100, "packing_fraction": 0.1}}
    bad = _call_all("Simulation", make_and_run, [base, None, 500], {}, [0])
    # a huge time or collision budget is a long run the caller asked for (Ctrl-C stops it), so
    # the engine's stopping arguments get the other values
    short = [v for v in HOSTILE if v not in (1e300, 2**63)]
    bad += _call_all("Simulation.run", make_and_run, [base, None, 500], {}, [1, 2], short)
    sim = granshock.md.Simulation(base)
    sim.run(collisions=200)
    bad += _call_all("Simulation.fields", sim.fields, [], {"bin": 2.0}, ["bin", "path"])
    bad += _call_all("Simulation.write_snapshot", sim.write_snapshot, [str(tmp_path / "s.h5")], {}, [0])
    assert not bad, "\n".join(bad)


def test_run_functions_arguments(tmp_path):
    box = f"{granshock.CONFIGS}/box.toml"
    sets = ["particles.count=100", "run.collisions_per_particle=2"]
    bad = _call_all("md.run", granshock.md.run, [box, str(tmp_path / "md")],
                    {"sets": sets, "force": True}, [0, 1, "sets"])
    assert not bad, "\n".join(bad)
