"""What the command-line drivers of sweeps (three_way.py, uniform_stream.py) share: where the
granshock executable and the shipped configs are, and running one granshock command with its
output in a log file. (regime_map.py runs in-process through the module instead.)"""
import os
import shlex
import signal
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))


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


def stop_runs_on_sigterm():
    """SIGTERM stops the granshock run in progress with this script (the script's main calls it)."""
    signal.signal(signal.SIGTERM, _stop)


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
