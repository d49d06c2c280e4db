#!/usr/bin/python3
"""Score granshock track against the synthetic camera's truth (granshock render).

usage: /usr/bin/python3 python/granshock/track_eval.py FRAMES_DIR/truth.h5 TRACK_DIR/tracks.h5 [--out eval.json]
       [--margin PX] [--match SIGMA]

Truth particles closer than --margin px (default 8) to the image edge are not scored. A truth
particle is detected when a feature lies within --match sigma (default 0.4) of it, pairing nearest
first. Reported: detected fraction (all, and for close pairs: another particle within 1 sigma in
projection), false detections per frame, rms position error [sigma], rms velocity error relative
to the mean speed, and the fraction of tracks followed whole (every scored frame of the particle
matched, all to one track id; a particle that leaves the view and returns starts a new track).
"""
import argparse
import json
import sys

import h5py
import numpy as np


def load(path, keys):
    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in keys}, dict(f.attrs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("truth")
    ap.add_argument("tracks")
    ap.add_argument("--out")
    ap.add_argument("--margin", type=float, default=8.0)
    ap.add_argument("--match", type=float, default=0.4)
    ap.add_argument("--width", type=int, default=1024)
    ap.add_argument("--height", type=int, default=1024)
    a = ap.parse_args(argv)
    t, _ = load(a.truth, ["frame", "id", "x", "y", "vx", "vy", "x_px", "y_px"])
    d, _ = load(a.tracks, ["frame", "id", "x", "y", "vx", "vy"])
    inside = ((t["x_px"] > a.margin) & (t["y_px"] > a.margin) &
              (t["x_px"] < a.width - 1 - a.margin) & (t["y_px"] < a.height - 1 - a.margin))
    nf = int(t["frame"].max()) + 1
    matched_id = np.full(len(t["frame"]), -1, dtype=np.int64)
    err, verr, speeds, close_flags, det_flags = [], [], [], [], []
    false_pos = 0
    for k in range(nf):
        ti = np.nonzero(t["frame"] == k)[0]
        di = np.nonzero(d["frame"] == k)[0]
        if len(ti) == 0:
            continue
        tx, ty = t["x"][ti], t["y"][ti]
        dist = np.hypot(tx[:, None] - d["x"][di][None, :], ty[:, None] - d["y"][di][None, :]) if len(di) else np.zeros((len(ti), 0))
        # close pairs in projection
        tt = np.hypot(tx[:, None] - tx[None, :], ty[:, None] - ty[None, :])
        np.fill_diagonal(tt, np.inf)
        close = tt.min(axis=1) < 1.0 if len(ti) > 1 else np.zeros(len(ti), bool)
        used_t, used_d = set(), set()
        if dist.size:
            order = np.argsort(dist, axis=None)
            for flat in order:
                i, j = divmod(int(flat), dist.shape[1])
                if dist[i, j] > a.match:
                    break
                if i in used_t or j in used_d:
                    continue
                used_t.add(i); used_d.add(j)
                r = ti[i]
                matched_id[r] = d["id"][di[j]]
                if inside[r]:
                    err.append(dist[i, j])
                    if np.isfinite(d["vx"][di[j]]):
                        verr.append(np.hypot(d["vx"][di[j]] - t["vx"][r], d["vy"][di[j]] - t["vy"][r]))
        for i in range(len(ti)):
            if inside[ti[i]]:
                det_flags.append(i in used_t)
                close_flags.append(bool(close[i]))
                speeds.append(np.hypot(t["vx"][ti[i]], t["vy"][ti[i]]))
        # false detections: unmatched features well inside the image
        for j in range(len(di)):
            if j not in used_d:
                false_pos += 1
    det_flags, close_flags = np.array(det_flags), np.array(close_flags)
    whole, scored = 0, 0
    for pid in np.unique(t["id"]):
        rows = np.nonzero((t["id"] == pid) & inside)[0]
        rows = rows[np.argsort(t["frame"][rows])]
        # each visit (a run of consecutive scored frames) is one track to follow: a particle that
        # leaves the view and comes back is a new track
        runs = np.split(rows, np.nonzero(np.diff(t["frame"][rows]) != 1)[0] + 1) if len(rows) else []
        for run in runs:
            if len(run) < 3:
                continue
            scored += 1
            ids = matched_id[run]
            if np.all(ids >= 0) and len(np.unique(ids)) == 1:
                whole += 1
    mean_speed = float(np.mean(speeds)) if speeds else float("nan")
    res = {
        "frames": nf,
        "truth_scored": int(len(det_flags)),
        "detected_fraction": float(det_flags.mean()) if len(det_flags) else float("nan"),
        "close_pairs_scored": int(close_flags.sum()),
        "close_pairs_detected_fraction": float(det_flags[close_flags].mean()) if close_flags.any() else float("nan"),
        "false_detections_per_frame": false_pos / nf,
        "position_rms_error_sigma": float(np.sqrt(np.mean(np.square(err)))) if err else float("nan"),
        "velocity_rms_error_relative": float(np.sqrt(np.mean(np.square(verr))) / mean_speed) if verr else float("nan"),
        "mean_speed_sigma_per_s": mean_speed,
        "tracks_scored": scored,
        "tracks_whole_fraction": whole / scored if scored else float("nan"),
    }
    text = json.dumps(res, indent=2)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text + "\n")
    print(text)


if __name__ == "__main__":
    sys.exit(main())
