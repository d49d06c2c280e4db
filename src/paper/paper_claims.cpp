// SPDX-License-Identifier: MIT
/// @file The claims of `granshock paper` (paper_claims.hpp): each row measured from the stage
/// runs by its own function, in the report's order, against its entry in the paper's table
/// (paper_table.cpp: the quantity, the value or bound quoted from Rericha et al., PRL 88, 014302
/// (2002), the tolerance, the sentence). Each row states its tolerance beside its verdict.
#include "paper/paper_claims.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fields/analysis.hpp"
#include "analysis/wedge_analysis.hpp"
#include "paper/paper_table.hpp"

namespace granshock::wedge {

namespace {

using json = nlohmann::ordered_json;

// A verdict and the tolerance it was judged by (report column "tolerance").
struct Verdict {
  std::string verdict, tolerance;
};
// a qualitative claim: agrees when the criteria under "how measured" hold
Verdict qualitative(bool ok, bool measured = true) {
  return {measured ? (ok ? "agrees" : "disagrees") : "not_measured",
          "qualitative (the criteria under how measured)"};
}

// One row: its entry in the paper's table (paper_table.cpp: id, quantity, the paper's column and
// value, the sentence it tests) and what granshock measured. `diff`: granshock minus the paper's
// value in the paper's unit, "—" where the paper gives a bound or no number (the granshock column
// then holds the measured value, the tolerance the bound).
Claim row(const ClaimSpec& p, std::string ours, std::string diff, Verdict v, std::string definition,
          nlohmann::json gv = nullptr) {
  Claim c;
  c.id = p.id;
  c.quantity = p.quantity;
  c.paper = p.paper;
  c.granshock = std::move(ours);
  c.difference = std::move(diff);
  c.verdict = std::move(v.verdict);
  c.tolerance = std::move(v.tolerance);
  c.definition = std::move(definition);
  c.source = p.source;
  using K = ClaimSpec::Kind;
  if (p.kind == K::yes_no)
    c.paper_value = true;
  else if (p.kind == K::number || p.kind == K::stated)
    c.paper_value = p.value;
  c.granshock_value = std::move(gv);
  return c;
}

// the signed difference ours - paper in the paper's unit, formatted as the values are
std::string signed_difference(double ours, double paper, const char* fmt_s, const char* unit) {
  if (!std::isfinite(ours)) return "—";
  const std::string d = fmt::format(fmt::runtime(fmt_s), ours - paper);
  return (d[0] == '-' ? d : "+" + d) + unit;
}

// a row against a number: agrees within p.tolerance of it (a fraction); the number is the
// paper's (p.value) or, for a row whose reference this reproduction measures, `reference`
Claim numeric_row(const ClaimSpec& p, double ours, const char* unit, const char* fmt_s,
                  std::string definition, double reference = std::nan("")) {
  const bool measured_ref = p.kind == ClaimSpec::Kind::measured;
  const double paper = measured_ref ? reference : p.value;
  const std::string o =
      std::isfinite(ours) ? fmt::format(fmt::runtime(fmt_s), ours) + unit : "not measured";
  Claim c =
      row(p, o, signed_difference(ours, paper, fmt_s, unit),
          {verdict_within(ours, paper, p.tolerance),
           fmt::format("±{:.0f} % of the {} value", 100 * p.tolerance,
                       measured_ref ? "reference's" : "paper's")},
          std::move(definition), std::isfinite(ours) ? nlohmann::json(ours) : nlohmann::json());
  if (measured_ref) {  // the paper has no number here: the reference is this run's own
    c.paper = "none; reference measured here: " +
              (std::isfinite(paper) ? fmt::format(fmt::runtime(fmt_s), paper) + unit
                                    : std::string("not measured"));
    c.paper_value = nullptr;
    c.reference_value = std::isfinite(paper) ? nlohmann::json(paper) : nlohmann::json();
    return c;
  }
  c.paper = fmt::format(fmt::runtime(fmt_s), paper) + unit;
  c.paper_value = paper;
  return c;
}

struct Cmp {
  std::map<std::string, double> rms, max, floor, speed;
  std::map<std::string, std::vector<double>>
      shares;  ///< per flow part (tip, shock band, post-shock, free stream, other)
  double worst_rms = 0, worst_max = 0, mean_rms = 0;
  std::string worst_rms_field, worst_max_field;
};
const std::vector<std::string> kCompared{"volume_fraction", "ux", "uy", "T"};

Cmp compare_runs(const fields::FieldSet& md, const fields::FieldSet& other,
                 const fields::Region& region, const std::vector<FlowPart>& parts = {}) {
  const auto c = fields::compare(md, other, region);
  std::vector<fields::Region> regions;
  for (const auto& p : parts) regions.push_back(p.region);
  Cmp r;
  for (const auto& f : c.fields) {
    if (std::find(kCompared.begin(), kCompared.end(), f.name) == kCompared.end()) continue;
    r.rms[f.name] = f.rms_relative;
    r.max[f.name] = f.max_relative;
    r.speed[f.name] = f.speed_normalised;
    if (!parts.empty()) r.shares[f.name] = fields::squared_difference_shares(f, c.grid, regions);
    // the noise floor on the compared cells (coarse-grained with the comparison when the grids
    // differ; the continuum carries no errors, so against it this is the MD's floor)
    r.floor[f.name] = f.noise_floor;
    r.mean_rms += f.rms_relative / kCompared.size();
    if (f.rms_relative >= r.worst_rms) r.worst_rms = f.rms_relative, r.worst_rms_field = f.name;
    if (!std::isfinite(f.rms_relative))
      r.worst_rms = f.rms_relative, r.worst_rms_field = f.name;  // nothing compared
    if (f.max_relative >= r.worst_max) r.worst_max = f.max_relative, r.worst_max_field = f.name;
  }
  return r;
}

std::string floor_text(const Cmp& c) {
  std::string floor;
  for (const auto& n : kCompared)
    if (c.floor.count(n))
      floor += fmt::format("{}{} {:.1f} %", floor.empty() ? "" : ", ", n, 100 * c.floor.at(n));
  return floor;
}

std::string cmp_detail(const Cmp& c, bool use_max) {
  std::string s;
  for (const auto& n : kCompared)
    if (c.rms.count(n))
      s += fmt::format("{}{} {:.1f} %", s.empty() ? "" : ", ", n,
                       100 * (use_max ? c.max.at(n) : c.rms.at(n)));
  return s;
}

// the continuum stage's energy audit (docs/theory.md 5.5), as a sentence for a comparison's note
std::string energy_text(const json& summary) {
  if (summary.value("state", std::string()) == "diverged")
    return fmt::format(" This continuum stage diverged ({}); compared is its last finite state.",
                       summary.value("error", std::string("no error recorded")));
  if (!summary.contains("energy_audit")) return "";
  const json& a = summary["energy_audit"];
  const double r = num(a, "max_ratio");
  return a.value("created_energy", false)
             ? fmt::format(
                   " The continuum created energy: a cell holds {:.1f} x the inflow's total "
                   "enthalpy plus "
                   "gravity's work per unit mass (walls, cooling and plates only remove energy; "
                   "docs/theory.md "
                   "5.5), so this comparison is with a solution of an unphysical wall law.",
                   r)
             : fmt::format(
                   " Energy audit: the largest energy per mass is {:.2f} x what the inflow and "
                   "gravity supply.",
                   r);
}

// a bound claim ("within 1 %"): agrees when the measured relative difference `v` is at most the
// bound p.tolerance; "not_measured" when it is not a number
Claim bound_row(const ClaimSpec& p, double v, std::string ours, std::string definition) {
  return row(p, std::move(ours), "—",
             {std::isfinite(v) ? (v <= p.tolerance ? "agrees" : "disagrees") : "not_measured",
              fmt::format("≤ {:g} % (the paper's bound)", 100 * p.tolerance)},
             std::move(definition), v);
}

std::string shares_text(const Cmp& c, const std::vector<FlowPart>& parts,
                        const std::string& field) {
  if (!c.shares.count(field)) return "";
  const auto& sh = c.shares.at(field);
  std::string t;
  for (std::size_t k = 0; k < parts.size(); ++k)
    t += fmt::format("{}{} {:.0f} %", t.empty() ? "" : ", ", parts[k].name, 100 * sh[k]);
  return t + fmt::format(", other {:.0f} %", 100 * sh.back());
}

// mean of a field over the bins of a region with samples (NaN if none)
double region_mean(const fields::FieldSet& f, const std::string& name,
                   const fields::Region& region) {
  const fields::Field* a = f.find(name);
  if (!a) return std::nan("");
  double s = 0, c = 0;
  for (int j = 0; j < f.grid.ny; ++j)
    for (int i = 0; i < f.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * f.grid.nx + i;
      if (!region(f.grid.xc(i), f.grid.yc(j)) || !std::isfinite(a->value[k]) || !(f.count[k] > 0))
        continue;
      s += a->value[k];
      ++c;
    }
  return c > 0 ? s / c : std::nan("");
}

// what every row reads: the stage runs, their shock analyses, and the comparisons several rows
// share (the MD without wall friction against the continuum, over the bulk window and the tip)
struct Ctx {
  std::map<std::string, fields::FieldSet>& F;
  std::map<std::string, json>& summary;
  std::map<std::string, json>& shock;
  const std::unique_ptr<md::Prism2D>& w;
  double cell = 2.0, coarse_cell = 4.0;
  // The comparisons use the paper's Fig. 2 window (130 x 104 sigma: x in [-65, 65], y in
  // [-94, 10]) intersected with the bulk (or tip) region: the wake below the base is near vacuum,
  // where neither the MD fields (few samples) nor a continuum description mean much.
  fields::Region bulk, tip;
  std::vector<FlowPart> parts_nf;
  Cmp cb, ct;
  // the parts of the flow (tip, shock band, post-shock layer, free stream) around an MD run's
  // fronts
  std::vector<FlowPart> parts_of(const char* md) {
    return flow_parts(*w, num(shock[md], "angle_left_deg"), num(shock[md], "angle_right_deg"));
  }
};

// Mach at entry: the MD state at the inlet plane itself (4 rows fitted to the plane, as the
// continuum's inlet), beside the injected state and the band 2-8 sigma below
void mach_inlet_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  const json& sw = ctx.summary["md_wall_friction"];
  const double inlet_h = num(sw["inflow"], "plane_sigma");
  double mach_plane = std::nan("");
  if (const fields::Field* fm = F["md_wall_friction"].find("mach"); fm && std::isfinite(inlet_h)) {
    const auto pv = fields::values_at_plane(F["md_wall_friction"], *fm, inlet_h, 4);
    double sm = 0, c = 0;
    for (int i = 0; i < F["md_wall_friction"].grid.nx; ++i)
      if (std::abs(F["md_wall_friction"].grid.xc(i)) <= 56 && std::isfinite(pv.value[i]))
        sm += pv.value[i], ++c;
    mach_plane = c > 0 ? sm / c : std::nan("");
  }
  {
    Claim r = numeric_row(claim_spec("mach_inlet"), mach_plane, "", "{:.1f}",
                          "MD with wall friction: mean Mach number (dense Jenkins-Richman sound "
                          "speed, 3-D T) at the inlet "
                          "plane, |x| <= 56 sigma (the 4 bin rows below the plane fitted by a line "
                          "and evaluated at it).");
    r.granshock += fmt::format(" (injected {:.1f}; 2-8 sigma below the inlet {:.1f})",
                               num(sw["inflow"], "mach"), num(sw, "mach_inlet"));
    claims.push_back(r);
  }
}

// Mach at the tip, with the paper's free stream: "flow that is unaware of the obstacle and
// consequently has no horizontal velocity": bins 3 sigma about the tip height, upstream of the
// fitted fronts, whose u_x is within 2 standard errors of 0 and whose u_y is within 2 standard
// errors of the mean u_y of the outer columns 45 <= |x| <= 56 at that height (grains reflected
// from the tip, the precursor, slow the stream near the axis)
struct FreeStream {
  double mach = std::nan("");
  int bins = 0;
};
FreeStream paper_free_stream(const fields::FieldSet& f, const json& sh, const md::Prism2D* w) {
  FreeStream r;
  const fields::Field *m = f.find("mach"), *ux = f.find("ux"), *uy = f.find("uy");
  if (!m || !ux || !uy) return r;
  const double tipx = w->vertices[0].x, tipy = w->vertices[0].y;
  const auto parts = flow_parts(*w, num(sh, "angle_left_deg"), num(sh, "angle_right_deg"));
  double sm = 0;
  for (int j = 0; j < f.grid.ny; ++j) {
    const double y = f.grid.yc(j);
    if (std::abs(y - tipy) > 3) continue;
    double far = 0, nfar = 0;
    for (int i = 0; i < f.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * f.grid.nx + i;
      const double ax = std::abs(f.grid.xc(i) - tipx);
      if (ax >= 45 && ax <= 56 && std::isfinite(uy->value[k])) far += uy->value[k], ++nfar;
    }
    if (nfar == 0) continue;
    far /= nfar;
    for (int i = 0; i < f.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * f.grid.nx + i;
      const double x = f.grid.xc(i);
      if (std::abs(x - tipx) > 56 || !std::isfinite(m->value[k])) continue;
      bool upstream = true;  // not in the tip disc nor behind or on a front
      for (const auto& p : parts)
        if (p.name == "tip" || p.name == "shock_band" || p.name == "post_shock")
          upstream = upstream && !p.region(x, y);
      if (!upstream || !(std::abs(ux->value[k]) <= 2 * ux->stderr_[k]) ||
          !(std::abs(uy->value[k] - far) <= 2 * uy->stderr_[k]))
        continue;
      sm += m->value[k];
      ++r.bins;
    }
  }
  if (r.bins > 0) r.mach = sm / r.bins;
  return r;
}
// Mach at the tip, in the paper's free stream (paper_free_stream above)
void mach_tip_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& shock = ctx.shock;
  const auto& w = ctx.w;
  const json& sw = ctx.summary["md_wall_friction"];
  const FreeStream fs_tip =
      paper_free_stream(F["md_wall_friction"], shock["md_wall_friction"], w.get());
  Claim r = numeric_row(
      claim_spec("mach_tip"), fs_tip.mach, "", "{:.1f}",
      fmt::format(
          "MD with wall friction, the paper's free stream ('flow that is unaware of the obstacle "
          "and consequently has no horizontal velocity'): bins within 3 sigma of the tip height, "
          "upstream of the fitted fronts and outside 20 sigma of the tip, with |u_x| <= 2 "
          "standard "
          "errors and u_y within 2 standard errors of the outer columns' (45 <= |x| <= 56 sigma: "
          "the precursor of grains reflected from the tip excluded); {} bins. Beside it, the "
          "band "
          "5 < |x| <= 56 sigma of earlier reports. figures/mach_freestream.png: Mach along the "
          "free stream from the inlet to the tip.",
          fs_tip.bins));
  r.granshock +=
      fmt::format(" ({} bins; band 5 < |x| <= 56 sigma: {:.1f})", fs_tip.bins, num(sw, "mach_tip"));
  claims.push_back(r);
}

// the sound speed and the free-stream accelerations with and without plate friction
void free_fall_rows(Ctx& ctx, std::vector<Claim>& claims) {
  const json& sw = ctx.summary["md_wall_friction"];
  const json& snf = ctx.summary["md_no_wall_friction"];
  claims.push_back(
      numeric_row(claim_spec("sound_speed"), num(sw, "sound_speed_inlet_ms"), " m/s", "{:.3f}",
                  "MD with wall friction: Jenkins-Richman sound speed from the measured fields "
                  "near the inlet (the paper: 'determined using our measured fields in the "
                  "continuum theory expression')."));
  claims.push_back(numeric_row(
      claim_spec("accel_wall_friction"), num(sw, "free_stream_acceleration_ms2"), " m/s²", "{:.2f}",
      "MD with wall friction (mu = 0.15 on the plates): slope of the free-stream mean "
      "vertical speed against time of flight."));
  claims.push_back(numeric_row(claim_spec("accel_no_wall_friction"),
                               num(snf, "free_stream_acceleration_ms2"), " m/s²", "{:.2f}",
                               "MD without wall friction, as above."));
}

// the wedge's heat-flux coefficient, measured from the frictionless-plate MD the continuum
// takes its inlet from
void wall_heat_flux_row(Ctx& ctx, std::vector<Claim>& claims) {
  const json& snf = ctx.summary["md_no_wall_friction"];
  const json wall = snf.value("wall", json::object());
  const double cw = num(snf, "wall_heat_flux_coefficient"),
               se = num(snf, "wall_heat_flux_coefficient_stderr");
  const double cw_tr = num(wall, "C_w_translational");
  // the meter's zero: the elastic smooth wedge takes no energy, so its C_w must vanish
  const json& sel = ctx.summary["md_elastic"];
  const double cw_el = num(sel, "wall_heat_flux_coefficient"),
               se_el = num(sel, "wall_heat_flux_coefficient_stderr");
  const json tip = wall.value("vertices", json::object()).value("tip", json::object());
  const double tip_share = num(tip, "translational_loss_share");
  const ClaimSpec& p = claim_spec("wall_heat_flux_coefficient");  // tolerance in standard errors
  const bool agrees = std::isfinite(cw) && std::abs(cw - p.value) <= p.tolerance * se;
  claims.push_back(row(
      p,
      std::isfinite(cw)
          ? fmt::format("{:.3f} ± {:.3f} (the whole translational loss: {:.2f}; the tip vertex, "
                        "booked apart: {:.1f} % of it; elastic smooth wedge: {:.1e} ± {:.1e})",
                        cw, se, cw_tr, 100 * tip_share, cw_el, se_el)
          : "not measured",
      signed_difference(cw, p.value, "{:.3f}", ""),
      Verdict{std::isfinite(cw) ? (agrees ? "agrees" : "disagrees") : "not_measured",
              std::isfinite(se)
                  ? fmt::format("{:g} standard errors (±{:.3f})", p.tolerance, p.tolerance * se)
                  : fmt::format("{:g} standard errors", p.tolerance)},
      "MD without wall friction (the wedge keeps the grains' e, mu, beta0): heat flux into the "
      "inclined faces per "
      "unit area (the translational energy the wedge takes, less the work of its friction on the "
      "slipping gas: "
      "what the continuum's C_w n T^{3/2} stands for, since its slip law books that work) over n "
      "T^{3/2} of the gas "
      "within 1 sigma of contact, time-averaged; ± one block standard error; negative: the wall "
      "heats the gas. Contacts on the wedge's vertices (the tip, the base corners) are the "
      "vertices' own, not face friction; the elastic smooth wedge (md_elastic) is the meter's "
      "zero. The continuum stages use this value (docs/theory.md 5.3). Agrees within 3 standard "
      "errors.",
      std::isfinite(cw) ? json(cw) : json()));
}

// a shock forms at the tip: denser, hotter, slower behind
void shock_forms_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& shock = ctx.shock;
  const json& sw = ctx.summary["md_wall_friction"];
  const json& s = shock["md_wall_friction"];
  const double dr = num(s, "density_ratio"), tr = num(s, "temperature_ratio"),
               sr = num(s, "speed_ratio");
  const double al = num(s, "angle_left_deg"), ar = num(s, "angle_right_deg");
  const double sup = num(sw, "mach_inlet");
  const bool ok = std::isfinite(al) && std::isfinite(ar) && dr > 1 && tr > 1 && sr < 1 && sup > 1;
  claims.push_back(
      row(claim_spec("shock_forms"),
          fmt::format("{}: M = {:.1f} upstream; shock at {:.1f}° / {:.1f}° to the flow, "
                      "density ×{:.2f}, T ×{:.2f}, speed ×{:.2f}",
                      ok ? "yes" : "no", num(s, "mach_upstream"), al, ar, dr, tr, sr),
          "—", qualitative(ok),
          "MD with wall friction: front located on each row 20-70 sigma below the tip (steepest "
          "rise of u_x), "
          "straight-line fit; ratios of bins 3-7 behind over 3-7 ahead of the front.",
          ok));
}

// an expansion fan at the base
void expansion_fan_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& shock = ctx.shock;
  const json& s = shock["md_wall_friction"];
  const bool ok = s["fan_found"].is_boolean() && s["fan_found"].get<bool>();
  const json& fl = s["fans"]["left"];
  const json& fr = s["fans"]["right"];
  claims.push_back(
      row(claim_spec("expansion_fan"),
          fmt::format("{}: density ×{:.2f} / ×{:.2f} ({:.0f} / {:.0f} standard errors), Mach "
                      "×{:.2f} / ×{:.2f} "
                      "({:.0f} / {:.0f} standard errors) (left / right corner), "
                      "angular extent {:.0f}° / {:.0f}°",
                      ok ? "yes" : "no", num(fl, "density_ratio"), num(fr, "density_ratio"),
                      num(fl, "density_change_sigmas"), num(fr, "density_change_sigmas"),
                      num(fl, "mach_ratio"), num(fr, "mach_ratio"), num(fl, "mach_change_sigmas"),
                      num(fr, "mach_change_sigmas"), num(fl, "angular_extent_deg"),
                      num(fr, "angular_extent_deg")),
          "—", qualitative(ok),
          "MD with wall friction: below each base corner (10-25 sigma down) against the face "
          "layer above it; "
          "a fan is found where the density falls and the Mach number rises, each by at least 10 "
          "% and by "
          "more than 3 standard errors of the box means.",
          ok));
}

// the paper's central claim: MD vs continuum without wall friction, bulk and tip
void md_vs_continuum_rows(Ctx& ctx, std::vector<Claim>& claims) {
  auto& summary = ctx.summary;
  const auto& parts_nf = ctx.parts_nf;
  const Cmp& cb = ctx.cb;
  const Cmp& ct = ctx.ct;
  const std::string floor = floor_text(cb);
  claims.push_back(bound_row(
      claim_spec("md_vs_continuum_bulk"), cb.worst_rms,
      fmt::format("{:.1f} % (largest rms, {}; all: {})", 100 * cb.worst_rms, cb.worst_rms_field,
                  cmp_detail(cb, false)),
      "rms relative difference |B-A|_2/|A|_2 of volume fraction, u_x, u_y and T over bins more "
      "than "
      "5 sigma from the wedge and 10 sigma from the tip, inside the paper's Fig. 2 window (|x| "
      "<= 65, "
      "-94 <= y <= 10 sigma) (A: MD, B: continuum); the largest of the four is "
      "compared with 1 %. MD statistical noise floor (rms block error / rms value): " +
          floor + ". Where the squared T difference lives: " + shares_text(cb, parts_nf, "T") +
          "." + energy_text(summary["continuum"])));
  claims.push_back(bound_row(claim_spec("md_vs_continuum_tip"), ct.worst_max,
                             fmt::format("{:.1f} % (largest max, {}; all: {})", 100 * ct.worst_max,
                                         ct.worst_max_field, cmp_detail(ct, true)),
                             "maximum relative difference max|B-A|/max|A| of the same four fields "
                             "within 5 sigma of the tip."));
}

// the plate model against the MD with wall friction (docs/theory.md 3.5)
void plate_model_rows(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& summary = ctx.summary;
  const json& sw = ctx.summary["md_wall_friction"];
  const auto& bulk = ctx.bulk;
  const json& sp = summary["continuum_plates"];
  const double a_md = num(sw, "free_stream_acceleration_ms2"),
               a_c = num(sp, "free_stream_acceleration_ms2");
  claims.push_back(numeric_row(
      claim_spec("accel_wall_friction_continuum"), a_c, " m/s²", "{:.2f}",
      "The paper has no such model; the reference (in the paper column, marked so) is the MD "
      "with wall friction (mu = 0.15 on the plates) measured in this run; the continuum (2 sigma, "
      "implicit) has the depth-averaged plates of "
      "docs/theory.md 3.5 with the same coefficients and the slab's pair collisions of 3.6, and "
      "takes its inlet and g from that MD; both accelerations "
      "are the same fit of the free stream's mean vertical speed. Nothing is fitted to the "
      "wedge.",
      a_md));
  const Cmp pb = compare_runs(F["md_wall_friction"], F["continuum_plates"], bulk);
  claims.push_back(bound_row(
      claim_spec("md_friction_vs_continuum_drag_bulk"), pb.worst_rms,
      fmt::format("{:.1f} % (largest rms, {}; all: {})", 100 * pb.worst_rms, pb.worst_rms_field,
                  cmp_detail(pb, false)),
      "as md_vs_continuum_bulk, for the paper's experiment stand-in (the MD with plate friction) "
      "against the continuum with the plate model (2 sigma cells, slip reading A, C_w measured "
      "from that MD); closes the chain experiment ~ MD with friction ~ continuum with drag." +
          energy_text(summary["continuum_plates"])));
}

// the same comparisons with the kinetic-theory wedge wall (docs/theory.md 5.4)
void kinetic_wall_rows(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& summary = ctx.summary;
  const auto& bulk = ctx.bulk;
  const auto& tip = ctx.tip;
  const auto& parts_nf = ctx.parts_nf;
  const Cmp& cb = ctx.cb;
  const Cmp& ct = ctx.ct;
  const Cmp kb = compare_runs(F["md_no_wall_friction"], F["continuum_kinetic"], bulk, parts_nf);
  const Cmp kt = compare_runs(F["md_no_wall_friction"], F["continuum_kinetic"], tip);
  claims.push_back(bound_row(
      claim_spec("md_vs_continuum_kinetic_wall_bulk"), kb.worst_rms,
      fmt::format("{:.1f} % (largest rms, {}; all: {}); reading A: {:.1f} %", 100 * kb.worst_rms,
                  kb.worst_rms_field, cmp_detail(kb, false), 100 * cb.worst_rms),
      "as md_vs_continuum_bulk, the continuum with wedge.slip = kinetic: the wedge's stress and "
      "heat "
      "flux from one kinetic-theory derivation with the MD wedge's e = 0.97, mu = 0.15, beta0 = "
      "0.35 "
      "(docs/theory.md 5.4; the paper: 'better boundary conditions should be developed at the "
      "wedge tip')." +
          energy_text(summary["continuum_kinetic"])));
  claims.push_back(bound_row(
      claim_spec("md_vs_continuum_kinetic_wall_tip"), kt.worst_max,
      fmt::format("{:.1f} % (largest max, {}; all: {}); reading A: {:.1f} %", 100 * kt.worst_max,
                  kt.worst_max_field, cmp_detail(kt, true), 100 * ct.worst_max),
      "as md_vs_continuum_tip, the continuum with the kinetic-theory wedge wall."));
}

// the three-way comparison: molecular chaos (MD vs DSMC), the closure (DSMC vs continuum)
void three_way_rows(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& summary = ctx.summary;
  const auto& bulk = ctx.bulk;
  const auto& parts_nf = ctx.parts_nf;
  const Cmp& cb = ctx.cb;
  const Cmp md_ds =
      compare_runs(F["md_no_wall_friction"], F["dsmc_no_wall_friction"], bulk, parts_nf);
  const ClaimSpec& p = claim_spec("md_vs_dsmc_bulk");  // tolerance: a multiple of the floor
  bool within = true;
  std::string detail;
  double worst_ratio = 0;
  for (const auto& n : kCompared) {
    if (!md_ds.rms.count(n)) continue;
    const double ratio = md_ds.rms.at(n) / md_ds.floor.at(n);
    within = within && ratio <= p.tolerance;
    worst_ratio = std::max(worst_ratio, ratio);
    detail += fmt::format("{}{} {:.1f} % ({:.2f} x the floor)", detail.empty() ? "" : ", ", n,
                          100 * md_ds.rms.at(n), ratio);
  }
  const bool measured = std::isfinite(md_ds.worst_rms);
  claims.push_back(
      row(p, measured ? detail : "not measured", "—",
          Verdict{measured ? (within ? "agrees" : "disagrees") : "not_measured",
                  fmt::format("≤ {:g} × the MD noise floor, each field", p.tolerance)},
          "rms relative difference over the md_vs_continuum_bulk window between the MD without "
          "wall friction "
          "and the DSMC of the inelastic Enskog-Boltzmann equation on the same config "
          "(docs/theory.md 11: the "
          "same grains, plates, wedge and inflow; molecular chaos assumed, no Navier-Stokes "
          "closure; the "
          "collisional transfer by the position shift unless dsmc.position_shift = false), each "
          "field against twice the MD's noise floor on the compared bins. Where the squared T "
          "difference "
          "lives: " +
              shares_text(md_ds, parts_nf, "T") + ".",
          measured ? json(worst_ratio) : json()));
  const Cmp ds_c = compare_runs(F["dsmc_no_wall_friction"], F["continuum"], bulk, parts_nf);
  const Cmp ds_k = compare_runs(F["dsmc_no_wall_friction"], F["continuum_kinetic"], bulk);
  claims.push_back(bound_row(
      claim_spec("dsmc_vs_continuum_bulk"), ds_c.worst_rms,
      fmt::format("{:.1f} % (largest rms, {}; all: {}); MD vs continuum: {:.1f} %; DSMC vs the "
                  "kinetic-wall continuum: {:.1f} % ({})",
                  100 * ds_c.worst_rms, ds_c.worst_rms_field, cmp_detail(ds_c, false),
                  100 * cb.worst_rms, 100 * ds_k.worst_rms, cmp_detail(ds_k, false)),
      "as md_vs_continuum_bulk with the DSMC in place of the MD: the same kinetic equation's "
      "solution "
      "against its Navier-Stokes closure (the paper's continuum stage), so the difference is the "
      "closure's (and the wall laws'), not molecular chaos. DSMC noise floor: " +
          floor_text(ds_c) + ". Where the squared T difference lives: " +
          shares_text(ds_c, parts_nf, "T") + "." + energy_text(summary["continuum"])));
}

// The free stream from the inlet to the tip height, outer columns (50 <= |x - x_tip| <= 75
// sigma, away from the fronts and the tip's precursor): per component T_xx, T_yy, T_zz, the rms
// relative difference of the continuum's cells from the count-weighted mean of the MD bins whose
// centres fall in each cell, rows from the tip's height to 4 sigma below the inlet.
std::map<std::string, double> free_stream_path(const fields::FieldSet& md,
                                               const fields::FieldSet& c, const md::Prism2D& w) {
  std::map<std::string, double> out;
  const double tipx = w.vertices[0].x, tipy = w.vertices[0].y;
  const double top = md.grid.y0 + md.grid.ny * md.grid.dy - 4.0;
  for (const char* n : {"T_xx", "T_yy", "T_zz"}) {
    const fields::Field *fm = md.find(n), *fc = c.find(n);
    if (!fm || !fc) {
      out[n] = std::nan("");
      continue;
    }
    double num2 = 0, den2 = 0;
    for (int j = 0; j < c.grid.ny; ++j)
      for (int i = 0; i < c.grid.nx; ++i) {
        const double xc = c.grid.xc(i), yc = c.grid.yc(j), ax = std::abs(xc - tipx);
        if (ax < 50 || ax > 75 || yc < tipy || yc > top) continue;
        const double tc = fc->value[static_cast<std::size_t>(j) * c.grid.nx + i];
        double s = 0, wsum = 0;
        // the MD bins whose centres lie in the cell: their index ranges
        auto first = [](double lo, double o, double h) {
          return std::max(0, static_cast<int>(std::ceil((lo - o) / h - 0.5)));
        };
        const int j0 = first(yc - 0.5 * c.grid.dy, md.grid.y0, md.grid.dy),
                  i0 = first(xc - 0.5 * c.grid.dx, md.grid.x0, md.grid.dx);
        for (int jj = j0; jj < md.grid.ny && md.grid.yc(jj) <= yc + 0.5 * c.grid.dy; ++jj) {
          for (int ii = i0; ii < md.grid.nx && md.grid.xc(ii) <= xc + 0.5 * c.grid.dx; ++ii) {
            const std::size_t k = static_cast<std::size_t>(jj) * md.grid.nx + ii;
            if (!std::isfinite(fm->value[k]) || !(md.count[k] > 0)) continue;
            s += fm->value[k] * md.count[k], wsum += md.count[k];
          }
        }
        if (!(wsum > 0) || !std::isfinite(tc)) continue;
        const double tm = s / wsum;
        num2 += (tc - tm) * (tc - tm), den2 += tm * tm;
      }
    out[n] = den2 > 0 ? std::sqrt(num2 / den2) : std::nan("");
  }
  return out;
}

// each field's rms over its noise floor, the largest ratio, and the text of them
struct FloorRatios {
  std::string detail;
  double worst = 0;
  bool within = true, measured = false;
};
FloorRatios floor_ratios(const Cmp& c, double tolerance) {
  FloorRatios r;
  for (const auto& n : kCompared) {
    if (!c.rms.count(n)) continue;
    const double ratio = c.rms.at(n) / c.floor.at(n);
    r.measured = r.measured || std::isfinite(ratio);
    r.within = r.within && ratio <= tolerance;
    r.worst = std::max(r.worst, ratio);
    r.detail += fmt::format("{}{} {:.1f} % ({:.1f} x the floor)", r.detail.empty() ? "" : ", ", n,
                            100 * c.rms.at(n), ratio);
  }
  return r;
}

// the anisotropic-Gaussian (10-moment) continuum against the MD and the DSMC (docs/theory.md 12)
void ten_moment_rows(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  const auto& parts = ctx.parts_nf;
  const Cmp mb = compare_runs(F["md_no_wall_friction"], F["continuum_ten_moment"], ctx.bulk, parts);
  const Cmp mt = compare_runs(F["md_no_wall_friction"], F["continuum_ten_moment"], ctx.tip);
  const Cmp db =
      compare_runs(F["dsmc_no_wall_friction"], F["continuum_ten_moment"], ctx.bulk, parts);
  const json& st = ctx.summary["continuum_ten_moment"];
  const std::string how = fmt::format(
      "The 10-moment continuum (continuum.model = ten_moment: density, momentum and the pressure "
      "tensor P_xx, P_xy, P_yy, P_zz; inelastic BGK collisions at the Enskog rate times the "
      "slab's h/(2 sigma); T_zz cooled by the plates; the wedge a mirror of restitution e_w; no "
      "heat flux; {} sigma cells, the MD's inlet with the in-plane T taken isotropic, {} after "
      "{:.2f} s of flow, residual {:.1e}, {} realizability cuts). ",
      num(st, "cell_sigma"), st.value("state", std::string("?")), num(st, "time_final_s"),
      num(st, "residual"), st.value("realizability_cuts", 0));
  auto floor_row = [&](const char* id, const Cmp& cmp, const char* who) {
    const ClaimSpec& p = claim_spec(id);  // tolerance: a multiple of the floor
    const FloorRatios fr = floor_ratios(cmp, p.tolerance);
    return row(
        p, fr.measured ? fr.detail : "not measured", "—",
        Verdict{fr.measured ? (fr.within ? "agrees" : "disagrees") : "not_measured",
                fmt::format("≤ {:g} × the {} noise floor, each field", p.tolerance, who)},
        how +
            fmt::format("rms relative difference over the md_vs_continuum_bulk window against "
                        "the {} without wall friction, each field against {:g} x its noise "
                        "floor; Navier-Stokes (reading A) beside it: {:.1f} % (largest, {}). "
                        "Where the squared T difference lives: ",
                        who, p.tolerance, 100 * ctx.cb.worst_rms, ctx.cb.worst_rms_field) +
            shares_text(cmp, parts, "T") + ".",
        fr.measured ? json(fr.worst) : json());
  };
  claims.push_back(floor_row("md_vs_ten_moment_bulk", mb, "MD"));
  claims.push_back(bound_row(claim_spec("md_vs_ten_moment_tip"), mt.worst_max,
                             fmt::format("{:.1f} % (largest max, {}; all: {}); Navier-Stokes: "
                                         "{:.1f} %",
                                         100 * mt.worst_max, mt.worst_max_field,
                                         cmp_detail(mt, true), 100 * ctx.ct.worst_max),
                             how + "as md_vs_continuum_tip, the 10-moment continuum."));
  claims.push_back(floor_row("dsmc_vs_ten_moment_bulk", db, "DSMC"));
  // the free stream's tensor, each continuum
  const auto tm = free_stream_path(F["md_no_wall_friction"], F["continuum_ten_moment"], *ctx.w);
  const auto ns = free_stream_path(F["md_no_wall_friction"], F["continuum"], *ctx.w);
  const ClaimSpec& p = claim_spec("free_stream_path");
  double worst = 0;
  bool measured = true;
  std::string d;
  for (const char* n : {"T_xx", "T_yy", "T_zz"}) {
    worst = std::max(worst, tm.at(n));
    measured = measured && std::isfinite(tm.at(n));
    d += fmt::format("{}{} {:.1f} % (Navier-Stokes {:.1f} %)", d.empty() ? "" : ", ", n,
                     100 * tm.at(n), 100 * ns.at(n));
  }
  claims.push_back(row(
      p, measured ? "10-moment: " + d : "not measured", "—",
      Verdict{measured ? (worst <= p.tolerance ? "agrees" : "disagrees") : "not_measured",
              fmt::format("≤ {:g} % each component (10-moment)", 100 * p.tolerance)},
      "rms relative difference of T_xx, T_yy and T_zz from the MD without wall friction over "
      "the free stream's outer columns (50 <= |x - x_tip| <= 75 sigma) from the tip's height to "
      "4 sigma below the inlet, the MD's bins averaged over each continuum cell; the 10-moment "
      "continuum and, beside it, the Navier-Stokes one (one temperature: its T_ii are its T, "
      "or T_zz from the plates' closure). " +
          how,
      measured ? json(worst) : json()));
}

// the continuum differs more from the friction MD than from the frictionless MD
void wall_friction_effect_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  const auto& bulk = ctx.bulk;
  const Cmp& cb = ctx.cb;
  const Cmp cf = compare_runs(F["md_wall_friction"], F["continuum"], bulk);
  const bool ok = cf.mean_rms > cb.mean_rms;
  claims.push_back(
      row(claim_spec("wall_friction_effect"),
          fmt::format("{}: mean bulk rms {:.1f} % against the friction MD, {:.1f} % against the "
                      "frictionless MD",
                      ok ? "yes" : "no", 100 * cf.mean_rms, 100 * cb.mean_rms),
          "—", qualitative(ok),
          "mean over volume fraction, u_x, u_y and T of the bulk rms relative differences (same "
          "region as above).",
          ok));
}

// lowering e from 0.97 to 0.90: the change of the largest |u_x|
void e090_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& summary = ctx.summary;
  const double u97 = num(summary["md_wall_friction"], "max_horizontal_velocity_ms");
  const double u90 = num(summary["md_e090"], "max_horizontal_velocity_ms");
  // the relative change of the largest |u_x| (the paper: -27 %, "decreases by 27 %")
  const double change = u90 / u97 - 1;
  const double r97 = max_abs_ux_on_row(F["md_wall_friction"], -40),
               r90 = max_abs_ux_on_row(F["md_e090"], -40);
  const ClaimSpec& p = claim_spec("e090_max_ux_drop");  // value and tolerance as fractions
  const bool ok = std::isfinite(change) && std::abs(change - p.value) <= p.tolerance;
  claims.push_back(
      row(p,
          fmt::format("{:+.1f} % ({:.3f} → {:.3f} m/s); on the cut y = -40 sigma: {:+.1f} % "
                      "({:.3f} → {:.3f} m/s)",
                      100 * change, u97, u90, 100 * (r90 / r97 - 1), r97, r90),
          std::isfinite(change) ? fmt::format("{:+.1f} percentage points", 100 * (change - p.value))
                                : "—",
          Verdict{std::isfinite(change) ? (ok ? "agrees" : "disagrees") : "not_measured",
                  fmt::format("±{:g} percentage points", 100 * p.tolerance)},
          "MD with wall friction at e = 0.97 and 0.90: largest |u_x| over bins with at least 50 "
          "samples, its relative change from e = 0.97 to 0.90.",
          change));
}

// the elastic gas also forms a shock; gravity curves the shocks
void elastic_shock_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& shock = ctx.shock;
  const auto& w = ctx.w;
  const json& s = shock["md_elastic"];
  const double al = num(s, "angle_left_deg"), ar = num(s, "angle_right_deg");
  const bool forms = std::isfinite(al) && std::isfinite(ar) && num(s, "density_ratio") > 1;
  // curvature: the angle fitted on the lower rows is smaller than on the upper rows
  auto bend = [&](const fields::FieldSet& f) {
    const json up = analyse_shock(f, *w, -45, -20), lo = analyse_shock(f, *w, -70, -45);
    return 0.5 * (num(up, "angle_left_deg") + num(up, "angle_right_deg")) -
           0.5 * (num(lo, "angle_left_deg") + num(lo, "angle_right_deg"));
  };
  const double be = bend(F["md_elastic"]), bi = bend(F["md_wall_friction"]);
  const bool ok = forms && be > 0 && bi > 0;
  claims.push_back(row(
      claim_spec("elastic_shock"),
      fmt::format(
          "{}: elastic shock at {:.1f}° / {:.1f}°, density ×{:.2f}; the shock angle is {:.1f}° "
          "(elastic) and {:.1f}° (inelastic) smaller 45-70 sigma below the tip than 20-45 sigma "
          "below",
          ok ? "yes" : "no", al, ar, num(s, "density_ratio"), be, bi),
      "—", qualitative(ok),
      "elastic frictionless MD: the same shock locator; curvature toward the wedge = the fitted "
      "angle on the "
      "lower rows is smaller than on the upper rows, in both the elastic and the wall-friction "
      "runs.",
      ok));
}

// the fair comparison: the theory-matched MD, and the rough grains through e_eff
void matched_rows(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& summary = ctx.summary;
  const auto& bulk = ctx.bulk;
  const auto& parts_nf = ctx.parts_nf;
  const Cmp& cb = ctx.cb;
  const double cell = ctx.cell;
  const auto parts_m = ctx.parts_of("md_matched");
  const Cmp cm = compare_runs(F["md_matched"], F["continuum_matched"], bulk, parts_m);
  const std::string floor = floor_text(cm);
  claims.push_back(bound_row(
      claim_spec("md_vs_continuum_matched_bulk"), cm.worst_rms,
      fmt::format("{:.1f} % (largest rms, {}; all: {})", 100 * cm.worst_rms, cm.worst_rms_field,
                  cmp_detail(cm, false)),
      fmt::format(
          "configs/paper/wedge_matched.toml (smooth spheres, smooth wedge, elastic smooth "
          "plates, "
          "alpha = 1: the grains the smooth-sphere theory assumes) against the continuum with "
          "its inlet "
          "and g from that run, {} sigma cells (the finest the implicit solver converges on; see "
          "continuum_grid_change for whether it is converged); the window, metric and 1 % as in "
          "md_vs_continuum_bulk. MD noise floor: {}. Where the squared T difference lives: {}.",
          cell, floor, shares_text(cm, parts_m, "T")) +
          energy_text(summary["continuum_matched"])));
  const Cmp ce = compare_runs(F["md_no_wall_friction"], F["continuum_effective"], bulk, parts_nf);
  claims.push_back(bound_row(
      claim_spec("md_vs_continuum_effective_restitution"), ce.worst_rms,
      fmt::format("{:.1f} % (largest rms, {}; all: {}); with smooth e = 0.97: {:.1f} %",
                  100 * ce.worst_rms, ce.worst_rms_field, cmp_detail(ce, false),
                  100 * cb.worst_rms),
      fmt::format(
          "the paper's claim of md_vs_continuum_bulk with the grains' friction in the theory: "
          "the "
          "no-wall-friction MD has rough grains (mu = 0.15, beta0 = 0.35); its continuum here "
          "has "
          "collision.model = effective_restitution, e_eff = {:.3f} (Jenkins & Zhang's definition "
          "evaluated on Walton's operator, docs/theory.md 10). Same window and metric. Where the "
          "squared T difference lives: {}.",
          num(summary["continuum_effective"]["collision"], "restitution_used"),
          shares_text(ce, parts_nf, "T")) +
          energy_text(summary["continuum_effective"])));
}

// the velocity difference relative to the flow speed: a candidate reading of the paper's "1 %"
void speed_normalised_row(Ctx& ctx, std::vector<Claim>& claims) {
  const Cmp& cb = ctx.cb;
  const double su = cb.speed.count("ux") ? cb.speed.at("ux") : std::nan(""),
               sv = cb.speed.count("uy") ? cb.speed.at("uy") : std::nan("");
  const double sn = std::isfinite(su) && std::isfinite(sv) ? std::max(su, sv) : std::nan("");
  claims.push_back(bound_row(
      claim_spec("md_vs_continuum_speed_normalised"), sn,
      fmt::format("{:.1f} % (u_x {:.1f} %, u_y {:.1f} %)", 100 * sn, 100 * su, 100 * sv),
      "|B-A|_2 / |u_A|_2 for u_x and u_y over the md_vs_continuum_bulk window (A: MD without "
      "wall friction, "
      "B: the smooth e = 0.97 continuum), |u_A| the local flow speed; the larger of the two "
      "is compared "
      "with 1 %. The paper does not define its 1 %; this reading is an inference, reported "
      "beside the field-relative rms of md_vs_continuum_bulk, not instead of it."));
}

// grid convergence: the change between the two finest grids against the MD noise floor
void grid_change_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  auto& summary = ctx.summary;
  const auto& bulk = ctx.bulk;
  const double cell = ctx.cell;
  const double coarse_cell = ctx.coarse_cell;
  const Cmp cg = compare_runs(F["continuum_coarse"], F["continuum"], bulk);
  const Cmp cn = compare_runs(F["md_no_wall_friction"], F["continuum_coarse"],
                              bulk);  // the MD's floor on those cells
  bool converged = true;
  std::string detail;
  for (const auto& n : kCompared) {
    if (!cg.rms.count(n) || !cn.floor.count(n)) {
      converged = false;
      continue;
    }
    converged = converged && cg.rms.at(n) < cn.floor.at(n);
    detail += fmt::format("{}{} {:.1f} % (floor {:.1f} %)", detail.empty() ? "" : ", ", n,
                          100 * cg.rms.at(n), 100 * cn.floor.at(n));
  }
  std::string fine_b;  // full mode: the kinetic wall from 2 to 1 sigma
  if (F.count("continuum_kinetic_fine")) {
    const Cmp cgb = compare_runs(F["continuum_kinetic"], F["continuum_kinetic_fine"], bulk);
    const Cmp cnb = compare_runs(F["md_no_wall_friction"], F["continuum_kinetic"], bulk);
    fine_b = "; with the kinetic wall (A has no steady state at 1 sigma), 2 -> 1 sigma: ";
    for (const auto& n : kCompared)
      if (cgb.rms.count(n) && cnb.floor.count(n))
        fine_b += fmt::format("{}{} {:.1f} % (floor {:.1f} %)", n == kCompared.front() ? "" : ", ",
                              n, 100 * cgb.rms.at(n), 100 * cnb.floor.at(n));
    for (const char* st : {"continuum_kinetic", "continuum_kinetic_fine"})
      if (summary[st].value("state", std::string()) == "diverged")
        fine_b += fmt::format(" ({} diverged: its last finite state is compared)", st);
  }
  claims.push_back(row(
      claim_spec("continuum_grid_change"),
      fmt::format("{}: largest change {:.1f} % ({}), {} -> {} sigma; {}{}",
                  converged ? "yes" : "no", 100 * cg.worst_rms, cg.worst_rms_field, coarse_cell,
                  cell, detail, fine_b),
      "—",
      Verdict{converged ? "agrees" : "disagrees", "each field's change below its MD noise floor"},
      fmt::format(
          "rms relative change |B-A|_2/|A|_2 over the window between the continuum on {} "
          "sigma (A) and "
          "on {} sigma cells (B, coarse-grained conservatively onto A), against the MD's "
          "noise floor "
          "on the {} sigma cells; converged when every field's change is below its floor "
          "(the verdict "
          "is on the default reading A). Full mode adds the kinetic-theory wall from 2 to 1 "
          "sigma: reading A "
          "prescribes a wall traction from the normal strain alone and at 1 sigma "
          "accelerates the "
          "face layer without bound (no steady state); the kinetic wall's slip is bounded.",
          coarse_cell, cell, coarse_cell),
      cg.worst_rms));
}

// the strain Knudsen number of the free stream at tip height
void knudsen_row(Ctx& ctx, std::vector<Claim>& claims) {
  auto& F = ctx.F;
  const auto& w = ctx.w;
  const double tipx = w->vertices[0].x, tipy = w->vertices[0].y;
  const fields::Region band = [tipx, tipy](double x, double y) {
    return std::abs(y - tipy) <= 3 && std::abs(x - tipx) > 5 && std::abs(x - tipx) <= 56;
  };
  const double kn_md = region_mean(F["md_no_wall_friction"], "kn_strain", band);
  const double kn_c = region_mean(F["continuum"], "kn_strain", band);
  const double ns_c = region_mean(F["continuum"], "ns_stress_ratio", band);
  const ClaimSpec& p = claim_spec("knudsen_tip");  // tolerance: the convention for "small"
  claims.push_back(
      row(p,
          fmt::format("{:.2f} (MD); continuum {:.2f}, its Navier-Stokes |tau|/p {:.2f}", kn_md,
                      kn_c, ns_c),
          "—",
          Verdict{std::isfinite(kn_md) ? (kn_md < p.tolerance ? "agrees" : "disagrees")
                                       : "not_measured",
                  fmt::format("< {:g} (a convention)", p.tolerance)},
          "kn_strain = collision time x |grad u| (docs/theory.md 8) averaged over the bins 3 "
          "sigma above and "
          "below the tip height with 5 < |x| <= 56 sigma (the band of mach_tip), MD without wall "
          "friction; "
          "agrees when below 0.1 (a convention: Navier-Stokes needs it small, the paper gives no "
          "number).",
          kn_md));
}

}  // namespace

std::vector<Claim> measure_claims(PaperRuns& runs) {
  Ctx ctx{runs.fields, runs.summary, runs.shock, runs.wedge, runs.cell, runs.coarse_cell,
          {},          {},           {},         {},         {}};
  ctx.bulk = region(*ctx.w, "window");
  ctx.tip = region(*ctx.w, "tip");
  ctx.parts_nf = ctx.parts_of("md_no_wall_friction");
  ctx.cb = compare_runs(ctx.F["md_no_wall_friction"], ctx.F["continuum"], ctx.bulk, ctx.parts_nf);
  ctx.ct = compare_runs(ctx.F["md_no_wall_friction"], ctx.F["continuum"], ctx.tip);
  std::vector<Claim> claims;
  // the report's order: the paper's numbers, its qualitative claims, the MD-continuum
  // comparisons and the models it lacked, then the fair comparison
  for (auto* add :
       {mach_inlet_row, mach_tip_row, free_fall_rows, wall_heat_flux_row, shock_forms_row,
        expansion_fan_row, md_vs_continuum_rows, plate_model_rows, kinetic_wall_rows,
        three_way_rows, ten_moment_rows, wall_friction_effect_row, e090_row, elastic_shock_row,
        matched_rows, speed_normalised_row, grid_change_row, knudsen_row})
    add(ctx, claims);
  // the table (paper_table.cpp) is the list of rows and their order: a row in one but not the
  // other is a programming error, not a result
  const auto& table = claim_table();
  for (std::size_t k = 0; k < std::max(claims.size(), table.size()); ++k)
    if (k >= claims.size() || k >= table.size() || claims[k].id != table[k].id)
      throw std::logic_error(fmt::format("paper: claim {} is '{}' but the table's row {} is '{}'",
                                         k, k < claims.size() ? claims[k].id : "none", k,
                                         k < table.size() ? std::string(table[k].id) : "none"));
  return claims;
}

}  // namespace granshock::wedge
