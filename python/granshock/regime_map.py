#!/usr/bin/python3
"""Where does the kinetic-theory continuum hold for supersonic granular flow?

The theory-matched MD (configs/paper/wedge_matched.toml: smooth spheres, smooth wedge, elastic
smooth plates) against the Jenkins-Richman continuum, each continuum run with its inlet and g from
its own MD run, over inflow Mach x inflow volume fraction x restitution; rms relative differences
in the paper's Fig. 2 window, over all its bins and over the bins where both Knudsen numbers are
below --kn-max.

usage:
  /usr/bin/python3 python/granshock/regime_map.py --out runs/regime [--configs configs]
      [--mach 2,4,7] [--nu 0.018,0.05,0.1] [--e 0.97,0.90] [--window 2] [--cell 2] [--kn-max 0.1]
      [--jobs 2] [--resume]
  /usr/bin/python3 python/granshock/regime_map.py --figure-only runs/regime

The map runs in this process through the granshock module (granshock.run_regime_map: the library
function `granshock paper` calls too, src/paper/regime_map.hpp):
  1. the MD sweep of configs/paper/wedge_matched.toml over inflow.mach x inflow.volume_fraction x
     collision.restitution with sample.window = W                          -> OUT/md/point-NNN
  2. per point, the continuum (configs/paper/continuum.toml, continuum.cell = C, the point's e,
     inflow.from_fields and gravity.from_summary from its MD run)           -> OUT/continuum/...
  3. per point, the comparison in the window (all bins, and Kn below --kn-max) -> OUT/compare/...
writes OUT/regime.csv and OUT/regime.json; this script then draws OUT/regime_map.png
(--figure-only: the figure alone, from an existing OUT/regime.json).
"""
import argparse
import json
import os
import sys

import numpy as np
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock.figure_check import save as save_figure  # noqa: E402

FIELDS = ["volume_fraction", "ux", "uy", "T"]


def floats(s):
    return [float(v) for v in s.split(",") if v]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out")
    ap.add_argument("--figure-only", metavar="DIR", help="draw DIR/regime_map.png from DIR/regime.json")
    ap.add_argument("--configs", default=None, help="the configs directory (default: granshock.CONFIGS)")
    ap.add_argument("--mach", default="2,4,7")
    ap.add_argument("--nu", default="0.018,0.05,0.1")
    ap.add_argument("--e", default="0.97,0.90")
    ap.add_argument("--window", type=float, default=2.0, help="MD averaging window [s]")
    ap.add_argument("--cell", type=float, default=2.0, help="continuum cell [sigma]")
    ap.add_argument("--kn-max", type=float, default=0.1)
    ap.add_argument("--resume", action="store_true", help="keep finished MD points and continuum runs")
    ap.add_argument("--jobs", type=int, default=1,
                    help="continuum runs and comparisons of the points at a time (default 1)")
    a = ap.parse_args()
    if a.figure_only:
        reg = json.load(open(os.path.join(a.figure_only, "regime.json")))
        figure(reg["points"], reg["axes"], os.path.join(a.figure_only, "regime_map.png"))
        print(os.path.join(a.figure_only, "regime_map.png"))
        return
    if not a.out:
        sys.exit("regime_map: --out DIR is required (or --figure-only DIR)")
    if a.jobs < 1:
        sys.exit(f"regime_map: --jobs expects a positive number of processes, found {a.jobs}")
    axes = {}
    for name, key, vals in (("--mach", "mach", a.mach), ("--nu", "volume_fraction", a.nu), ("--e", "restitution", a.e)):
        try:
            axes[key] = floats(vals)
            if not axes[key]:
                raise ValueError
        except ValueError:
            sys.exit(f"regime_map: {name} expects comma-separated numbers, found '{vals}'")
    import granshock
    if granshock._core is None:
        sys.exit(f"regime_map: the granshock module is not built ({granshock._core_error})")
    reg = granshock.run_regime_map(a.out, axes["mach"], axes["volume_fraction"], axes["restitution"], window=a.window,
                               cell=a.cell, kn_max=a.kn_max, jobs=a.jobs, resume=a.resume, configs=a.configs)
    print(f"regime_map: {len(reg['points'])} points; wrote {a.out}/regime.csv, regime.json, regime_map.png")


def edges(values, log):
    """Cell edges around sorted points on a real axis (midpoints, geometric on a log axis)."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    if len(v) == 1:  # one point: a cell of +-20 % (+-0.2 in log), not one reaching below zero
        half = 0.2 if log else (0.2 * abs(v[0]) or 0.5)
        mid = np.array([v[0] - half, v[0] + half])
    else:
        inner = 0.5 * (v[1:] + v[:-1])
        mid = np.concatenate([[2 * v[0] - inner[0]], inner, [2 * v[-1] - inner[-1]]])
    return np.exp(mid) if log else mid


def grid_panel(ax, grid, xs, nus, xlabel, title, cmap, vmin, vmax, log_x=False):
    """One heat map of a sweep: grid[i, j] over inflow volume fraction nus[i] and xs[j], each cell
    at its real value (log_x for the Mach axis, a linear volume-fraction axis; the cells used to be
    evenly spaced categories whatever the values)."""
    im = ax.pcolormesh(edges(xs, log_x), edges(nus, False), grid, cmap=cmap, vmin=vmin, vmax=vmax)
    if log_x:
        ax.set_xscale("log")
    ax.set_xticks(xs, [f"{x:g}" for x in xs])
    ax.minorticks_off()
    ax.set_yticks(nus, [f"{n:g}" for n in nus])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("inflow volume fraction")
    ax.set_title(title, fontsize=9)
    return im


def figure(rows, axes, path):
    """The map's heat maps from regime.json's rows and axes (mach, volume_fraction, restitution,
    kn_max)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    machs, nus, es = sorted(axes["mach"]), sorted(axes["volume_fraction"]), axes["restitution"]
    kn_max = axes["kn_max"]
    fig, axes = plt.subplots(2, len(es), figsize=(4.6 * len(es) + 1.2, 7.6), squeeze=False, constrained_layout=True)
    im = None
    for col, e in enumerate(es):
        for rr, tag in enumerate(("", "_kn")):
            ax = axes[rr][col]
            grid = np.full((len(nus), len(machs)), np.nan)
            labels = []
            for r in rows:
                if r.get("restitution") != e:
                    continue
                i, j = nus.index(r["volume_fraction"]), machs.index(r["mach"])
                vals = [r.get(f"rms_{f}{tag}") for f in FIELDS]
                vals = [v for v in vals if isinstance(v, (int, float))]
                if vals:
                    grid[i, j] = 100 * max(vals)
                txt = "\n".join(f"{f[:2] if f != 'volume_fraction' else 'nu'} {100 * r[f'rms_{f}{tag}']:.0f}"
                                for f in FIELDS if isinstance(r.get(f"rms_{f}{tag}"), (int, float)))
                if not txt:
                    steady = r.get("continuum_state") in ("steady", "not_steady")
                    txt = f"no bin with\nKn < {kn_max:g}" if tag and steady else str(r.get("continuum_state", "?"))
                labels.append((j, i, txt, np.isfinite(grid[i, j]) and grid[i, j] > 100))
            im = grid_panel(ax, grid, machs, nus, "inflow Mach number",
                            f"e = {e:g}, " + ("all window bins" if not tag else f"bins with Kn < {kn_max:g}"),
                            "magma_r", 0, 150, log_x=True)
            for j, i, txt, dark in labels:
                ax.text(machs[j], nus[i], txt, ha="center", va="center", fontsize=8, color="w" if dark else "k")
    # one colour bar for every panel (all share the 0-150 % scale; there were four identical ones)
    fig.colorbar(im, ax=axes.ravel().tolist(), label="largest rms difference [%]", shrink=0.8, extend="max")
    fig.suptitle("theory-matched MD vs Jenkins-Richman continuum:\nrms relative difference [%] per field", fontsize=10)
    save_figure(fig, path, dpi=120)


if __name__ == "__main__":
    main()
