#!/usr/bin/python3
"""The depth-averaged plate model against the MD on a uniform stream between plates.

The paper's thin cell without the wedge's shock: the stream of configs/paper/wedge.toml falls
150 sigma between the plates of a cell 80 sigma wide (periodic sides) onto a small obstacle
(8 sigma high, 30 degree half angle, needed because the wedge driver always has one; its bow
shock stays below the fitted rows). For each plate friction mu the MD runs, then the continuum
(2 sigma cells, the depth-averaged plates of docs/theory.md 3.5 with the same plate coefficients)
with its inlet and g from that MD run. Nothing is fitted: the comparison tests the plate model
against MD it was not tuned to.

Measured on the rows 90-140 sigma above the obstacle's tip (10 sigma below the inlet down to
90 sigma above the obstacle: the continuum's bow shock stands off to ~75 sigma at mu = 0, the
MD's disturbance reaches ~60 sigma), over the whole width:
  - the free-stream acceleration a from <u_y>^2 = v0^2 + 2 a (y0 - y), a least-squares line;
  - T_inplane and T_zz: rms relative difference continuum - MD over those rows.

usage:
  /usr/bin/python3 python/granshock/uniform_stream.py --out runs/uniform [--granshock build/granshock]
      [--mu 0,0.05,0.10,0.15] [--window 16] [--cell 2]
writes OUT/uniform_stream.csv, OUT/uniform_stream.json and OUT/uniform_stream.png.
"""
import argparse
import csv
import json
import os
import sys

import numpy as np

from granshock.regime_map import floats  # noqa: E402
from granshock.sweep_runs import default_paths, run, stop_runs_on_sigterm
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock.figure_check import save as save_figure  # noqa: E402

GEOMETRY = ["cell.width=80", "cell.inlet_height=150", "wedge.height=8", "wedge.half_angle_deg=30",
            "cell.outlet_depth=6"]
ROWS = (90.0, 140.0)  # [sigma above the obstacle's tip]


def sets(items):
    out = []
    for s in items:
        out += ["--set", s]
    return out


def profiles(path):
    """Row means over the whole width of u_y [m/s], T_inplane and T_zz [m^2/s^2]; y [sigma]."""
    import h5py
    with h5py.File(path, "r") as f:
        y = f["y"][:]
        prof = {}
        for n in ("uy", "T_inplane", "T_zz"):
            v = f[n][:]
            with np.errstate(all="ignore"):
                prof[n] = np.nanmean(np.where(np.isfinite(v), v, np.nan), axis=1)
        sigma_m = float(f.attrs["sigma_m"]) if "sigma_m" in f.attrs else np.nan
    return y, prof, sigma_m


def acceleration(y, uy, sigma_m):
    m = (y >= ROWS[0]) & (y <= ROWS[1]) & np.isfinite(uy)
    slope = np.polyfit(y[m] * sigma_m, uy[m] ** 2, 1)[0]
    return -0.5 * slope


def rms_relative(y_md, md, y_c, c):
    m = (y_md >= ROWS[0]) & (y_md <= ROWS[1]) & np.isfinite(md)
    ci = np.interp(y_md[m], y_c, c)
    return float(np.sqrt(np.mean((ci - md[m]) ** 2) / np.mean(md[m] ** 2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--granshock", default=default_paths()[0])
    ap.add_argument("--configs", default=default_paths()[1])
    ap.add_argument("--mu", default="0,0.05,0.10,0.15", help="plate friction coefficients")
    ap.add_argument("--window", type=float, default=16.0, help="MD averaging window [s]")
    ap.add_argument("--cell", type=float, default=2.0, help="continuum cell [sigma]")
    ap.add_argument("--continuum-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a further --set for the continuum runs (repeatable), e.g. "
                         "plates.slab_collisions=false for the 3-D pair collisions")
    ap.add_argument("--md-from", default=None, metavar="DIR",
                    help="take the MD runs from an earlier study's OUT (DIR/md_mu*/) instead of "
                         "running them")
    a = ap.parse_args()
    stop_runs_on_sigterm()
    if not os.access(a.granshock, os.X_OK):
        sys.exit(f"uniform_stream: --granshock '{a.granshock}' is not an executable")
    try:
        mus = floats(a.mu)
    except ValueError:
        sys.exit(f"uniform_stream: --mu: expected comma-separated numbers, found '{a.mu}'")
    if not mus or any(not (0 <= m <= 1) for m in mus):
        sys.exit(f"uniform_stream: --mu: expected friction coefficients in [0, 1], found '{a.mu}'")
    if not (a.window > 0) or not (a.cell > 0):
        sys.exit("uniform_stream: --window and --cell must be positive")
    os.makedirs(a.out, exist_ok=True)
    wedge_cfg = os.path.join(a.configs, "paper", "wedge.toml")
    cont_cfg = os.path.join(a.configs, "paper", "continuum.toml")
    rows, curves = [], {}
    for mu in mus:
        md, co = os.path.join(a.out, f"md_mu{mu:g}"), os.path.join(a.out, f"continuum_mu{mu:g}")
        plate = [f"plates.friction={mu:g}"]
        if a.md_from:
            md = os.path.join(a.md_from, f"md_mu{mu:g}")
            if not os.path.isfile(os.path.join(md, "fields.h5")):
                sys.exit(f"uniform_stream: --md-from: expected an MD run in {md}, found no fields.h5")
        else:
            rc = run([a.granshock, "md", wedge_cfg, "--quiet", "--force", "--out", md]
                     + sets(GEOMETRY + plate + [f"sample.window={a.window:g}"]), md + ".log")
            if rc != 0:
                sys.exit(f"uniform_stream: the MD at mu = {mu:g} failed (exit {rc}); see {md}.log")
        rc = run([a.granshock, "continuum", cont_cfg, "--quiet", "--force", "--out", co]
                 + sets(GEOMETRY + [f"continuum.cell={a.cell:g}", f"inflow.from_fields={md}/fields.h5",
                                    f"gravity.from_summary={md}/summary.json", "plates.enabled=true",
                                    "plates.restitution=0.97", "plates.tangential_restitution=0.35"]
                        + plate + a.continuum_set), co + ".log")
        if rc != 0:
            sys.exit(f"uniform_stream: the continuum at mu = {mu:g} failed (exit {rc}); see {co}.log")
        ym, pm, sig = profiles(os.path.join(md, "fields.h5"))
        yc, pc, _ = profiles(os.path.join(co, "fields.h5"))
        if not np.isfinite(sig):
            sig = json.load(open(os.path.join(md, "summary.json")))["units"]["sigma_m"]
        state = json.load(open(os.path.join(co, "summary.json"))).get("state", "")
        g = json.load(open(os.path.join(md, "summary.json")))["gravity_ms2"]
        a_md, a_c = acceleration(ym, pm["uy"], sig), acceleration(yc, pc["uy"], sig)
        row = {"mu": mu, "accel_md_ms2": a_md, "accel_continuum_ms2": a_c,
               "accel_difference": a_c / a_md - 1,
               "g_ms2": g,
               "drag_ratio": (g - a_c) / (g - a_md) if abs(g - a_md) > 0.05 else float("nan"),
               "T_inplane_rms_relative": rms_relative(ym, pm["T_inplane"], yc, pc["T_inplane"]),
               "T_zz_rms_relative": rms_relative(ym, pm["T_zz"], yc, pc["T_zz"]),
               "continuum_state": state}
        rows.append(row)
        curves[mu] = (ym, pm, yc, pc)
        print(f"mu {mu:g}: acceleration MD {a_md:.3f}, continuum {a_c:.3f} m/s^2 ({100 * row['accel_difference']:+.1f} %); "
              f"rms T_inplane {100 * row['T_inplane_rms_relative']:.0f} %, T_zz {100 * row['T_zz_rms_relative']:.0f} %; "
              f"continuum {state}", flush=True)
    with open(os.path.join(a.out, "uniform_stream.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    meta = {"rows_sigma_above_tip": list(ROWS), "geometry": GEOMETRY, "window_s": a.window,
            "continuum_cell_sigma": a.cell,
            "definitions": "accel from <u_y>^2 = v0^2 + 2 a (y0 - y) on the rows, row means over the "
                           "whole width; drag_ratio = (g - a_continuum) / (g - a_MD); T rms relative "
                           "differences continuum - MD over the rows", "points": rows}
    with open(os.path.join(a.out, "uniform_stream.json"), "w") as f:
        json.dump(meta, f, indent=2)
    figure(curves, os.path.join(a.out, "uniform_stream.png"))
    print(f"uniform_stream: wrote {a.out}/uniform_stream.csv, .json, .png")


def figure(curves, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(12, 4.2), constrained_layout=True)
    for k, (mu, (ym, pm, yc, pc)) in enumerate(sorted(curves.items())):
        c = f"C{k}"
        for i, (n, lab) in enumerate((("uy", "<u_y>² [m²/s²]"), ("T_inplane", "T_inplane [m²/s²]"),
                                      ("T_zz", "T_zz [m²/s²]"))):
            fm = pm[n] ** 2 if n == "uy" else pm[n]
            fc = pc[n] ** 2 if n == "uy" else pc[n]
            ax[i].plot(ym, fm, "o", ms=2.5, color=c, label=f"MD, μ = {mu:g}" if i == 0 else None)
            ax[i].plot(yc, fc, "-", color=c, label=f"continuum, μ = {mu:g}" if i == 0 else None)
            ax[i].set_ylabel(lab)
    for i in range(3):
        ax[i].axvspan(*ROWS, color="0.9", zorder=-1)
        ax[i].set_xlabel("y above the obstacle's tip [σ]")
        ax[i].invert_xaxis()
    ax[1].set_yscale("log")
    ax[2].set_yscale("log")
    ax[0].legend(fontsize=7, ncol=2)
    fig.suptitle("A uniform stream between plates: MD (points) against the continuum with the "
                 "depth-averaged plates (lines); grey: the compared rows", fontsize=10)
    save_figure(fig, out, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
