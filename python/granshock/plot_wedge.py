#!/usr/bin/python3
"""Quick look at a wedge run: ux with streamlines, volume fraction, temperature, Mach.

usage: /usr/bin/python3 python/granshock/plot_wedge.py RUN_DIR [OUT.png]
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock import io  # noqa: E402
from granshock.figure_check import save as save_figure  # noqa: E402


def wedge_of(f):
    """The wedge's corners (tip, base corners) from the [wedge] table of the file's config, or None."""
    import tomllib
    try:
        w = tomllib.loads(str(f["attrs"].get("config", ""))).get("wedge")
    except tomllib.TOMLDecodeError:
        return None
    if not w:
        return None
    h, a, x0 = float(w.get("height", 100.0)), np.radians(float(w.get("half_angle_deg", 15.0))), float(w.get("apex_x", 0.0))
    return np.array([[x0, 0.0], [x0 - h * np.tan(a), -h], [x0 + h * np.tan(a), -h]])


def main(run_dir, out=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Polygon
    f = io.read_fields(os.path.join(run_dir, "fields.h5"))
    s = io.read_summary(run_dir)
    x, y = f["x"], f["y"]
    panels = [("ux", "u_x [m/s]", "RdBu_r"), ("volume_fraction", "volume fraction", "viridis"),
              ("T", "T [m²/s²] (log)", "magma"), ("mach", "Mach number", "cividis")]
    corners = wedge_of(f)
    fig, axes = plt.subplots(1, 4, figsize=(16, 5.2), constrained_layout=True)
    for ax, (name, label, cmap) in zip(axes, panels):
        data = np.ma.masked_invalid(f[name])
        finite = f[name][np.isfinite(f[name])]
        kw = {}
        if name == "ux":
            m = np.nanpercentile(np.abs(f[name]), 99)
            kw = dict(vmin=-m, vmax=m)
        elif name == "T":  # orders of magnitude between the free stream and the shocked gas
            pos = finite[finite > 0]
            kw = dict(norm=LogNorm(vmin=np.percentile(pos, 1), vmax=np.percentile(pos, 99.9)))
        elif name == "mach":  # near-vacuum bins (T -> 0) gave a scale to 210: the scale ends at 1.5 x
            # the free stream's largest measured Mach (inlet or tip), the rest marked by the arrow
            ref = [s.get(k) for k in ("mach_inlet", "mach_tip") if isinstance(s.get(k), (int, float))]
            kw = dict(vmin=0, vmax=1.5 * max(ref) if ref else np.percentile(finite, 95))
        im = ax.pcolormesh(x, y, data, cmap=cmap, shading="nearest", **kw)
        fig.colorbar(im, ax=ax, label=label, shrink=0.8, extend="max" if name == "mach" else "neither")
        if name == "ux":
            ux = np.nan_to_num(f["ux"]); uy = np.nan_to_num(f["uy"])
            ax.streamplot(x, y, ux, uy, color="k", linewidth=0.5, density=1.0, arrowsize=0.6)
        if corners is not None:
            ax.add_patch(Polygon(corners, closed=True, facecolor="0.85", edgecolor="k", lw=0.8, zorder=3))
        ax.set_aspect("equal")
        ax.set_xlabel("x [σ]")
    axes[0].set_ylabel("y [σ] (tip at 0)")

    def num(key, fmt):
        v = s.get(key)
        return format(v, fmt) if isinstance(v, (int, float)) else "n/a"
    fig.suptitle(f"{s.get('description', '')}\nMach {num('mach_inlet', '.1f')} below the inlet, "
                 f"free-stream acceleration {num('free_stream_acceleration_ms2', '.2f')} m/s², "
                 f"{num('averaging_window_s', '.3g')} s averaged", fontsize=10)
    out = out or os.path.join(run_dir, "wedge.png")
    save_figure(fig, out, dpi=90)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(*sys.argv[1:])
