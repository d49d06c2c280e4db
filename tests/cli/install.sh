#!/usr/bin/env bash
# cmake --install: PREFIX/bin/granshock, PREFIX/share/granshock/configs and the
# Python package in PREFIX/lib/python3/dist-packages; the installed executable finds the configs
# and figure scripts beside itself (not in the source tree), and `import granshock` from PREFIX
# works with Debian's python3, runs the engine and finds the installed configs.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
BUILD=$(dirname "$GS")
cmake --install "$BUILD" --prefix "$OUT/prefix" > "$OUT/install.log"
P="$OUT/prefix"
for f in bin/granshock share/granshock/configs/paper/wedge.toml share/granshock/configs/haff.toml \
         lib/python3/dist-packages/granshock/__init__.py lib/python3/dist-packages/granshock/figures.py \
         share/doc/granshock/README.md share/doc/granshock/docs/formats.md; do
  test -e "$P/$f" || { echo "FAIL: $P/$f not installed"; exit 1; }
done
ls "$P"/lib/python3/dist-packages/granshock/_granshock*.so > /dev/null
test -e "$P/lib/granshock/libgranshock_implicit.so" || { echo "FAIL: the PETSc plugin not installed"; exit 1; }
# the installed executable runs from anywhere, its configs found beside it: a wedge run and the
# figures drawn by the installed scripts (the source tree's python/ is not used)
cd "$OUT"
"$P/bin/granshock" --version | grep -q "granshock"
"$P/bin/granshock" md "$P/share/granshock/configs/paper/wedge_no_wall_friction.toml" --set sample.window=0.2 \
  --set run.warmup_time=0.5 --quiet --out "$OUT/run" > /dev/null
"$P/bin/granshock" figures "$OUT/run" --out "$OUT/figs" > "$OUT/figs.log"
ls "$OUT"/figs/*.png > /dev/null
# figures says what it wrote, and a failing script's own exit code and message (it printed
# nothing on success and "exit 256" on failure)
grep -Eq "granshock figures: wrote [1-9][0-9]* figures to .*fig2_ux.png" "$OUT/figs.log" || { cat "$OUT/figs.log"; exit 1; }
rc=0; "$P/bin/granshock" figures "$OUT" --out "$OUT/figs-bad" > /dev/null 2> "$OUT/figs-err.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "exited with 1" "$OUT/figs-err.txt" && grep -q "has no fields.h5" "$OUT/figs-err.txt" || {
  echo "FAIL: a failing figure script was reported as:"; cat "$OUT/figs-err.txt"; exit 1; }
# the installed executable's implicit continuum opens the installed plugin, not the build tree's
# (the dynamic linker's record of the files it opened)
LD_DEBUG=files LD_DEBUG_OUTPUT="$OUT/ld" "$P/bin/granshock" continuum \
  "$P/share/granshock/configs/paper/continuum.toml" --set continuum.cell=4 --quiet --out "$OUT/cont" > /dev/null
grep -h "file=.*libgranshock_implicit" "$OUT"/ld.* | grep -q "file=$P/bin/../lib/granshock/libgranshock_implicit.so" || {
  echo "FAIL: the installed executable did not open the installed plugin:"; grep -h "libgranshock_implicit" "$OUT"/ld.*; exit 1; }
rm -f "$OUT"/ld.*
# the package from PREFIX (PYTHONPATH before the build tree's granshock.pth), its configs beside it
PYTHONPATH="$P/lib/python3/dist-packages" /usr/bin/python3 - "$P" <<'PY'
import os, sys
import granshock
prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(granshock.__file__).startswith(prefix), granshock.__file__
assert granshock._core is not None and os.path.realpath(granshock._core.__file__).startswith(prefix), granshock._core
assert os.path.realpath(granshock.CONFIGS) == os.path.join(prefix, "share", "granshock", "configs"), granshock.CONFIGS
# the sweep drivers default to the installed executable and configs, not to a source tree
from granshock import sweep_runs
exe, configs = sweep_runs.default_paths()
assert os.path.realpath(exe) == os.path.join(prefix, "bin", "granshock") and os.access(exe, os.X_OK), exe
assert os.path.realpath(configs) == os.path.join(prefix, "share", "granshock", "configs"), configs
sim = granshock.md.Simulation(os.path.join(granshock.CONFIGS, "haff.toml"), sets={"particles.count": 200})
sim.run(until=1.0)
assert sim.count == 200 and sim.time == 1.0
# the installed module's implicit solve opens the installed plugin (PREFIX/lib/granshock)
s = granshock.continuum.solve(os.path.join(granshock.CONFIGS, "paper", "continuum.toml"), out="py-cont",
                              sets={"continuum.cell": 4, "run.progress": False})
assert s["state"] == "steady", s["state"]
with open("/proc/self/maps") as f:
    plugins = {l.split()[-1] for l in f if "libgranshock_implicit" in l}
assert plugins and all(os.path.realpath(p).startswith(os.path.join(prefix, "lib", "granshock")) for p in plugins), plugins
print("installed package:", granshock.__file__)
PY
# the install says where the interpreter will find the package; for a prefix it searches (here the
# user site under HOME/.local, as /usr/local/lib/python3.N/dist-packages for PREFIX=/usr/local) it
# writes granshock.pth there, and import granshock without PYTHONPATH, from another directory,
# gives the installed package (Debian's interpreter never searched PREFIX/lib/python3/dist-packages
# for /usr/local)
grep -q "searches no site directory under $(realpath "$P")" "$OUT/install.log" || { cat "$OUT/install.log"; exit 1; }
H="$OUT/home"; mkdir -p "$H"
HOME="$H" cmake --install "$BUILD" --prefix "$H/.local" > "$OUT/install-user.log"
grep -q "import granshock: $H/.local/lib/python3.*/site-packages/granshock.pth" "$OUT/install-user.log" || {
  cat "$OUT/install-user.log"; exit 1; }
mkdir -p "$OUT/elsewhere"; cd "$OUT/elsewhere"
env -u PYTHONPATH HOME="$H" /usr/bin/python3 -c "import granshock, os, sys
assert os.path.realpath(granshock.__file__).startswith(os.path.realpath(sys.argv[1])), granshock.__file__
assert granshock._core is not None
print('install OK:', granshock.__file__)" "$H/.local"
