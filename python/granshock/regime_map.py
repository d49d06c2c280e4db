#!/usr/bin/python3
"""Where does the kinetic-theory continuum hold for supersonic granular flow?

The theory-matched MD (configs/paper/wedge_matched.toml: smooth spheres, smooth wedge, elastic
smooth plates) against the Jenkins-Richman continuum, each continuum run with its inlet and g from
its own MD run, over inflow Mach x inflow volume fraction x restitution; rms relative differences
in the paper's Fig. 2 window, over all its bins and over the bins where both Knudsen numbers are
below --kn-max.

usage:
  /usr/bin/python3 python/granshock/regime_map.py --out runs/regime [--granshock build/granshock]
      [--mach 2,4,7] [--nu 0.018,0.05,0.1] [--e 0.97,0.90] [--window 2] [--cell 2] [--kn-max 0.1]
      [--mpirun "mpirun -n 2"] [--jobs 2] [--resume]

steps (each a granshock command, printed as it runs):
  1. granshock sweep configs/paper/wedge_matched.toml --param inflow.mach=... --param
     inflow.volume_fraction=... --param collision.restitution=... --set sample.window=W  -> OUT/md
  2. per point: granshock continuum configs/paper/continuum.toml --set continuum.cell=C
     --set collision.restitution=e --set inflow.from_fields=... --set gravity.from_summary=...
  3. per point: granshock compare MD CONTINUUM --region window (and --kn-max K)
writes OUT/regime.csv, OUT/regime.json and OUT/regime_map.png.
"""
import argparse
import concurrent.futures
import json
import os
import shlex
import signal
import subprocess
import sys

import numpy as np
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock.figure_check import save as save_figure  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
FIELDS = ["volume_fraction", "ux", "uy", "T"]


def default_paths():
    """The executable and the shipped configs: the checkout's (ROOT/build/granshock, ROOT/configs),
    or, for an installed package (PREFIX/lib/python3/dist-packages/granshock), PREFIX/bin/granshock
    and PREFIX/share/granshock/configs."""
    exe, configs = os.path.join(ROOT, "build", "granshock"), os.path.join(ROOT, "configs")
    if not os.path.isdir(configs):
        prefix = os.path.abspath(os.path.join(HERE, "..", "..", "..", ".."))
        exe, configs = os.path.join(prefix, "bin", "granshock"), os.path.join(prefix, "share", "granshock", "configs")
    return exe, configs


_CHILD = []  # the granshock run in progress, stopped with this script on SIGTERM


def _stop(signum, frame):
    # the handler may interrupt a child.wait() that holds the child's wait lock: signal the runs
    # and leave at once (waiting for them here would deadlock; they end on SIGTERM)
    for c in list(_CHILD):
        c.terminate()
    os._exit(128 + signum)


def run(cmd, log):
    print("+ " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    with open(log, "w") as f:
        child = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT)
        _CHILD.append(child)
        rc = child.wait()
        _CHILD.remove(child)
    return rc


def floats(s):
    return [float(v) for v in s.split(",") if v]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--granshock", default=default_paths()[0])
    ap.add_argument("--configs", default=default_paths()[1])
    ap.add_argument("--mach", default="2,4,7")
    ap.add_argument("--nu", default="0.018,0.05,0.1")
    ap.add_argument("--e", default="0.97,0.90")
    ap.add_argument("--window", type=float, default=2.0, help="MD averaging window [s]")
    ap.add_argument("--cell", type=float, default=2.0, help="continuum cell [sigma]")
    ap.add_argument("--kn-max", type=float, default=0.1)
    ap.add_argument("--mpirun", default="", help='e.g. "mpirun -n 2" to spread the MD sweep over ranks')
    ap.add_argument("--resume", action="store_true", help="keep finished MD points and continuum runs")
    ap.add_argument("--jobs", type=int, default=1,
                    help="continuum runs and comparisons of the points at a time (default 1)")
    a = ap.parse_args()
    signal.signal(signal.SIGTERM, _stop)
    if a.jobs < 1:
        sys.exit(f"regime_map: --jobs expects a positive number of processes, found {a.jobs}")
    gs = a.granshock
    if not os.access(gs, os.X_OK):
        sys.exit(f"regime_map: --granshock '{gs}' is not an executable")
    for name, vals in (("--mach", a.mach), ("--nu", a.nu), ("--e", a.e)):
        try:
            if not floats(vals):
                raise ValueError
        except ValueError:
            sys.exit(f"regime_map: {name} expects comma-separated numbers, found '{vals}'")
    os.makedirs(a.out, exist_ok=True)
    md_dir = os.path.join(a.out, "md")
    sweep = shlex.split(a.mpirun) + [gs, "sweep", os.path.join(a.configs, "paper", "wedge_matched.toml"),
                                      "--param", "inflow.mach=" + a.mach, "--param", "inflow.volume_fraction=" + a.nu,
                                      "--param", "collision.restitution=" + a.e,
                                      "--set", f"sample.window={a.window}", "--set", "run.progress=false",
                                      "--quiet", "--out", md_dir]
    if a.resume and os.path.exists(os.path.join(md_dir, "sweep.json")):
        sweep.append("--resume")
    else:  # a fresh map replaces an earlier sweep in its directory (the CLI refuses that otherwise)
        sweep.append("--force")
    rc = run(sweep, os.path.join(a.out, "sweep.log"))
    if rc != 0:  # failed points of a sweep that finished others are recorded and skipped below
        sys.exit(f"regime_map: the MD sweep failed (exit {rc}); see {a.out}/sweep.log")
    points = sorted(d for d in os.listdir(md_dir) if d.startswith("point-"))

    def point_row(p):
        pd = os.path.join(md_dir, p)
        params = dict(kv.split("=", 1) for kv in json.load(open(os.path.join(pd, "point.json")))["set"])
        st = json.load(open(os.path.join(pd, "status.json"))) if os.path.exists(os.path.join(pd, "status.json")) else {}
        row = {"point": p, "mach": float(params["inflow.mach"]), "volume_fraction": float(params["inflow.volume_fraction"]),
               "restitution": float(params["collision.restitution"]), "md_state": st.get("state", "unknown")}
        md_fields = os.path.join(pd, "fields.h5")
        if not os.path.exists(md_fields):
            row["continuum_state"] = "no MD fields"
            return row
        cdir = os.path.join(a.out, "continuum", p)
        done = a.resume and os.path.exists(os.path.join(cdir, "summary.json"))
        if not done:
            rc = run([gs, "continuum", os.path.join(a.configs, "paper", "continuum.toml"), "--set", f"continuum.cell={a.cell}",
                      "--set", f"collision.restitution={row['restitution']}", "--set", f"inflow.from_fields={md_fields}",
                      "--set", f"gravity.from_summary={os.path.join(pd, 'summary.json')}", "--set", "run.progress=false",
                      "--quiet", "--out", cdir], os.path.join(a.out, f"continuum-{p}.log"))
        cs = json.load(open(os.path.join(cdir, "summary.json"))) if os.path.exists(os.path.join(cdir, "summary.json")) else {}
        row["continuum_state"] = cs.get("state", "failed")
        row["continuum_stop"] = cs.get("implicit", {}).get("stop_reason", "")
        md_sum = json.load(open(os.path.join(pd, "summary.json")))
        row["mach_inlet_measured"] = md_sum.get("mach_inlet")
        row["mach_tip_md"] = md_sum.get("mach_tip")
        if row["continuum_state"] in ("steady", "not_steady"):
            for tag, extra in (("", []), ("_kn", ["--kn-max", str(a.kn_max)])):
                out = os.path.join(a.out, "compare", f"{p}{tag}.json")
                os.makedirs(os.path.dirname(out), exist_ok=True)
                rc = run([gs, "compare", md_fields, os.path.join(cdir, "fields.h5"), "--region", "window", "--output", out] + extra,
                         os.path.join(a.out, f"compare-{p}{tag}.log"))
                if rc != 0:
                    continue
                c = json.load(open(out))["fields"]
                for f in FIELDS:
                    row[f"rms_{f}{tag}"] = c.get(f, {}).get("rms_relative")
                    row[f"noise_{f}{tag}"] = c.get(f, {}).get("noise_floor")
                    row[f"bins{tag}"] = c.get(f, {}).get("bins")
        return row

    # the points' continuum runs and comparisons are independent: --jobs of them at a time, the
    # rows in point order whatever the order they finish in
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        rows = list(pool.map(point_row, points))
    keys = sorted({k for r in rows for k in r}, key=lambda k: (k not in ("point", "mach", "volume_fraction", "restitution"), k))
    with open(os.path.join(a.out, "regime.csv"), "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join("" if r.get(k) is None else str(r.get(k)) for k in keys) + "\n")
    json.dump({"definition": "rms relative difference |C - MD|_2 / |MD|_2 in the paper's Fig. 2 window (granshock compare "
                             "--region window); *_kn: restricted to bins where kn_gradient and kn_strain of both are "
                             f"below {a.kn_max}; theory-matched MD, continuum on {a.cell} sigma cells, MD window {a.window} s",
               "points": rows}, open(os.path.join(a.out, "regime.json"), "w"), indent=1)
    figure(rows, a, os.path.join(a.out, "regime_map.png"))
    print(f"regime_map: {len(rows)} points; wrote {a.out}/regime.csv, regime.json, regime_map.png")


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


def figure(rows, a, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    machs, nus, es = sorted(floats(a.mach)), sorted(floats(a.nu)), floats(a.e)
    fig, axes = plt.subplots(2, len(es), figsize=(4.6 * len(es) + 1.2, 7.6), squeeze=False, constrained_layout=True)
    im = None
    for col, e in enumerate(es):
        for rr, tag in enumerate(("", "_kn")):
            ax = axes[rr][col]
            grid = np.full((len(nus), len(machs)), np.nan)
            labels = []
            for r in rows:
                if r["restitution"] != e:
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
                    txt = f"no bin with\nKn < {a.kn_max:g}" if tag and steady else str(r.get("continuum_state", "?"))
                labels.append((j, i, txt, np.isfinite(grid[i, j]) and grid[i, j] > 100))
            im = grid_panel(ax, grid, machs, nus, "inflow Mach number",
                            f"e = {e:g}, " + ("all window bins" if not tag else f"bins with Kn < {a.kn_max:g}"),
                            "magma_r", 0, 150, log_x=True)
            for j, i, txt, dark in labels:
                ax.text(machs[j], nus[i], txt, ha="center", va="center", fontsize=8, color="w" if dark else "k")
    # one colour bar for every panel (all share the 0-150 % scale; there were four identical ones)
    fig.colorbar(im, ax=axes.ravel().tolist(), label="largest rms difference [%]", shrink=0.8, extend="max")
    fig.suptitle("theory-matched MD vs Jenkins-Richman continuum:\nrms relative difference [%] per field", fontsize=10)
    save_figure(fig, path, dpi=120)


if __name__ == "__main__":
    main()
