#!/usr/bin/python3
"""The paper's figure set from granshock run directories (fields.h5, snapshot.h5, summary.json).

usage: /usr/bin/python3 python/granshock/figures.py RUN_DIR [RUN_DIR ...] --out FIG_DIR [--methods DIR ...]

  fig1_snapshot.png    particles near the tip with velocity arrows (Fig. 1 analogue, first run)
  fig2_ux.png          u_x with streamlines, one panel per run, shared colour scale, 130 x 104 sigma
  fig3_fan.png         the expansion fans below the wedge (first run), 55 sigma tall
  fig4_profiles.png    u_x, volume fraction and T along the cut y = -40 sigma, runs overlaid, error bands
  fig_methods_cut.png  with --methods DIR ...: u_x, volume fraction and T along y = -40 sigma for the
                       given runs (MD, DSMC, continuum of one case), error bands where they have them
  maps.png             Mach number, temperature and volume fraction of the first run
  fig_free_fall.png    the free stream's <u_y>^2 against height, first two MD runs, with each run's
                       fitted g_eff and the paper's (8.9 m/s^2 with plate friction, 9.8 without)
  mach_freestream.png  Mach number along the free stream from the inlet to the tip at several |x|
                       (first run): the paper's free stream, bins whose |u_x| is within 2 standard
                       errors of 0 (open symbols: the other bins); below it their sound speed
                       against the paper's typical 0.09 m/s
"""
import argparse
import json
import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock import io  # noqa: E402
from granshock.figure_check import save as save_figure  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402


# The paper's numbers, drawn where the paper gives them (Rericha et al. 2002; docs/paper.md)
PAPER = {"mach_entry": 7.0, "mach_tip": 12.0, "max_ux_drop_e090": 0.27, "sound_speed_ms": 0.09,
         "g_eff_plate_friction": 8.9, "g_eff_no_plate_friction": 9.8}


def wedge_polygon(cfg):
    """Wedge vertices (tip, left base, right base) from the parsed effective config."""
    w = cfg.get("wedge", {})
    h, a, x0 = float(w.get("height", 100.0)), float(w.get("half_angle_deg", 15.0)), float(w.get("apex_x", 0.0))
    half = h * np.tan(np.radians(a))
    return np.array([[x0, 0.0], [x0 - half, -h], [x0 + half, -h]]), h, a


def physics_label(cfg, source):
    """A legend label from the physics of a run (method, grains, plates, wall law), not its directory name."""
    method = "continuum" if "continuum" in source else "DSMC" if "dsmc" in source else "MD"
    e = cfg.get("collision", {}).get("restitution")
    parts = [method]
    if e is not None:
        parts.append(f"e = {e:g}")
    if method != "continuum":
        mu = cfg.get("plates", {}).get("friction")
        if mu is not None:
            parts.append(f"plate μ = {mu:g}")
    else:
        slip = cfg.get("wedge", {}).get("slip")
        if slip:
            parts.append(f"wedge wall {slip}")
        if cfg.get("plates", {}).get("enabled"):
            parts.append("plate model")
    return ", ".join(parts)


class Run:
    def __init__(self, d):
        self.dir = d
        self.f = io.read_fields(os.path.join(d, "fields.h5"))
        self.s = io.read_summary(d)
        import tomllib
        with open(os.path.join(d, "config.effective.toml"), "rb") as fh:
            cfg = tomllib.load(fh)
        self.cfg = cfg
        self.wedge, self.height, self.angle = wedge_polygon(cfg)
        self.label = self.s.get("description") or os.path.basename(d.rstrip("/"))
        self.physics = physics_label(cfg, str(self.f["attrs"].get("source", "")))
        # Bins seen by fewer than 5 % of the median count are too noisy to show: masked (white).
        c = self.f["count"]
        floor = 0.05 * np.median(c[c > 0]) if np.any(c > 0) else 0
        for k, v in list(self.f.items()):
            if isinstance(v, np.ndarray) and v.shape == c.shape and k != "count":
                self.f[k] = np.where(c >= floor, v, np.nan)

    def short(self):
        """The physics label (method, e, plate friction or wall law) for legends and titles."""
        return self.physics


def suptitle(fig, text, fontsize=10):
    """The figure's title wrapped to its width (a one-run Fig. 2 cut it off at both edges)."""
    import textwrap
    chars = max(30, int(fig.get_figwidth() * 72 / (0.55 * fontsize)))  # ~0.55 em per character
    fig.suptitle("\n".join(textwrap.wrap(text, chars)), fontsize=fontsize)


def legend_outside(ax, **kw):
    """The legend to the right of the axes, where it covers no data (inside, it hid the continuum's
    peaks of the cut profiles)."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                     fontsize=kw.pop("fontsize", 8), **kw)


def clipped(values, lo, hi):
    """matplotlib's colour-bar `extend` for data beyond the colour range [lo, hi]."""
    v = values[np.isfinite(values)]
    below, above = bool(np.any(v < lo)), bool(np.any(v > hi))
    return "both" if below and above else "min" if below else "max" if above else "neither"


def add_wedge(ax, run):
    ax.add_patch(Polygon(run.wedge, closed=True, facecolor="0.85", edgecolor="k", lw=0.8))


def streamlines(ax, run, xlim, ylim, density=1.2):
    x, y = run.f["x"], run.f["y"]
    ux, uy = np.nan_to_num(run.f["ux"]), np.nan_to_num(run.f["uy"])
    ax.streamplot(x, y, ux, uy, color="k", linewidth=0.5, density=density, arrowsize=0.6,
                  broken_streamlines=False, start_points=np.column_stack(
                      [np.linspace(xlim[0] + 2, xlim[1] - 2, 14), np.full(14, ylim[1] - 1)]))


def fig1(run, out):
    path = os.path.join(run.dir, "snapshot.h5")
    if not os.path.exists(path):
        return None
    p = io.read_snapshot(path)
    r, v = p["position"], p["velocity"]
    vu = run.s["units"]["velocity_unit_m_s"]
    sel = (np.abs(r[:, 0]) < 34) & (r[:, 1] > -30) & (r[:, 1] < 15)
    fig, ax = plt.subplots(figsize=(8, 5.4), constrained_layout=True)
    ax.add_patch(Polygon(run.wedge, closed=True, facecolor="0.8", edgecolor="k"))
    ax.scatter(r[sel, 0], r[sel, 1], s=12, c="0.2")
    q = ax.quiver(r[sel, 0], r[sel, 1], v[sel, 0] * vu, v[sel, 1] * vu, np.hypot(v[sel, 0], v[sel, 1]) * vu,
                  cmap="viridis", angles="xy", scale_units="xy", scale=0.25, width=0.002)
    fig.colorbar(q, ax=ax, label="speed [m/s]")
    ax.set_xlim(-34, 34); ax.set_ylim(-30, 15); ax.set_aspect("equal")
    ax.set_xlabel("x [σ]"); ax.set_ylabel("y [σ]")
    ax.set_title(f"Fig. 1 analogue: {run.label}\nparticles at t = {p['time'] * run.s['units']['time_unit_s']:.2f} s, "
                 "68 σ × 45 σ around the tip, arrows: velocity (1 σ per 0.25 m/s)", fontsize=9)
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    return out


def e097_reference(runs, run):
    """For an MD run at e = 0.90: the largest |u_x| of the MD run at e = 0.97 with the same plate
    friction among `runs` (the paper's comparison), else None."""
    def coeffs(r):
        return (r.cfg.get("collision", {}).get("restitution"), r.cfg.get("plates", {}).get("friction"))
    e, mu = coeffs(run)
    if e != 0.9 or not run.physics.startswith("MD"):
        return None
    for r in runs:
        u = r.s.get("max_horizontal_velocity_ms")
        if r.physics.startswith("MD") and coeffs(r) == (0.97, mu) and isinstance(u, (int, float)):
            return u
    return None


def fig2(runs, out):
    xlim, ylim = (-65, 65), (-94, 10)

    def window(r):
        x, y = np.meshgrid(r.f["x"], r.f["y"])
        sel = (np.abs(x) <= 65) & (y >= -94) & (y <= 10)
        return np.abs(r.f["ux"][sel])
    m = max(np.nanpercentile(window(r), 99.5) for r in runs)
    ncol = min(len(runs), 3)
    nrow = (len(runs) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol + 1, 4.6 * nrow), constrained_layout=True, squeeze=False)
    spare = list(axes.flat[len(runs):])  # an empty slot holds the colour bar (it stood empty)
    for ax in spare:
        ax.set_axis_off()
    for ax, run in zip(axes.flat, runs):
        im = ax.pcolormesh(run.f["x"], run.f["y"], np.ma.masked_invalid(run.f["ux"]), cmap="RdBu_r",
                           vmin=-m, vmax=m, shading="nearest")
        streamlines(ax, run, xlim, ylim)
        add_wedge(ax, run)
        ax.axhline(-40, color="k", ls="--", lw=0.8)
        ax.set_xlim(*xlim); ax.set_ylim(*ylim); ax.set_aspect("equal")
        ax.set_xlabel("x [σ]")
        if not run.physics.startswith("continuum"):
            mach = (f"Mach {run.s['mach_inlet']:.1f} below the inlet" if "mach_inlet" in run.s
                    else f"injected Mach {run.s.get('inflow', {}).get('mach', float('nan')):.1f}")
            sub = f"{mach}, g_eff {run.s.get('free_stream_acceleration_ms2', float('nan')):.2f} m/s²"
            u = run.s.get("max_horizontal_velocity_ms")
            if isinstance(u, (int, float)):
                sub += f"\nmax |u_x| {u:.3f} m/s"
                ref = e097_reference(runs, run)
                if ref is not None:  # the paper: lowering e from 0.97 to 0.90 lowers it by 27 %
                    sub += f" (paper: 27 % below e = 0.97's, {(1 - PAPER['max_ux_drop_e090']) * ref:.3f})"
        else:
            sub = f"g = {run.s.get('gravity_ms2', float('nan')):.2f} m/s²"
        ax.set_title(f"{run.short()}\n{sub}", fontsize=9)
    for row in axes:
        row[0].set_ylabel("y [σ]")
    everything = np.concatenate([r.f["ux"][np.isfinite(r.f["ux"])] for r in runs])
    if spare:
        cax = spare[0].inset_axes([0.08, 0.15, 0.07, 0.7])
        fig.colorbar(im, cax=cax, label="u_x [m/s]", extend=clipped(everything, -m, m))
    else:
        fig.colorbar(im, ax=axes.ravel().tolist(), label="u_x [m/s]", shrink=0.9, extend=clipped(everything, -m, m))
    suptitle(fig, "Fig. 2 analogue: horizontal velocity with streamlines (130 σ × 104 σ); dashed: the profile cut")
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    return out


def fig3(run, out):
    yb = -run.height
    xlim, ylim = (-70, 70), (yb - 30, yb + 25)
    fig, ax = plt.subplots(figsize=(8, 3.6), constrained_layout=True)
    m = np.nanpercentile(np.abs(run.f["ux"]), 99.5)
    im = ax.pcolormesh(run.f["x"], run.f["y"], np.ma.masked_invalid(run.f["ux"]), cmap="RdBu_r", vmin=-m, vmax=m,
                       shading="nearest")
    streamlines(ax, run, xlim, (ylim[0], ylim[1]), density=1.5)
    add_wedge(ax, run)
    ax.set_xlim(*xlim); ax.set_ylim(*ylim); ax.set_aspect("equal")
    ax.set_xlabel("x [σ]"); ax.set_ylabel("y [σ]")
    fig.colorbar(im, ax=ax, label="u_x [m/s]", extend=clipped(run.f["ux"], -m, m))
    ax.set_title(f"Fig. 3 analogue: expansion fans at the base corners (55 σ tall)\n{run.short()}; "
                 "white: too few particles", fontsize=9)
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    return out


CUT_FIELDS = {"ux": "u_x [m/s]", "volume_fraction": "volume fraction", "T": "T [m²/s²]"}


def cut_profiles(runs, out, names, title, width, ycut=-40.0):
    """The fields `names` along the cut y = ycut, runs overlaid, with +-2 block standard errors
    where a run has them (a continuum run has none)."""
    fig, axes = plt.subplots(1, len(names), figsize=(width, 3.8), constrained_layout=True, squeeze=False)
    axes = axes[0]
    for run in runs:
        j = int(np.argmin(np.abs(run.f["y"] - ycut)))
        x = run.f["x"]
        for ax, name in zip(axes, names):
            v = run.f[name][j]
            line, = ax.plot(x, v, lw=1.2, label=run.short())
            e = run.f.get(name + "_stderr")
            if isinstance(e, np.ndarray) and np.any(np.nan_to_num(e[j]) > 0):
                ax.fill_between(x, v - 2 * e[j], v + 2 * e[j], color=line.get_color(), alpha=0.25, lw=0)
            ax.set_ylabel(CUT_FIELDS[name])
            if name == "T":  # the free stream's T is orders of magnitude below the shocked gas's
                ax.set_yscale("log")
    for ax in axes:
        ax.set_xlabel("x [σ]")
    legend_outside(axes[-1])
    suptitle(fig, f"{title}: profiles along y = {ycut:.0f} σ (bands: ±2 block standard errors)")
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    return out


def fig4(runs, out):
    return cut_profiles(runs, out, ("ux", "volume_fraction", "T"), "Fig. 4/5 analogue", 17)


def fig_methods(runs, out):
    """One case by several methods (MD, DSMC, continuum): u_x, volume fraction and T."""
    return cut_profiles(runs, out, ("ux", "volume_fraction", "T"), "one case, three methods", 17)


def maps(run, out):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.6), constrained_layout=True)
    for ax, (name, label, cmap, log) in zip(axes, [("mach", "Mach number (dense JR sound speed)", "cividis", False),
                                                  ("T", "T [m²/s²]", "magma", True),
                                                  ("volume_fraction", "volume fraction", "viridis", False)]):
        data = np.ma.masked_invalid(run.f[name])
        norm = matplotlib.colors.LogNorm(vmin=max(np.nanpercentile(run.f[name], 1), 1e-8),
                                         vmax=np.nanpercentile(run.f[name], 99.9)) if log else None
        kw = {} if log else dict(vmin=np.nanpercentile(run.f[name], 1), vmax=np.nanpercentile(run.f[name], 99.5))
        im = ax.pcolormesh(run.f["x"], run.f["y"], data, cmap=cmap, shading="nearest", norm=norm, **kw)
        add_wedge(ax, run)
        ax.set_aspect("equal"); ax.set_xlabel("x [σ]")
        fig.colorbar(im, ax=ax, label=label, shrink=0.85, extend=clipped(run.f[name], *im.get_clim()))
    axes[0].set_ylabel("y [σ]")
    suptitle(fig, f"{run.label} ({run.s.get('averaging_window_s', 0):.0f} s averaged)")
    save_figure(fig, out, dpi=120)
    plt.close(fig)
    return out


def mach_freestream(run, out, xs=(15.0, 30.0, 45.0, 60.0)):
    f = run.f
    if "mach" not in f or "ux_stderr" not in f:
        return None
    x, y = f["x"], f["y"]
    with_c = "sound_speed" in f
    if with_c:
        fig, (ax, axc) = plt.subplots(2, 1, figsize=(7, 6.6), sharex=True, constrained_layout=True,
                                      gridspec_kw={"height_ratios": [3, 2]})
    else:
        fig, ax = plt.subplots(figsize=(7, 4.4), constrained_layout=True)
    for k, x0 in enumerate(xs):
        cols = np.abs(np.abs(x) - x0) <= 2.0
        rows = y > -5
        m = f["mach"][np.ix_(rows, cols)]
        ux, se = f["ux"][np.ix_(rows, cols)], f["ux_stderr"][np.ix_(rows, cols)]
        free = np.abs(ux) <= 2 * se
        mf = np.where(free, m, np.nan)
        with warnings.catch_warnings():  # rows with no free-stream bin: NaN, not a warning
            warnings.simplefilter("ignore", RuntimeWarning)
            mean_free, mean_all = np.nanmean(mf, axis=1), np.nanmean(m, axis=1)
        c = f"C{k}"
        ax.plot(y[rows], mean_free, "-o", ms=3, color=c, label=f"|x| = {x0:g} sigma (|u_x| < 2 se)")
        ax.plot(y[rows], mean_all, "o", ms=3, mfc="none", color=c, alpha=0.5)
        if with_c:
            cf = np.where(free, f["sound_speed"][np.ix_(rows, cols)], np.nan)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                axc.plot(y[rows], np.nanmean(cf, axis=1), "-o", ms=3, color=c)
    ax.axvline(0, color="0.5", lw=0.8)
    ax.text(0.5, 0.02, "tip", transform=ax.get_xaxis_transform(), color="0.4")
    # the paper's values: Mach 7 where the grains enter, 12 in the free stream at the tip
    y_in = float(np.nanmax(y[y > -5]))
    ax.plot([y_in], [PAPER["mach_entry"]], "k*", ms=11, label="paper: Mach 7 at entry")
    ax.plot([0.0], [PAPER["mach_tip"]], "kD", ms=7, label="paper: Mach 12 at the tip")
    xlabel = "height above the tip y [σ] (the flow runs left to right: inlet at the left)"
    ax.set_ylabel("Mach number (dense sound speed)")
    ax.invert_xaxis()
    legend_outside(ax)
    if with_c:
        # the paper's "typical sound speed ... 0.09 m/s", beside the free stream's own
        axc.axhline(PAPER["sound_speed_ms"], color="k", ls="--", lw=1,
                    label=f"paper: typical sound speed {PAPER['sound_speed_ms']:g} m/s")
        c_in = run.s.get("sound_speed_inlet_ms")
        if isinstance(c_in, (int, float)) and np.isfinite(c_in):
            axc.plot([y_in], [c_in], "k*", ms=11, mfc="none",
                     label=f"granshock near the inlet: {c_in:.3f} m/s")
        axc.set_ylabel("sound speed [m/s]")
        axc.set_ylim(bottom=0)
        axc.set_xlabel(xlabel)
        legend_outside(axc)
    else:
        ax.set_xlabel(xlabel)
    ax.set_title(f"free-stream Mach number from the inlet to the tip: {run.short()}", fontsize=9)
    save_figure(fig, out, dpi=130)
    plt.close(fig)
    return out


def free_fall(runs, out):
    """The free stream's mean u_y^2 against height for the first two MD runs: free fall with an acceleration
    g_eff is a line of slope -2 g_eff. The points are the rows the MD's fit uses (4 sigma above the
    tip to 4 sigma below the inlet, 0.25 to 0.5 of the cell width from the axis, count-weighted);
    drawn through their centroid: the run's own fit (summary free_stream_acceleration_ms2) and the
    paper's g_eff (8.9 m/s^2 with plate friction, 9.8 without)."""
    # the first two MD runs: the paper's two cases (with and without plate friction)
    md = [r for r in runs if r.physics.startswith("MD") and "free_stream_acceleration_ms2" in r.s][:2]
    if not md:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 4.8), constrained_layout=True)
    for k, r in enumerate(md):
        cell = r.cfg.get("cell", {})
        width, inlet = float(cell.get("width", 160.0)), float(cell.get("inlet_height", 42.0))
        apex = float(r.cfg.get("wedge", {}).get("apex_x", 0.0))
        sigma_m = r.s["units"]["sigma_m"]
        x, y, uy, c = r.f["x"], r.f["y"], r.f["uy"], r.f["count"]
        cols = (np.abs(x - apex) >= 0.25 * width) & (np.abs(x - apex) <= 0.5 * width)
        h, v2 = [], []
        for j in np.where((y >= 4.0) & (y <= inlet - 4.0))[0]:
            u, w = uy[j, cols], c[j, cols]
            ok = np.isfinite(u) & (w > 0)
            if ok.any():
                h.append(y[j] * sigma_m)
                v2.append((np.sum(u[ok] * w[ok]) / np.sum(w[ok])) ** 2)
        if len(h) < 3:
            continue
        h, v2 = np.array(h), np.array(v2)
        col = f"C{k}"
        g_fit = r.s["free_stream_acceleration_ms2"]
        g_paper = PAPER["g_eff_plate_friction"] if float(r.cfg.get("plates", {}).get("friction", 0.0)) > 0 \
            else PAPER["g_eff_no_plate_friction"]
        hh = np.array([h.min(), h.max()])
        ax.plot(h * 1e3, v2, "o", ms=4, color=col, label=r.short())
        ax.plot(hh * 1e3, v2.mean() - 2 * g_fit * (hh - h.mean()), "-", color=col,
                label=f"its fit: g_eff = {g_fit:.2f} m/s²")
        ax.plot(hh * 1e3, v2.mean() - 2 * g_paper * (hh - h.mean()), ":", lw=2, color=col,
                label=f"paper: g_eff = {g_paper:g} m/s²")
    ax.set_xlabel("height above the wedge tip [mm]")
    ax.set_ylabel("free-stream ⟨u_y⟩² [m²/s²]")
    ax.invert_xaxis()
    legend_outside(ax)
    ax.set_title("free fall of the free stream: slope −2 g_eff (the flow runs left to right)", fontsize=9)
    save_figure(fig, out, dpi=130)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--methods", nargs="+", default=[], help="runs of one case by several methods (fig_methods_cut.png)")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    for d in a.runs + a.methods:
        if not os.path.exists(os.path.join(d, "fields.h5")):
            sys.exit(f"figures: '{d}' has no fields.h5 (expected a granshock wedge run directory)")
    runs = [Run(d) for d in a.runs]
    made = [fig1(runs[0], os.path.join(a.out, "fig1_snapshot.png")),
            fig2(runs, os.path.join(a.out, "fig2_ux.png")),
            fig3(runs[0], os.path.join(a.out, "fig3_fan.png")),
            fig4(runs, os.path.join(a.out, "fig4_profiles.png")),
            maps(runs[0], os.path.join(a.out, "maps.png")),
            mach_freestream(runs[0], os.path.join(a.out, "mach_freestream.png")),
            free_fall(runs, os.path.join(a.out, "fig_free_fall.png"))]
    if a.methods:
        made.append(fig_methods([Run(d) for d in a.methods], os.path.join(a.out, "fig_methods_cut.png")))
    for m in made:
        if m:
            print(m)


if __name__ == "__main__":
    main()
