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
    """tracks.h5 -> pandas DataFrame with trackpy's meanings: frame, particle (the track id), x, y
    (pixel positions, as locate() gives them), mass, size, ecc, signal, raw_mass, ep; the
    calibrated positions and velocities as x_sigma, y_sigma, vx_sigma_s, vy_sigma_s (or, tracked
    without a pixel size, x_origin_px, y_origin_px, vx_px_s, vy_px_s: px from the origin, y up) and
    x_m, y_m, vx_ms, vy_ms; .attrs holds the file's attributes and 'units' per column. (The file's
    own datasets keep their names: x_px, y_px, and x, y for the calibrated positions.)"""
    import h5py
    import pandas as pd
    with h5py.File(path, "r") as f:
        fmt = str(_text(f.attrs.get("format", "")))
        if not fmt.startswith("granshock-tracks"):
            raise ValueError(f"{path}: not a granshock tracks file (format attribute {fmt!r})")
        calibrated = int(f.attrs.get("calibrated", 1)) != 0
        cal = (("x_sigma", "y_sigma", "vx_sigma_s", "vy_sigma_s") if calibrated else
               ("x_origin_px", "y_origin_px", "vx_px_s", "vy_px_s"))
        name = {"id": "particle", "x_px": "x", "y_px": "y", "x": cal[0], "y": cal[1], "vx": cal[2], "vy": cal[3]}
        cols = ["frame", "id", "y_px", "x_px", "mass", "size", "ecc", "signal", "raw_mass", "ep", "x", "y", "vx",
                "vy", "x_m", "y_m", "vx_ms", "vy_ms"]
        data = {name.get(c, c): f[c][()] for c in cols if c in f}
        units = {name.get(c, c): str(_text(f[c].attrs.get("units", ""))) for c in cols if c in f}
        df = pd.DataFrame(data)
        df.attrs = {k: _text(v) for k, v in f.attrs.items()}
        df.attrs["units"] = units
        return df


def read_trajectory(path):
    """trajectory.h5 (H5MD 1.1, written with [output] trajectory_interval) -> dict of numpy arrays:
    time [T] (tau), step [T], id [T, N] (-1 where a row is empty), position, velocity,
    angular_velocity [T, N, 3] (sigma, sigma/tau, 1/tau; NaN where empty), image [T, N, 3] (the
    periodic images: position + image * box["edges"] is the unwrapped position; absent from files
    written before it), box (edges, origin, boundary) and parameters (config, sigma_m, tau_s,
    mass_kg, frame_interval_tau, frame_interval_s)."""
    import h5py
    with h5py.File(path, "r") as f:
        if "h5md" not in f or "particles/all/position/value" not in f:
            raise ValueError(f"{path}: not an H5MD trajectory with particles/all/position")
        g = f["particles/all"]
        out = {"time": g["position/time"][()], "step": g["position/step"][()], "id": g["id/value"][()]}
        for k in ("position", "velocity", "angular_velocity", "image"):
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
