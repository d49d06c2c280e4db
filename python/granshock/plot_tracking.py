#!/usr/bin/python3
"""Figure for docs/tracking.md: a synthetic frame with the detections, and the round trip
(u_x and area fraction from the tracks beside the MD's own fields of the same frames).

usage: /usr/bin/python3 python/granshock/plot_tracking.py FRAMES_DIR TRACK_DIR FIELDS_DIR --out FIG.png
"""
import argparse
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from granshock import io  # noqa: E402
from granshock.figure_check import save as save_figure  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_png(path):
    return plt.imread(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("frames")
    ap.add_argument("track")
    ap.add_argument("fields")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    img = read_png(os.path.join(a.frames, "frame_000010.png"))
    with h5py.File(os.path.join(a.track, "tracks.h5"), "r") as f:
        fr, x, y = f["frame"][()], f["x_px"][()], f["y_px"][()]
    direct = io.read_fields(os.path.join(a.frames, "md", "fields.h5"))
    tracked = io.read_fields(os.path.join(a.fields, "fields.h5"))
    fig, ax = plt.subplots(1, 4, figsize=(17, 4.3), constrained_layout=True)
    ax[0].imshow(img, cmap="gray", vmin=0, vmax=np.percentile(img, 99.9))
    sel = fr == 10
    ax[0].scatter(x[sel], y[sel], s=40, facecolors="none", edgecolors="r", lw=0.6)
    ax[0].set_title("frame 10 (16-bit, 12 px/σ) and its detections", fontsize=9)
    ax[0].set_xlabel("x_px"); ax[0].set_ylabel("y_px")
    tx, ty = tracked["x"], tracked["y"]
    xl, yl = (tx.min() - 0.5, tx.max() + 0.5), (ty.min() - 0.5, ty.max() + 0.5)
    m = np.nanpercentile(np.abs(direct["ux"]), 99)
    for k, (f, title) in enumerate(((direct, "u_x, MD fields of the same frames"), (tracked, "u_x from the tracks"))):
        im = ax[1 + k].pcolormesh(f["x"], f["y"], np.ma.masked_invalid(f["ux"]), cmap="RdBu_r", vmin=-m, vmax=m,
                                  shading="nearest")
        ax[1 + k].set_xlim(*xl); ax[1 + k].set_ylim(*yl); ax[1 + k].set_aspect("equal")
        ax[1 + k].set_title(title, fontsize=9); ax[1 + k].set_xlabel("x [σ]")
    fig.colorbar(im, ax=ax[1:3].tolist(), label="u_x [m/s]", shrink=0.85)
    ycut = -45.5
    for f, lab, st in ((direct, "MD", "-"), (tracked, "tracked", "--")):
        j = int(np.argmin(np.abs(f["y"] - ycut)))
        ax[3].plot(f["x"], f["ux"][j], st, label=f"u_x {lab}")
        ax[3].plot(f["x"], 20 * f["area_fraction"][j], st, label=f"20 × area fraction {lab}")
    ax[3].set_xlim(*xl); ax[3].set_xlabel("x [σ]"); ax[3].legend(fontsize=7)
    ax[3].set_title(f"profiles along y = {ycut} σ", fontsize=9)
    save_figure(fig, a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
