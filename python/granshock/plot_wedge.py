#!/usr/bin/python3
"""Quick look at a wedge run: ux with streamlines, volume fraction, temperature, Mach.

usage: /usr/bin/python3 python/granshock/plot_wedge.py RUN_DIR [OUT.png]
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock import io  # noqa: E402


def main(run_dir, out=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    f = io.read_fields(os.path.join(run_dir, "fields.h5"))
    s = io.read_summary(run_dir)
    x, y = f["x"], f["y"]
    panels = [("ux", "u_x [m/s]", "RdBu_r"), ("volume_fraction", "volume fraction", "viridis"),
              ("T", "T [m²/s²]", "magma"), ("mach", "Mach number", "cividis")]
    fig, axes = plt.subplots(1, 4, figsize=(16, 5.2), constrained_layout=True)
    for ax, (name, label, cmap) in zip(axes, panels):
        data = np.ma.masked_invalid(f[name])
        kw = {}
        if name == "ux":
            m = np.nanpercentile(np.abs(f[name]), 99)
            kw = dict(vmin=-m, vmax=m)
        im = ax.pcolormesh(x, y, data, cmap=cmap, shading="nearest", **kw)
        fig.colorbar(im, ax=ax, label=label, shrink=0.8)
        if name == "ux":
            ux = np.nan_to_num(f["ux"]); uy = np.nan_to_num(f["uy"])
            ax.streamplot(x, y, ux, uy, color="k", linewidth=0.5, density=1.0, arrowsize=0.6)
        ax.set_aspect("equal")
        ax.set_xlabel("x [σ]")
    axes[0].set_ylabel("y [σ] (tip at 0)")
    fig.suptitle(f"{s.get('description', '')}\nMach inlet {s.get('mach_inlet')}, "
                 f"free-stream acceleration {s.get('free_stream_acceleration_ms2')} m/s², "
                 f"window {s.get('averaging_window_s')} s", fontsize=10)
    out = out or os.path.join(run_dir, "wedge.png")
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(*sys.argv[1:])
