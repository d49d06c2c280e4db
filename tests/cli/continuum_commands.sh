#!/usr/bin/env bash
# `granshock continuum` on the oblique-shock validation case: reaches a steady state, writes the
# MD schema, and `granshock shock` finds the theta-beta-M angle within 0.5 degrees, with the
# implicit (default) and the explicit solver, whose steady states agree. Bad input is refused
# naming the key; a diverging run stops naming the cell and keeps the last finite state marked
# "diverged"; under mpirun -n 2 the implicit solver gives the one-rank steady state; on the
# paper case (4 sigma) the implicit and explicit steady states agree to 1e-3 rms, with and without
# the thin cell's plates.
set -euo pipefail
GS=$1; SRC=$2; OUT=$3
rm -rf "$OUT"; mkdir -p "$OUT"
"$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --quiet --out "$OUT/run" > "$OUT/log.txt"
grep -q "granshock continuum: steady" "$OUT/log.txt"
"$GS" shock "$OUT/run/fields.h5" --output "$OUT/shock.json" > /dev/null
"$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set continuum.solver=explicit --quiet --out "$OUT/explicit" > "$OUT/log-explicit.txt"
grep -q "granshock continuum: steady" "$OUT/log-explicit.txt"
# the paper case (4 sigma cells): the implicit and explicit steady states agree (the explicit run's
# positivity fallbacks are counted per region)
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --quiet --out "$OUT/paper-imp" > /dev/null
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set continuum.solver=explicit --quiet \
  --out "$OUT/paper-exp" > /dev/null
"$GS" compare "$OUT/paper-exp/fields.h5" "$OUT/paper-imp/fields.h5" --output "$OUT/paper-ie.json" > /dev/null
# the same with the thin cell's plates (drag, plate collisions, T_zz: five unknowns per cell)
for s in implicit explicit; do
  "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set plates.enabled=true \
    --set continuum.solver=$s --quiet --out "$OUT/plates-$s" > /dev/null
done
# the cell size must fit the domain exactly (80 x 60 sigma: 0.7 does not divide 60)
if "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set continuum.cell=0.7 --out "$OUT/bad" 2> "$OUT/err-fit.txt"; then
  echo "FAIL: a cell size that does not fit the inlet height accepted"; exit 1; fi
grep -q "continuum.cell" "$OUT/err-fit.txt"
# a run that goes non-finite (dense, inelastic, free slip: the wake empties and a momentum rate
# overflows) must stop with a non-zero status naming the cell, and keep the last finite state
rc=0
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.solver=explicit --set continuum.cell=2 \
  --set inflow.volume_fraction=0.05 --set collision.restitution=0.83 --set wedge.slip=free --set run.max_time=0.3 \
  --quiet --out "$OUT/diverge" 2> "$OUT/err-div.txt" || rc=$?
[ "$rc" -eq 4 ] || { echo "FAIL: a diverging run exited with $rc (expected 4)"; cat "$OUT/err-div.txt"; exit 1; }
grep -q "continuum diverged at t = .* in cell (" "$OUT/err-div.txt"
# a run that stays finite but runs away (a wall law that injects heat: a negative C_w in the
# C_w n T^{3/2} law feeds on its own temperature) must stop the same way once a cell holds 1000 x the
# energy per mass the inflow and gravity supply (it reached 1e11 m^2/s^2 and exited 0 before)
rc=0
"$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set wedge.heat_flux_coefficient=-5 \
  --quiet --out "$OUT/runaway" 2> "$OUT/err-runaway.txt" || rc=$?
[ "$rc" -eq 4 ] || { echo "FAIL: a run-away run exited with $rc (expected 4)"; cat "$OUT/err-runaway.txt"; exit 1; }
grep -q "diverged at pseudo step .*: ran away: specific energy .* in cell (" "$OUT/err-runaway.txt"
# the implicit solver on 2 ranks: the same steady state as on one (to the solver's tolerance)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# (OMP_NUM_THREADS unset: each rank must drop to one OpenMP thread by itself)
env -u OMP_NUM_THREADS mpirun -n 2 "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --quiet --out "$OUT/mpi2" > "$OUT/log-mpi.txt"
grep -q "steady after .* on 2 rank(s)" "$OUT/log-mpi.txt"
if "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set inflow.volume_fraction=0.7 --out "$OUT/bad" 2> "$OUT/err.txt"; then
  echo "FAIL: volume fraction 0.7 accepted"; exit 1; fi
grep -q "inflow.volume_fraction" "$OUT/err.txt"
if "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set continuum.cell=20 --out "$OUT/bad" 2> "$OUT/err2.txt"; then
  echo "FAIL: a grid too coarse for the wedge accepted"; exit 1; fi
grep -q "continuum.cell" "$OUT/err2.txt"
# OpenMP: the same result, bit for bit, on one and two threads (a grid large enough for threads)
for t in 1 2; do
  OMP_NUM_THREADS=$t "$GS" continuum "$SRC/configs/continuum/oblique_shock.toml" --set continuum.cell=2 --set run.max_time=0.05 \
    --set continuum.solver=explicit \
    --quiet --out "$OUT/omp$t" > /dev/null
done
h5diff "$OUT/omp1/fields.h5" "$OUT/omp2/fields.h5" > "$OUT/omp-diff.txt" || { echo "FAIL: OpenMP changes the result"; cat "$OUT/omp-diff.txt"; exit 1; }
# the paper's central scheme is unstable on the Mach-8 wedge: it must stop, name the cell and the
# time, and leave the last good state on disk
if "$GS" continuum "$SRC/configs/paper/continuum.toml" --set continuum.cell=4 --set continuum.scheme=paper --set continuum.solver=explicit --quiet \
     --out "$OUT/paper-scheme" 2> "$OUT/err3.txt"; then echo "FAIL: the paper scheme did not report its divergence"; exit 1; fi
grep -q 'scheme = "paper") diverged at t = .* in cell (' "$OUT/err3.txt"
test -s "$OUT/paper-scheme/fields.h5"
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
s = json.load(open(f"{out}/shock.json"))
theory = s["ideal_gas_angle_deg"]
for side in ("angle_left_deg", "angle_right_deg"):
    assert abs(s[side] - theory) < 0.5, (side, s[side], theory)
summ = json.load(open(f"{out}/run/summary.json"))
assert summ["steady"] and summ["final_residual"] < 1e-4 and summ["positivity_fallbacks"] == 0, summ
assert summ["solver"] == "implicit" and summ["implicit"]["stop_reason"] in ("converged", "mass_flux_criterion_residual_stalled"), summ
import h5py, numpy as np
def fields(d):
    f = h5py.File(f"{out}/{d}/fields.h5", "r")
    return {k: f[k][:] for k in ("volume_fraction", "ux", "uy", "T")}, f.attrs["state"]
imp, st_imp = fields("run")
exp, st_exp = fields("explicit")
mpi, st_mpi = fields("mpi2")
assert st_imp in (b"steady", "steady") and st_exp in (b"steady", "steady") and st_mpi in (b"steady", "steady")
# Both paths stop at the paper's criterion (row mass flux steady to 1e-4) and the implicit one at a
# residual drop of 1e-5 as well: their steady states agree to a few 1e-5 of each field's range
# (measured 3e-6); 1e-4 is the criterion itself.
for k in imp:
    m = np.isfinite(exp[k])
    scale = np.nanmax(np.abs(exp[k]))
    d_exp = np.max(np.abs(imp[k][m] - exp[k][m])) / scale
    d_mpi = np.max(np.abs(imp[k][m] - mpi[k][m])) / scale
    assert d_exp < 1e-4, (k, d_exp)
    assert d_mpi < 1e-4, (k, d_mpi)
    print(f"  {k}: implicit vs explicit {d_exp:.1e}, 1 vs 2 ranks {d_mpi:.1e} (of the range)")
sm = json.load(open(f"{out}/mpi2/summary.json"))
assert sm["ranks"] == 2 and sm["openmp_threads"] == 1, sm
# implicit vs explicit on the paper case: measured 1e-4 (T) and below; each state is steady to the
# 1e-4 mass-flux criterion, so 1e-3 rms allows an order of magnitude for how the two stop
ie = json.load(open(f"{out}/paper-ie.json"))["fields"]
for k in ("volume_fraction", "ux", "uy", "T"):
    assert ie[k]["rms_relative"] < 1e-3, (k, ie[k])
    print(f"  paper case {k}: implicit vs explicit rms {ie[k]['rms_relative']:.1e}")
# with the plates: both steady; where the volume fraction is above 1e-3 (the near-vacuum wake,
# which the mass-flux criterion does not see, is left out: the explicit run stops there while its
# T still drifts, the implicit one after a residual drop of 1e-5) the fields agree to 1e-3 rms
# (measured 7e-4 for T, 4e-4 for the volume fraction); T_zz is the fifth unknown
pi_, pe_ = (h5py.File(f"{out}/plates-{how}/fields.h5", "r") for how in ("implicit", "explicit"))
assert pi_.attrs["state"] in (b"steady", "steady") and pe_.attrs["state"] in (b"steady", "steady")
dense = pe_["volume_fraction"][:] > 1e-3
assert dense.sum() > 1000, dense.sum()
for k in ("volume_fraction", "ux", "uy", "T", "T_zz"):
    a_, b_ = pi_[k][:][dense], pe_[k][:][dense]
    rms = np.sqrt(np.mean((a_ - b_) ** 2)) / np.sqrt(np.mean(b_ ** 2))
    assert rms < 1e-3, (k, rms)
    print(f"  paper case with plates {k}: implicit vs explicit rms {rms:.1e}")
assert np.nanmax(pi_["T_zz"][:][dense]) > 0, "T_zz not carried"
for how in ("implicit", "explicit"):
    ps = json.load(open(f"{out}/plates-{how}/summary.json"))
    assert ps["plates"]["enabled"] and ps["plates"]["energy_rate_W"] < 0, ps["plates"]
pe = json.load(open(f"{out}/paper-exp/summary.json"))
assert sum(pe["positivity_fallbacks_by_region"].values()) == pe["positivity_fallbacks"], pe
dv = json.load(open(f"{out}/diverge/summary.json"))
assert dv["state"] == "diverged" and "in cell (" in dv["error"], dv
fd = h5py.File(f"{out}/diverge/fields.h5", "r")
assert fd.attrs["state"] in (b"diverged", "diverged")
assert np.isfinite(fd["T"][:][fd["count"][:] > 0]).all(), "the kept state is not the last finite one"
ra = json.load(open(f"{out}/runaway/summary.json"))
assert ra["state"] == "diverged" and "ran away" in ra["error"], ra
fr = h5py.File(f"{out}/runaway/fields.h5", "r")
assert fr.attrs["state"] in (b"diverged", "diverged")
# the energy audit of a sound run: no cell above the supply by more than conduction can move
# (measured 1.07 at the outlet, where gravity has done its work); a wall that only removes energy
for d in ("paper-imp", "paper-exp", "run"):
    a = json.load(open(f"{out}/{d}/summary.json"))["energy_audit"]
    assert 0.5 < a["max_ratio"] < 1.5 and not a["created_energy"], (d, a)
print(f"continuum oblique shock OK: {s['angle_left_deg']:.2f}/{s['angle_right_deg']:.2f} vs {theory:.2f} deg")
PY
