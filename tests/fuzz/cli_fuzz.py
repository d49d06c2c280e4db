#!/usr/bin/python3
"""Issue 37 item 8: the command line's options, fuzzed (black box, a fixed seed).

Each trial takes a small valid command of one subcommand (md, dsmc, continuum, compare, shock,
profile, streamlines, fields, track, render, sweep), then gives 1 to 3 of that subcommand's own
options (read from its --help, so a new option is fuzzed without touching this file), or a --set
of one of its config keys, a hostile value: NaN, +-inf, -1, 0, 1e300, 2^63, an empty string, a
string, a TOML date, a path that does not exist, a file of the wrong kind. Every trial must end
with exit status 0, 2 (bad input) or 4 (the simulation could not go on), a non-zero one with one
line naming what was wrong ("granshock: error: ..."
or CLI11's own message and its hint), never a crash, HDF5's error stack or an uncaught exception;
a trial still running after its time limit passes only if it prints progress (a long run the
arguments asked for), never when silent (a hang).

    /usr/bin/python3 tests/fuzz/cli_fuzz.py GRANSHOCK SRC OUT [SECONDS] [SEED]
"""
import os
import random
import re
import shutil
import subprocess
import sys
import time

GS, SRC, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
BUDGET = float(sys.argv[4]) if len(sys.argv) > 4 else 60.0
SEED = int(sys.argv[5]) if len(sys.argv) > 5 else 37
LIMIT = 15.0  # seconds a trial may run
ENV = dict(os.environ, OMP_NUM_THREADS="1", GRANSHOCK_MEMORY_LIMIT_GB="4")


def run(args, timeout=120):
    return subprocess.run([GS] + args, capture_output=True, text=True, timeout=timeout, env=ENV)


def fixtures():
    """Small real inputs: a wedge run (fields, config, trajectory), its frames and tracks."""
    shutil.rmtree(OUT, ignore_errors=True)
    os.makedirs(OUT)
    w = f"{OUT}/wedge"
    r = run(["md", f"{SRC}/configs/paper/wedge.toml", "--set", "sample.window=0.05", "--set",
             "run.warmup_time=0.05", "--set", "output.trajectory_interval=0.01", "--quiet", "--out", w])
    assert r.returncode == 0, r.stderr
    r = run(["render", w, "--frames", "3", "--quiet", "--out", f"{OUT}/frames"])
    assert r.returncode == 0, r.stderr
    r = run(["track", f"{OUT}/frames", "--frame-interval", "0.001", "--config",
             f"{OUT}/frames/calibration.toml", "--quiet", "--out", f"{OUT}/track"])
    assert r.returncode == 0, r.stderr
    return w


HOSTILE = ["nan", "inf", "-inf", "-1", "0", "1e300", "9223372036854775808", "", "x", "1979-05-27",
           "/nonexistent/file.h5", "1,2", "[1,2,3]", "-0", "1e-320"]


def bases(w):
    """A small valid command per subcommand; 'D' is replaced by a fresh output path."""
    f = f"{w}/fields.h5"
    box = ["md", f"{SRC}/configs/box.toml", "--set", "particles.count=108", "--set",
           "run.collisions_per_particle=2"]
    return {
        "md": box + ["--out", "D"],
        "dsmc": ["dsmc", f"{SRC}/configs/paper/dsmc_no_wall_friction.toml", "--set", "sample.window=0.02",
                 "--set", "run.warmup_time=0.02", "--out", "D"],
        "continuum": ["continuum", f"{SRC}/configs/paper/continuum.toml", "--set",
                      'continuum.solver="explicit"', "--set", "run.max_time=0.005", "--out", "D"],
        "compare": ["compare", f, f, "--out", "D.json"],
        "shock": ["shock", f, "--out", "D.json"],
        "profile": ["profile", f, "--from", "-20,-10", "--to", "20,-10", "--out", "D.csv"],
        "streamlines": ["streamlines", f, "--out", "D.csv"],
        "fields": ["fields", f"{OUT}/track/tracks.h5", "--out", "D"],
        "track": ["track", f"{OUT}/frames", "--frame-interval", "0.001", "--config",
                  f"{OUT}/frames/calibration.toml", "--out", "D"],
        "render": ["render", w, "--frames", "2", "--out", "D"],
        "sweep": ["sweep", f"{SRC}/configs/box.toml", "--param", "particles.count=108", "--set",
                  "run.collisions_per_particle=2", "--out", "D"],
    }


def options_of(sub):
    """The long options a subcommand's --help lists, with whether each takes a value."""
    text = run([sub, "--help"]).stdout
    opts = []
    for m in re.finditer(r"^\s+(?:-\w,)?(--[\w-]+)(?:\s+(\S+))?", text, re.M):
        name, kind = m.group(1), m.group(2) or ""
        if name in ("--help", "--out", "--resume", "--force", "--quiet"):
            # --out is given; --resume/--force change the directory contract (tested elsewhere);
            # without --quiet a long run shows its progress, which tells it from a hang
            continue
        takes = bool(kind) and kind.isupper() or kind.startswith(("TEXT", "FLOAT", "INT", "UINT"))
        opts.append((name, takes))
    return opts


def config_keys(w):
    """Keys of the wedge and box configs (for --set key=hostile)."""
    keys = []
    for path in (f"{w}/config.effective.toml",):
        section = ""
        for line in open(path):
            line = line.strip()
            if line.startswith("["):
                section = line.strip("[]")
            elif "=" in line and not line.startswith("#"):
                keys.append(f"{section}.{line.split('=')[0].strip()}")
    return keys


def check(args, res, elapsed, timed_out, err):
    """'' when the trial behaved, else why not."""
    if timed_out:
        return "" if "[granshock]" in err else f"silent for {LIMIT:.0f} s (a hang)"
    rc = res.returncode
    if rc not in (0, 2, 4):  # 4: the simulation the arguments asked for could not go on
        return f"exit {rc}"
    if "HDF5-DIAG" in err or "terminate called" in err or "Traceback" in err:
        return "an error stack on stderr"
    if rc in (2, 4):
        lines = [l for l in err.splitlines() if l.strip() and not l.startswith("[granshock]")]
        if not lines:
            return f"exit {rc} with no message"
        if len(lines) > 2:
            return f"exit {rc} with {len(lines)} lines"
    return ""


def main():
    w = fixtures()
    rng = random.Random(SEED)
    base = bases(w)
    opts = {s: options_of(s) for s in base}
    keys = config_keys(w)
    # each base command runs as given: an exit 2 in a trial comes from its hostile values
    for sub, args in base.items():
        r = run([a.replace("D", f"{OUT}/base-{sub}") if a in ("D", "D.json", "D.csv") else a
                 for a in args] + ["--quiet"] * (sub in ("md", "dsmc", "continuum", "sweep", "render", "track")))
        assert r.returncode == 0, f"the base command of {sub} failed: {r.stderr}"
    failures, trials, start, n = [], 0, time.time(), 0
    by_rc = {}
    while time.time() - start < BUDGET:
        sub = rng.choice(sorted(base))
        out = f"{OUT}/t{n:04d}"
        n += 1
        args = [a.replace("D", out) if a in ("D", "D.json", "D.csv") else a for a in base[sub]]
        for _ in range(rng.randint(1, 3)):
            if rng.random() < 0.25 and sub in ("md", "dsmc", "continuum", "sweep"):
                args += ["--set", f"{rng.choice(keys)}={rng.choice(HOSTILE)}"]
            elif opts[sub]:
                name, takes = rng.choice(opts[sub])
                args += [name] + ([rng.choice(HOSTILE)] if takes else [])
        t0 = time.time()
        proc = subprocess.Popen([GS] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True, env=ENV)
        timed_out = False
        try:
            _, err = proc.communicate(timeout=LIMIT)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
            timed_out = True
        res = subprocess.CompletedProcess(args, proc.returncode, "", err)
        why = check(args, res, time.time() - t0, timed_out, err)
        trials += 1
        by_rc[proc.returncode if not timed_out else "long run"] = by_rc.get(
            proc.returncode if not timed_out else "long run", 0) + 1
        if why:
            failures.append(f"{why}: granshock {' '.join(args)}\n    {err.strip()[-600:]}")
        shutil.rmtree(out, ignore_errors=True)
        for ext in (".json", ".csv", ".h5"):
            if os.path.exists(out + ext):
                os.remove(out + ext)
    print(f"cli fuzz: {trials} trials of {len(base)} subcommands, exit statuses {by_rc}")
    if failures:
        print(f"FAIL: {len(failures)} trials misbehaved:")
        for f in failures[:20]:
            print("  " + f)
        sys.exit(1)
    print("cli fuzz OK")


main()
