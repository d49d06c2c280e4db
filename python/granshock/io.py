"""Readers for granshock run directories. The only module that parses granshock's files.

    from granshock import io
    s = io.read_summary("out/box")        # dict
    t = io.read_thermo("out/box")         # dict of numpy arrays, one per column
    p = io.read_snapshot("out/box/snapshot.h5")
    t = io.read_tracks("out/track/tracks.h5")   # pandas DataFrame
"""
import json
import os

import numpy as np


def read_summary(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        return json.load(f)


def read_thermo(run_dir):
    path = os.path.join(run_dir, "thermo.csv")
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: {data.shape[1]} columns, header names {len(header)}")
    return {name: data[:, k] for k, name in enumerate(header)}


def read_snapshot(path):
    import h5py
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format", b"")
        fmt = fmt.decode() if isinstance(fmt, bytes) else str(fmt)
        if not fmt.startswith("granshock-"):
            raise ValueError(f"{path}: not a granshock snapshot (format attribute {fmt!r})")
        out = {k: f["particles"][k][()] for k in f["particles"]}
        out["time"] = float(f.attrs["time"])
        out["box_lo"], out["box_hi"] = f["box/lo"][()], f["box/hi"][()]
        return out


def read_fields(path):
    """fields.h5 -> dict of numpy arrays ([iy, ix] for fields; x, y 1-D in sigma from the tip)."""
    import h5py
    with h5py.File(path, "r") as f:
        fmt = f.attrs.get("format", b"")
        fmt = fmt.decode() if isinstance(fmt, bytes) else str(fmt)
        if not fmt.startswith("granshock-fields"):
            raise ValueError(f"{path}: not a granshock fields file (format attribute {fmt!r})")
        names = [k for k in f.keys() if isinstance(f[k], h5py.Dataset)]  # the group "raw" holds the sums
        out = {k: f[k][()] for k in names}
        out["units"] = {k: (f[k].attrs["units"].decode() if isinstance(f[k].attrs.get("units", ""), bytes)
                            else str(f[k].attrs.get("units", ""))) for k in names}
        # the file's root attributes (format, source, config, state, ...), strings as str
        out["attrs"] = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        return out


def _text(v):
    return v.decode() if isinstance(v, bytes) else v


def read_tracks(path):
    """tracks.h5 -> pandas DataFrame (frame, particle = track id, positions, velocities, mass, size,
    signal); .attrs holds the file's attributes and 'units' per column."""
    import h5py
    import pandas as pd
    with h5py.File(path, "r") as f:
        fmt = str(_text(f.attrs.get("format", "")))
        if not fmt.startswith("granshock-tracks"):
            raise ValueError(f"{path}: not a granshock tracks file (format attribute {fmt!r})")
        cols = ["frame", "id", "x_px", "y_px", "x", "y", "vx", "vy", "x_m", "y_m", "vx_ms", "vy_ms", "mass", "size",
                "signal"]
        data = {("particle" if c == "id" else c): f[c][()] for c in cols if c in f}
        units = {("particle" if c == "id" else c): str(_text(f[c].attrs.get("units", ""))) for c in cols if c in f}
        df = pd.DataFrame(data)
        df.attrs = {k: _text(v) for k, v in f.attrs.items()}
        df.attrs["units"] = units
        return df


def read_trajectory(path):
    """trajectory.h5 (H5MD 1.1, written with [output] trajectory_interval) -> dict of numpy arrays:
    time [T] (tau), step [T], id [T, N] (-1 where a row is empty), position, velocity,
    angular_velocity [T, N, 3] (sigma, sigma/tau, 1/tau; NaN where empty), box (edges, origin,
    boundary) and parameters (config, sigma_m, tau_s, mass_kg)."""
    import h5py
    with h5py.File(path, "r") as f:
        if "h5md" not in f or "particles/all/position/value" not in f:
            raise ValueError(f"{path}: not an H5MD trajectory with particles/all/position")
        g = f["particles/all"]
        out = {"time": g["position/time"][()], "step": g["position/step"][()], "id": g["id/value"][()]}
        for k in ("position", "velocity", "angular_velocity"):
            if k in g:
                out[k] = g[k + "/value"][()]
        b = g["box"]
        edges = b.get("edges")
        if isinstance(edges, h5py.Group):  # the time-dependent element: the box of frame 0
            edges = np.diagonal(edges["value"][0]).copy() if edges["value"].shape[0] else None
        elif edges is not None:  # trajectories of earlier granshock versions: a fixed dataset
            edges = edges[()]
        out["box"] = {"edges": edges,
                      "origin": b.attrs.get("granshock_origin"),
                      "boundary": [str(_text(x)) for x in b.attrs["boundary"]]}
        out["parameters"] = {k: _text(v) for k, v in f["parameters"].attrs.items()} if "parameters" in f else {}
        return out
