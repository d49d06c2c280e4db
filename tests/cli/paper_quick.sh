#!/usr/bin/env bash
# `granshock paper --quick` end to end: the report, its JSON and HTML exist; every
# claim has a value and a verdict; the rows that agree today (tests/data/paper_quick_agreeing.json)
# keep agreeing, and none is unmeasured; the shock and fan rows hold; the no-wall-friction free-stream
# acceleration is within 2 % of the paper's 9.8 m/s^2 (the MD reproduces free fall to 0.6 %
# at this averaging: bench/ and docs/paper.md). The fair-comparison rows are measured
# (numbers, not null), the grid-change row on two grids. A second run with --resume reuses every stage.
set -euo pipefail
GS=$1; OUT=$2
export GRANSHOCK_SRC; GRANSHOCK_SRC=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$OUT"
"$GS" paper --quick --quiet --out "$OUT" > "$OUT.log"
grep -q "granshock paper:" "$OUT.log"
for f in report.md report.html report.json paper.json figures/fig2_ux.png figures/fig4_profiles.png figures/fig_methods_cut.png figures/fig_free_fall.png; do
  test -s "$OUT/$f" || { echo "FAIL: $OUT/$f missing"; exit 1; }
done
grep -q "data:image/png;base64," "$OUT/report.html"
# the reports with figures (the --no-figures resume below rewrites them without)
cp "$OUT/report.md" "$OUT.first.md"; cp "$OUT/report.html" "$OUT.first.html"
"$GS" paper --quick --quiet --resume --no-figures --out "$OUT" > "$OUT.resume.log"
test "$(grep -c 'reusing finished' "$OUT.resume.log")" -eq 13  # 5 MD runs, 1 DSMC run, 7 continuum runs
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
rows = json.load(open(f"{sys.argv[1]}/report.json"))
ids = [r["id"] for r in rows]
want = ["mach_inlet", "mach_tip", "sound_speed", "accel_wall_friction", "accel_no_wall_friction",
        "wall_heat_flux_coefficient", "shock_forms",
        "expansion_fan", "md_vs_continuum_bulk", "md_vs_continuum_tip",
        "accel_wall_friction_continuum", "md_friction_vs_continuum_drag_bulk", "md_vs_continuum_kinetic_wall_bulk", "md_vs_continuum_kinetic_wall_tip", "md_vs_dsmc_bulk", "dsmc_vs_continuum_bulk",
        "md_vs_ten_moment_bulk", "md_vs_ten_moment_tip", "dsmc_vs_ten_moment_bulk", "free_stream_path",
        "wall_friction_effect", "e090_max_ux_drop",
        "elastic_shock", "md_vs_continuum_matched_bulk", "md_vs_continuum_effective_restitution",
        "md_vs_continuum_speed_normalised", "continuum_grid_change", "knudsen_tip"]
assert ids == want, ids
by = {r["id"]: r for r in rows}
for r in rows:
    for k in ("quantity", "paper", "granshock", "difference", "tolerance", "verdict"):
        assert r.get(k) not in (None, ""), (r["id"], k)
    assert r["verdict"] in ("agrees", "disagrees", "not_measured"), r
    assert r["verdict"] != "not_measured", r
    assert r["granshock_value"] is not None, r
    assert r.get("paper_source"), (r["id"], "no paper_source")
# the rows taken from the paper quote it (the sentence is in its text), the others say why they are
# granshock's own
quoted = {"mach_inlet", "mach_tip", "sound_speed", "accel_wall_friction", "accel_no_wall_friction",
          "wall_heat_flux_coefficient", "shock_forms", "expansion_fan", "md_vs_continuum_bulk",
          "md_vs_continuum_tip", "wall_friction_effect", "e090_max_ux_drop", "elastic_shock",
          "continuum_grid_change"}
for r in rows:
    assert r["paper_source"].startswith("the paper: \"") == (r["id"] in quoted), (r["id"], r["paper_source"])
# the rows that agree today keep agreeing (tests/data/paper_quick_agreeing.json: this quick run is
# deterministic, so a row that flips was moved by a change), and every row is measured
import os
keep = json.load(open(os.path.join(os.environ["GRANSHOCK_SRC"], "tests/data/paper_quick_agreeing.json")))["agreeing"]
flipped = [(k, by[k]["verdict"], by[k]["granshock"]) for k in keep if by[k]["verdict"] != "agrees"]
assert not flipped, f"rows that agreed no longer do: {flipped}"
assert not [r["id"] for r in rows if r["verdict"] == "not_measured"], [r["id"] for r in rows if r["verdict"] == "not_measured"]
assert by["shock_forms"]["verdict"] == "agrees", by["shock_forms"]
assert by["expansion_fan"]["verdict"] == "agrees", by["expansion_fan"]
assert by["elastic_shock"]["verdict"] == "agrees", by["elastic_shock"]
for k in ("md_vs_ten_moment_bulk", "md_vs_ten_moment_tip", "dsmc_vs_ten_moment_bulk", "free_stream_path",
          "md_vs_dsmc_bulk", "dsmc_vs_continuum_bulk", "accel_wall_friction_continuum", "md_friction_vs_continuum_drag_bulk", "md_vs_continuum_kinetic_wall_bulk", "md_vs_continuum_kinetic_wall_tip", "md_vs_continuum_matched_bulk", "md_vs_continuum_speed_normalised", "continuum_grid_change", "knudsen_tip"):
    assert isinstance(by[k]["granshock_value"], (int, float)), by[k]
assert "4 -> 2 sigma" in by["continuum_grid_change"]["granshock"], by["continuum_grid_change"]
# the wedge's C_w is measured from the frictionless-plate MD and the continuum stages use it
cw = by["wall_heat_flux_coefficient"]["granshock_value"]
assert isinstance(cw, (int, float)), by["wall_heat_flux_coefficient"]
s = json.load(open(f"{sys.argv[1]}/md_no_wall_friction/summary.json"))
assert s["wall_heat_flux_coefficient"] == cw, (s["wall_heat_flux_coefficient"], cw)
eff = open(f"{sys.argv[1]}/continuum/config.effective.toml").read()
import re
m = re.search(r"heat_flux_coefficient\s*=\s*(\S+)", eff)
assert m and abs(float(m.group(1)) - cw) <= 1e-12 * max(1, abs(cw)), (m and m.group(1), cw)
# one meaning per column: the difference is granshock minus the paper's value in the paper's
# unit (checked on the numeric rows against their values), "—" for bounds and yes/no claims
for r in rows:
    pv, gv = r["paper_value"], r["granshock_value"]
    if r["paper"].startswith(("within", "at most", "yes", "—", "converged", "≪")):
        assert r["difference"] == "—", r
    elif r["paper"].startswith("none; reference measured here"):
        # beyond the paper, against this run's own reference (the MD with plate friction): the
        # paper column says the paper has no number, paper_value is null (it held the MD's 8.60)
        rv = r["reference_value"]
        assert pv is None and isinstance(rv, (int, float)), r
        d = float(r["difference"].split()[0].replace("+", ""))
        assert abs(d - (gv - rv)) <= 0.006 * max(1, abs(rv)), (r["id"], d, gv - rv)
    elif r["id"] != "e090_max_ux_drop":
        d = float(r["difference"].split()[0].replace("+", ""))
        assert abs(d - (gv - pv)) <= 0.006 * max(1, abs(pv)), (r["id"], d, gv - pv)
e = by["e090_max_ux_drop"]
assert e["paper"] == "-27 %" and e["difference"].endswith("percentage points"), e
assert abs(float(e["difference"].split()[0]) - 100 * (e["granshock_value"] + 0.27)) < 0.06, e
# the report: six columns, and the figures in the paper's order, each with a caption
md = open(f"{sys.argv[1]}.first.md").read()
assert "| quantity | paper | granshock | difference | tolerance | verdict |" in md
order = [md.find(f"figures/{f}") for f in ("fig1_snapshot.png", "fig2_ux.png", "fig3_fan.png", "fig4_profiles.png")]
assert all(o > 0 for o in order) and order == sorted(order), order
assert "Fig. 4: u_x, volume fraction and T along the cut" in md
assert by["accel_wall_friction_continuum"]["paper"].startswith("none; reference measured here: ")
html = open(f"{sys.argv[1]}.first.html").read()
assert "<figcaption>Fig. 2: the horizontal velocity" in html and 'alt="Fig. 1 (the paper' in html
g = by["accel_no_wall_friction"]["granshock_value"]
assert abs(g / 9.8 - 1) < 0.02, g
print(f"paper --quick OK: {sum(r['verdict'] == 'agrees' for r in rows)} of {len(rows)} agree; g_eff {g:.3f} m/s^2")
PY
