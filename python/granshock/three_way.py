#!/usr/bin/python3
"""Where does molecular chaos fail, and where does the Navier-Stokes closure fail?

The paper's frictionless-plate wedge by three methods over restitution x inflow volume fraction:
the event-driven MD (configs/paper/wedge_no_wall_friction.toml), DSMC of the inelastic
Enskog-Boltzmann equation on the same config (configs/paper/dsmc_no_wall_friction.toml: molecular
chaos, no closure) and the Jenkins-Richman continuum with its inlet and g from the MD point
(configs/paper/continuum.toml: the closure). Per point, in the paper's bulk region (granshock
compare --region bulk, as `granshock paper`'s rows):
  MD vs DSMC        measures molecular chaos: rms difference over the MD+DSMC noise floor per field;
  DSMC vs continuum measures the Navier-Stokes closure and its wall law: rms relative difference;
  MD vs continuum   the paper's comparison, for reference.

usage:
  /usr/bin/python3 python/granshock/three_way.py --out runs/three_way [--granshock build/granshock]
      [--e 0.97,0.90,0.80] [--nu 0.018,0.05,0.1] [--window 3] [--cell 2] [--wall kinetic]
      [--weight 0.5] [--tc-time 0.01] [--no-position-shift] [--mpirun "mpirun -n 2"] [--resume]

steps (each a granshock command, printed as it runs):
  1. granshock sweep configs/paper/wedge_no_wall_friction.toml --param collision.restitution=...
     --param inflow.volume_fraction=... --set sample.window=W --set collision.tc_time=TC   -> OUT/md
  2. granshock sweep configs/paper/dsmc_no_wall_friction.toml (the same params, dsmc.weight)  -> OUT/dsmc
  3. per point: granshock continuum configs/paper/continuum.toml --set continuum.cell=C
     --set collision.restitution=e --set wedge.slip=WALL --set inflow.from_fields=MD
     --set gravity.from_summary=MD                                                        -> OUT/continuum
  4. per point: granshock compare for the three pairs, --region bulk                      -> OUT/compare
writes OUT/three_way.csv, OUT/three_way.json and OUT/three_way.png.

The MD's TC model (collision.tc_time, in tau; a collision is elastic when a partner collided less
than that long ago) is on by default at 0.01 tau: at nu = 0.1 and e = 0.8 grains resting on the
wedge otherwise collapse (the MD stops with "simulated time stopped advancing"). The pair
collision time there is ~1 tau, so it changes only collapse-like bursts; DSMC needs no such rule.
The wall law defaults to the kinetic-theory wall (no coefficient taken from the MD), not the
paper's reading A.
"""
import argparse
import json
import os
import shlex
import sys

import numpy as np
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock.figure_check import save as save_figure  # noqa: E402

try:  # run as a module of the package or as a script beside regime_map.py
    from .regime_map import floats, grid_panel
    from .sweep_runs import default_paths, run, stop_runs_on_sigterm
except ImportError:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from regime_map import floats, grid_panel
    from sweep_runs import default_paths, run, stop_runs_on_sigterm

FIELDS = ["volume_fraction", "ux", "uy", "T"]
PAIRS = (("md_dsmc", "md", "dsmc"), ("dsmc_continuum", "dsmc", "continuum"), ("md_continuum", "md", "continuum"))


def load(path):
    return json.load(open(path)) if os.path.exists(path) else {}


def sweep(a, gs, config, out, extra):
    cmd = shlex.split(a.mpirun) + [gs, "sweep", config, "--param", "collision.restitution=" + a.e,
                                   "--param", "inflow.volume_fraction=" + a.nu, "--set", f"sample.window={a.window}",
                                   "--set", "run.progress=false", "--quiet", "--out", out] + extra
    if a.resume and os.path.exists(os.path.join(out, "sweep.json")):
        cmd.append("--resume")
    else:  # a fresh run replaces an earlier sweep in its directory (the CLI refuses that otherwise)
        cmd.append("--force")
    return run(cmd, out + ".log")


def points_of(d):
    """{(e, nu): point directory} of a finished sweep directory."""
    res = {}
    for p in sorted(x for x in os.listdir(d) if x.startswith("point-")):
        params = dict(kv.split("=", 1) for kv in load(os.path.join(d, p, "point.json"))["set"])
        res[(float(params["collision.restitution"]), float(params["inflow.volume_fraction"]))] = os.path.join(d, p)
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--granshock", default=default_paths()[0])
    ap.add_argument("--configs", default=default_paths()[1])
    ap.add_argument("--e", default="0.97,0.90,0.80", help="restitution values")
    ap.add_argument("--nu", default="0.018,0.05,0.1", help="inflow volume fractions")
    ap.add_argument("--window", type=float, default=3.0, help="MD and DSMC averaging window [s]")
    ap.add_argument("--cell", type=float, default=2.0, help="continuum cell [sigma]")
    ap.add_argument("--wall", default="kinetic", choices=["kinetic", "A", "B", "C", "free"], help="continuum wedge wall law")
    ap.add_argument("--weight", type=float, default=0.5, help="DSMC grains per simulated particle")
    ap.add_argument("--tc-time", type=float, default=0.01, help="the MD's TC model time [tau]; 0: off")
    ap.add_argument("--no-position-shift", action="store_true",
                    help="DSMC without the collisional transfer (dsmc.position_shift = false)")
    ap.add_argument("--mpirun", default="", help='e.g. "mpirun -n 2" to spread the MD and DSMC sweeps over ranks')
    ap.add_argument("--resume", action="store_true", help="keep finished points and runs")
    a = ap.parse_args()
    stop_runs_on_sigterm()
    gs = a.granshock
    if not os.access(gs, os.X_OK):
        sys.exit(f"three_way: --granshock '{gs}' is not an executable")
    for name, vals in (("--e", a.e), ("--nu", a.nu)):
        try:
            if not floats(vals):
                raise ValueError
        except ValueError:
            sys.exit(f"three_way: {name} expects comma-separated numbers, found '{vals}'")
    for name, v in (("--window", a.window), ("--cell", a.cell), ("--weight", a.weight)):
        if not (v > 0):
            sys.exit(f"three_way: {name} expects a positive number, found {v}")
    if not (a.tc_time >= 0):
        sys.exit(f"three_way: --tc-time expects a number >= 0, found {a.tc_time}")
    os.makedirs(a.out, exist_ok=True)
    paper = os.path.join(a.configs, "paper")
    dirs = {m: os.path.join(a.out, m) for m in ("md", "dsmc")}
    for m, cfg, extra in (("md", "wedge_no_wall_friction.toml", ["--set", f"collision.tc_time={a.tc_time}"]),
                          ("dsmc", "dsmc_no_wall_friction.toml", ["--set", f"dsmc.weight={a.weight}",
                                                                  "--set", f"dsmc.position_shift={str(not a.no_position_shift).lower()}"])):
        rc = sweep(a, gs, os.path.join(paper, cfg), dirs[m], extra)
        if rc != 0 and not os.path.exists(os.path.join(dirs[m], "sweep.json")):
            sys.exit(f"three_way: the {m} sweep failed (exit {rc}); see {dirs[m]}.log")
    md_pts, ds_pts = points_of(dirs["md"]), points_of(dirs["dsmc"])
    rows = []
    for key in sorted(md_pts):
        e, nu = key
        run_dir = {"md": md_pts[key], "dsmc": ds_pts.get(key), "continuum": os.path.join(a.out, "continuum", os.path.basename(md_pts[key]))}
        row = {"restitution": e, "volume_fraction": nu}
        for m in ("md", "dsmc"):
            row[f"{m}_state"] = load(os.path.join(run_dir[m], "status.json")).get("state", "missing") if run_dir[m] else "missing"
        md_fields = os.path.join(run_dir["md"], "fields.h5")
        cdir = run_dir["continuum"]
        if row["md_state"] == "done":
            if not (a.resume and os.path.exists(os.path.join(cdir, "summary.json"))):
                run([gs, "continuum", os.path.join(paper, "continuum.toml"), "--set", f"continuum.cell={a.cell}",
                     "--set", f"collision.restitution={e}", "--set", f"wedge.slip={a.wall}",
                     "--set", f"inflow.from_fields={md_fields}",
                     "--set", f"gravity.from_summary={os.path.join(run_dir['md'], 'summary.json')}",
                     "--set", "run.progress=false", "--quiet", "--force", "--out", cdir],
                    os.path.join(a.out, f"continuum-{os.path.basename(cdir)}.log"))
        cs = load(os.path.join(cdir, "summary.json"))
        row["continuum_state"] = cs.get("state", "failed" if row["md_state"] == "done" else "no MD fields")
        md_sum = load(os.path.join(run_dir["md"], "summary.json"))
        row["mach_tip_md"] = md_sum.get("mach_tip")
        usable = {"md": row["md_state"] == "done", "dsmc": row["dsmc_state"] == "done",
                  "continuum": row["continuum_state"] in ("steady", "not_steady")}
        for tag, x, y in PAIRS:
            if not (usable[x] and usable[y]):
                continue
            out = os.path.join(a.out, "compare", f"{os.path.basename(md_pts[key])}-{tag}.json")
            os.makedirs(os.path.dirname(out), exist_ok=True)
            if run([gs, "compare", os.path.join(run_dir[x], "fields.h5"), os.path.join(run_dir[y], "fields.h5"),
                    "--region", "bulk", "--output", out], out + ".log") != 0:
                continue
            c = load(out).get("fields", {})
            for f in FIELDS:
                row[f"{tag}_rms_{f}"] = c.get(f, {}).get("rms_relative")
                row[f"{tag}_floor_{f}"] = c.get(f, {}).get("noise_floor")
        rows.append(row)
    keys = sorted({k for r in rows for k in r}, key=lambda k: (k not in ("restitution", "volume_fraction"), k))
    with open(os.path.join(a.out, "three_way.csv"), "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join("" if r.get(k) is None else str(r.get(k)) for k in keys) + "\n")
    json.dump({"definition": "rms relative difference |B - A|_2 / |A|_2 over the paper's bulk region (granshock compare "
                             "--region bulk) for the pairs md_dsmc, dsmc_continuum, md_continuum; *_floor_*: the noise "
                             "floor of those bins (rms block error over rms value) from the pair's block errors; MD "
                             f"and DSMC window {a.window} s, DSMC weight {a.weight} (position shift "
                             f"{'off' if a.no_position_shift else 'on'}), MD TC time {a.tc_time} tau, "
                             f"continuum on {a.cell} sigma cells with wedge wall '{a.wall}'",
               "points": rows}, open(os.path.join(a.out, "three_way.json"), "w"), indent=1)
    figure(rows, a, os.path.join(a.out, "three_way.png"))
    print(f"three_way: {len(rows)} points; wrote {a.out}/three_way.csv, three_way.json, three_way.png")


def chaos_ratio(r):
    """The largest MD-DSMC rms over its noise floor among the fields (None if not measured)."""
    v = [r[f"md_dsmc_rms_{f}"] / r[f"md_dsmc_floor_{f}"] for f in FIELDS
         if isinstance(r.get(f"md_dsmc_rms_{f}"), float) and isinstance(r.get(f"md_dsmc_floor_{f}"), float)
         and r[f"md_dsmc_floor_{f}"] > 0]
    return max(v) if v else None


def closure_rms(r):
    v = [r[f"dsmc_continuum_rms_{f}"] for f in FIELDS if isinstance(r.get(f"dsmc_continuum_rms_{f}"), float)]
    return max(v) if v else None


def figure(rows, a, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    es, nus = floats(a.e), floats(a.nu)
    es, nus = sorted(es), sorted(nus)
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.6), constrained_layout=True)
    # (value, title, colour map, range, label format, whether the map is dark at its high end)
    panels = ((chaos_ratio, "molecular chaos: MD vs DSMC\nlargest rms / noise floor over the fields", "viridis", 0, 4, "{:.1f}x", False),
              (closure_rms, f"closure: DSMC vs continuum (wall '{a.wall}')\nlargest rms relative difference", "magma_r", 0, 150,
               "{:.0f} %", True))
    for ax, (fn, title, cmap, lo, hi, fmt, dark_high) in zip(axes, panels):
        grid = np.full((len(nus), len(es)), np.nan)
        for r in rows:
            i, j = nus.index(r["volume_fraction"]), es.index(r["restitution"])
            v = fn(r)
            scale = 100 if "%" in fmt else 1
            if v is not None:
                grid[i, j] = scale * v
            txt = fmt.format(scale * v) if v is not None else (r.get("continuum_state") if fn is closure_rms else r.get("dsmc_state"))
            ax.text(es[j], nus[i], str(txt), ha="center", va="center", fontsize=8,
                    color="w" if np.isfinite(grid[i, j]) and (grid[i, j] > 0.6 * hi) == dark_high else "k")
        im = grid_panel(ax, grid, es, nus, "restitution e", title, cmap, lo, hi)
        fig.colorbar(im, ax=ax, extend="max")
    fig.suptitle("the paper's frictionless wedge by MD, DSMC and the Jenkins-Richman continuum (bulk region)", fontsize=10)
    save_figure(fig, path, dpi=120)


if __name__ == "__main__":
    main()
