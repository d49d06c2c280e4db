#!/usr/bin/python3
"""Compare a homogeneous elastic box run with the hard-sphere equation of state; draw box.png.

usage: /usr/bin/python3 python/granshock/report_box.py RUN_DIR
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock import io  # noqa: E402
from granshock.figure_check import save as save_figure  # noqa: E402


def main(run_dir):
    s = io.read_summary(run_dir)
    t = io.read_thermo(run_dir)
    th = s["theory"]
    # null (not measured: the run ended before its equilibration collisions) is shown as nan
    z, se = (float("nan") if s.get(k) is None else s[k] for k in ("compressibility_factor", "compressibility_factor_stderr"))
    rows = [
        ("compressibility factor Z (virial)", f"{z:.5f} +/- {se:.5f}", f"{th['Z_hansen_goos']:.5f} (Hansen-Goos)",
         f"{100 * (z / th['Z_hansen_goos'] - 1):+.3f} %"),
        ("Z from the collision rate", f"{s.get('compressibility_factor_from_rate', float('nan')):.5f}",
         f"{th['Z_carnahan_starling']:.5f} (Carnahan-Starling)",
         f"{100 * (z / th['Z_carnahan_starling'] - 1):+.3f} %"),
        ("collision rate per particle [1/tau]", f"{s.get('collision_rate', float('nan')):.5f}",
         f"{th['enskog_collision_rate']:.5f} (Enskog, HG g0)",
         f"{100 * (s.get('collision_rate', float('nan')) / th['enskog_collision_rate'] - 1):+.3f} %"),
        ("energy balance error (max, relative)", f"{s['energy_balance_error_max']:.2e}", "0 (exact)", ""),
        ("largest overlap [sigma]", f"{s['max_overlap']:.2e}", "0", ""),
    ]
    print(f"\n{s['particles']} particles, packing fraction {s['packing_fraction']:.3f}, "
          f"{s['collisions_total']} collisions in {s['wall_seconds']:.2f} s "
          f"({s['collisions_per_second']:.3g} collisions/s)\n")
    w = max(len(r[0]) for r in rows)
    print(f"{'quantity':<{w}} | {'granshock':>22} | {'reference':>30} | difference")
    print("-" * (w + 72))
    for r in rows:
        print(f"{r[0]:<{w}} | {r[1]:>22} | {r[2]:>30} | {r[3]}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib missing: no figure)")
        return
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    zi = t["Z_interval"]
    ok = [not math.isnan(v) for v in zi]
    ax[0].plot(t["collisions_per_particle"][ok], zi[ok], ".", ms=3, label="Z per sampling interval")
    ax[0].axhline(z, color="k", label=f"run mean {z:.4f} ± {se:.4f}")
    ax[0].axhline(th["Z_hansen_goos"], color="C3", ls="--", label="Hansen-Goos")
    ax[0].axhline(th["Z_carnahan_starling"], color="C2", ls=":", label="Carnahan-Starling")
    ax[0].set_xlabel("collisions per particle")
    ax[0].set_ylabel("Z = p / (n T)")
    ax[0].legend(fontsize=8)
    ax[1].plot(t["time"], t["energy_balance"] / t["energy_balance"][0] - 1, label="energy balance")
    ax[1].set_xlabel("time [tau]")
    ax[1].set_ylabel("relative energy error")
    ax[1].legend(fontsize=8)
    fig.suptitle(f"elastic hard spheres, phi = {s['packing_fraction']:.3f}, N = {s['particles']}")
    out = os.path.join(run_dir, "box.png")
    save_figure(fig, out, dpi=110)
    print(f"\nfigure: {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
