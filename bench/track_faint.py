#!/usr/bin/env python3
"""Faint small spots: how many the default detection threshold finds, and how many false features
it makes (issue 35: the old default, 5 x a MAD noise estimate, found 57 % of trackpy-style spots of
diameter 7 at SNR 5).

Frames in the style of trackpy's own generator (trackpy.artificial.draw_spots: uniform integer
noise in [0, level], Gaussian spots of radius of gyration `size`, 8-bit, peak 255), and the same
with Gaussian noise (a camera's read and shot noise); SNR = spot peak / noise standard deviation.
150 spots on 512 x 512 px at least 2 diameters apart, 4 frames per case, fixed seeds; a spot is
found when a feature lies within 2 px of it, a feature is false when no spot lies within 2 px.

    PYTHONPATH=python GRANSHOCK_BUILD=build /usr/bin/python3 bench/track_faint.py
"""
import json
import sys

import numpy as np

import granshock


def frame(rng, noise, size, snr, n=150, width=512, d=7, peak=255.0):
    std = peak / snr
    sig = size / np.sqrt(2)  # a 2-D Gaussian's radius of gyration is sqrt(2) x its width
    pos = []
    while len(pos) < n:
        p = rng.uniform(d, width - d, 2)
        if all(np.hypot(*(p - q)) > 2 * d for q in pos):
            pos.append(p)
    pos = np.array(pos)
    if noise == "uniform":
        level = int(round(std * np.sqrt(12)))  # uniform on [0, level]: standard deviation level / sqrt(12)
        img = rng.integers(0, level + 1, (width, width)).astype(float)
    else:
        img = 100.0 + rng.normal(0.0, std, (width, width))
    y, x = np.mgrid[0:width, 0:width]
    for px, py in pos:
        sl = (slice(max(int(py) - 4 * d, 0), int(py) + 4 * d), slice(max(int(px) - 4 * d, 0), int(px) + 4 * d))
        img[sl] += peak * np.exp(-((x[sl] - px) ** 2 + (y[sl] - py) ** 2) / (2 * sig ** 2))
    return np.clip(np.rint(img), 0, 65535).astype(np.uint16), pos


def score(df, pos):
    xy = df[["x", "y"]].to_numpy()
    if not len(xy):
        return 0, 0
    dist = np.hypot(xy[:, None, 0] - pos[None, :, 0], xy[:, None, 1] - pos[None, :, 1])
    return int((dist.min(axis=0) < 2).sum()), int((dist.min(axis=1) >= 2).sum())


def main():
    rows = []
    for noise in ("uniform", "gaussian"):
        for size in (1.5, 2.0):
            rng = np.random.default_rng(7)
            tot = {"found": 0, "false": 0, "spots": 0}
            for _ in range(4):
                img, pos = frame(rng, noise, size, 5.0)
                fo, fa = score(granshock.track.locate(img, diameter=7), pos)
                tot["found"] += fo
                tot["false"] += fa
                tot["spots"] += len(pos)
            rows.append({"noise": noise, "size_px": size, "snr": 5.0, "diameter_px": 7,
                         "found_fraction": tot["found"] / tot["spots"],
                         "false_per_spot": tot["false"] / tot["spots"], "spots": tot["spots"]})
    print("| noise | spot radius of gyration [px] | found | false per spot |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['noise']} | {r['size_px']} | {100 * r['found_fraction']:.1f} % | {100 * r['false_per_spot']:.2f} % |")
    if len(sys.argv) > 1:
        json.dump(rows, open(sys.argv[1], "w"), indent=1)


if __name__ == "__main__":
    main()
