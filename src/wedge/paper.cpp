// SPDX-License-Identifier: MIT
/// @file `granshock paper` (see paper.hpp). Every number in the report is measured by the runs
/// made here; the paper's values are quoted from Rericha et al., PRL 88, 014302 (2002)
/// (Rericha et al., PRL 88, 014302, 2002) and the verdict tolerances are stated beside each row.
#include "wedge/paper.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <sys/wait.h>

#include "core/provenance.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "fields/analysis.hpp"
#include "granshock/version.hpp"
#include "wedge/analysis.hpp"
#include "wedge/continuum_run.hpp"
#include "wedge/dsmc_run.hpp"
#include "wedge/report.hpp"
#include "wedge/wedge.hpp"

namespace granshock::wedge {

namespace fs = std::filesystem;

std::string verdict_within(double ours, double paper, double rel_tol) {
  if (!std::isfinite(ours)) return "not_measured";
  return std::abs(ours - paper) <= rel_tol * std::abs(paper) ? "agrees" : "disagrees";
}

namespace {

using json = nlohmann::ordered_json;
double num(const json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
}

struct Stage {
  std::string name, config;
  std::vector<std::string> sets;
  std::string key() const {
    std::string k = config;
    for (const auto& s : sets) k += "\n" + s;
    return k + "\n";
  }
};

// Runs (or, with --resume, reuses) one stage into out/<name>; returns its summary.json.
enum class Method { md, continuum, dsmc };
json run_stage(const Stage& st, const fs::path& dir, Method method, const PaperOptions& opt) {
  const fs::path key_file = dir / "paper-stage.key";
  const bool same = fs::exists(key_file) && read_text(key_file) == st.key();
  const bool finished =
      fs::exists(dir / "summary.json") && fs::exists(dir / "fields.h5") &&
      json::parse(read_text(dir / "summary.json")).value("state", std::string()) != "diverged";
  if (opt.resume && same && finished) {  // a stage that diverged is run again, not reused
    fmt::print("[paper]   reusing finished {} ({})\n", st.name, dir.string());
    return json::parse(read_text(dir / "summary.json"));
  }
  fs::create_directories(dir);
  write_text_atomic(key_file, st.key());
  Config cfg = Config::load(st.config, st.sets);
  json s;
  if (method == Method::continuum) {
    s = run_continuum(cfg, dir, opt.quiet);
  } else if (method == Method::dsmc) {
    s = run_dsmc(cfg, dir, opt.quiet);
  } else {
    WedgeConfig wc = parse_wedge_config(cfg);
    WedgeRunOptions wo;
    wo.out = dir;
    wo.quiet = opt.quiet;
    wo.resume = opt.resume && same && fs::exists(dir / "checkpoint.h5");
    s = run_wedge(wc, wo);
  }
  return json::parse(s.dump());
}

// A verdict and the tolerance it was judged by (report column "tolerance").
struct Verdict {
  std::string verdict, tolerance;
};
// a qualitative claim: agrees when the criteria under "how measured" hold
Verdict qualitative(bool ok, bool measured = true) {
  return {measured ? (ok ? "agrees" : "disagrees") : "not_measured",
          "qualitative (the criteria under how measured)"};
}

// `diff`: granshock minus the paper's value in the paper's unit, "—" where the paper gives a bound
// or no number (the granshock column then holds the measured value, the tolerance the bound)
Claim row(std::string id, std::string quantity, std::string paper, std::string ours,
          std::string diff, Verdict v, std::string definition, nlohmann::json pv = nullptr,
          nlohmann::json gv = nullptr) {
  Claim c;
  c.id = std::move(id);
  c.quantity = std::move(quantity);
  c.paper = std::move(paper);
  c.granshock = std::move(ours);
  c.difference = std::move(diff);
  c.verdict = std::move(v.verdict);
  c.tolerance = std::move(v.tolerance);
  c.definition = std::move(definition);
  c.paper_value = std::move(pv);
  c.granshock_value = std::move(gv);
  return c;
}

// the signed difference ours - paper in the paper's unit, formatted as the values are
std::string signed_difference(double ours, double paper, const char* fmt_s, const char* unit) {
  if (!std::isfinite(ours)) return "—";
  const std::string d = fmt::format(fmt::runtime(fmt_s), ours - paper);
  return (d[0] == '-' ? d : "+" + d) + unit;
}

Claim numeric_row(std::string id, std::string quantity, double paper, double ours, double tol,
                  const char* unit, const char* fmt_s, std::string definition) {
  const std::string o =
      std::isfinite(ours) ? fmt::format(fmt::runtime(fmt_s), ours) + unit : "not measured";
  return row(
      std::move(id), std::move(quantity), fmt::format(fmt::runtime(fmt_s), paper) + unit, o,
      signed_difference(ours, paper, fmt_s, unit),
      {verdict_within(ours, paper, tol), fmt::format("±{:.0f} % of the paper's value", 100 * tol)},
      std::move(definition), paper, std::isfinite(ours) ? nlohmann::json(ours) : nlohmann::json());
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

// a bound claim ("within 1 %"): agrees when the measured relative difference is at most `tol`;
// "not_measured" when it is not a number
Verdict at_most(double v, double tol) {
  return {std::isfinite(v) ? (v <= tol ? "agrees" : "disagrees") : "not_measured",
          fmt::format("≤ {:g} % (the paper's bound)", 100 * tol)};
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

// Where the shipped configs and the Python package are: beside an installed executable
// (PREFIX/bin/granshock: PREFIX/share/granshock/configs, PREFIX/lib/python3/dist-packages, as
// `cmake --install` lays them out), else in the source tree the build came from.
fs::path installed_or(const char* below_prefix, const char* source_dir) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path p = self.parent_path().parent_path() / below_prefix;
    if (fs::is_directory(p, ec)) return p;
  }
  return source_dir;
}
fs::path config_dir() { return installed_or("share/granshock/configs", GRANSHOCK_CONFIG_DIR); }
fs::path python_dir() { return installed_or("lib/python3/dist-packages", GRANSHOCK_PYTHON_DIR); }

}  // namespace

nlohmann::ordered_json run_paper(const PaperOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path cdir = opt.configs.empty() ? config_dir() : opt.configs;
  for (const char* f :
       {"wedge.toml", "wedge_no_wall_friction.toml", "wedge_elastic.toml", "wedge_e090.toml",
        "wedge_matched.toml", "continuum.toml", "dsmc_no_wall_friction.toml"})
    if (!fs::exists(cdir / "paper" / f))
      throw IoError(fmt::format(
          "paper: '{}' not found (the paper's configs; give --configs DIR holding paper/*.toml)",
          (cdir / "paper" / f).string()));
  fs::create_directories(opt.out);
  const double window = opt.quick ? 3.0 : 16.0;
  // the continuum on the finest grid the implicit solver converges on (2 sigma; 1 sigma does not
  // yet: bench/RESULTS.md), and on 4 sigma for the grid change; the same in both modes
  const double cell = 2.0, coarse_cell = 4.0;
  const std::vector<std::string> md_sets{fmt::format("sample.window={}", window)};
  struct MdRun {
    const char* name;
    const char* file;
    const char* what;
  };
  const std::vector<MdRun> md_runs{
      {"md_wall_friction", "wedge.toml", "MD with wall friction (the experiment's stand-in)"},
      {"md_no_wall_friction", "wedge_no_wall_friction.toml", "MD without wall friction"},
      {"md_elastic", "wedge_elastic.toml", "MD, elastic frictionless reference"},
      {"md_e090", "wedge_e090.toml", "MD with e = 0.90"},
      {"md_matched", "wedge_matched.toml",
       "MD, theory-matched (smooth spheres, wedge and elastic plates)"}};
  struct ContinuumRun {
    const char* name;
    const char* md;
    double cell;
    std::vector<std::string> extra;
    const char* what;
  };
  std::vector<ContinuumRun> cont_runs{
      {"continuum", "md_no_wall_friction", cell, {}, "smooth spheres, e = 0.97"},
      {"continuum_coarse", "md_no_wall_friction", coarse_cell, {}, "the same on the coarser grid"},
      {"continuum_matched", "md_matched", cell, {}, "smooth spheres against the theory-matched MD"},
      // the thin cell's plates (docs/theory.md 3.5; the grid of the frictionless comparison)
      // against the MD with wall friction, whose inlet it takes: the paper's missing
      // "two-dimensional model for frictional drag"
      {"continuum_plates",
       "md_wall_friction",
       cell,
       {"plates.enabled=true", "plates.friction=0.15", "plates.restitution=0.97",
        "plates.tangential_restitution=0.35"},
       "with the depth-averaged plates (drag, plate collisions, T_zz), against the MD with wall "
       "friction"},
      {"continuum_kinetic",
       "md_no_wall_friction",
       cell,
       {"wedge.slip=kinetic"},
       "the kinetic-theory wedge wall (its stress and heat flux from the wedge's Walton "
       "coefficients)"},
      {"continuum_effective",
       "md_no_wall_friction",
       cell,
       {"collision.model=effective_restitution", "collision.friction=0.15",
        "collision.tangential_restitution=0.35"},
       "the rough grains of the MD through e_eff (Jenkins & Zhang)"}};
  // full mode: the grid change down to 1 sigma, with the kinetic wall (reading A, the default, has
  // no steady state at 1 sigma: its prescribed traction accelerates the face layer without bound;
  // reading B with the measured C_w runs away at 2 and 1 sigma, docs/paper.md)
  if (!opt.quick)
    cont_runs.push_back({"continuum_kinetic_fine",
                         "md_no_wall_friction",
                         1.0,
                         {"wedge.slip=kinetic"},
                         "the kinetic-theory wedge wall, 1 sigma"});
  const int nstages = static_cast<int>(md_runs.size() + cont_runs.size()) + 3;
  int stage = 0;
  std::map<std::string, json> summary;
  json runs_json = json::array();
  for (const auto& r : md_runs) {
    fmt::print("[paper {}/{}] {}: {} s averaged ({})\n", ++stage, nstages, r.what, window, r.file);
    std::fflush(stdout);
    const Stage st{r.name, (cdir / "paper" / r.file).string(), md_sets};
    summary[r.name] = run_stage(st, opt.out / r.name, Method::md, opt);
    runs_json.push_back({{"name", r.name},
                         {"config", st.config},
                         {"set", st.sets},
                         {"dir", (opt.out / r.name).string()},
                         {"wall_seconds", summary[r.name].value("wall_seconds", 0.0)}});
  }
  {  // the third method: DSMC of the frictionless case (molecular chaos, no Navier-Stokes closure)
    fmt::print(
        "[paper {}/{}] DSMC (inelastic Enskog-Boltzmann) without wall friction: {} s averaged\n",
        ++stage, nstages, window);
    std::fflush(stdout);
    const Stage st{"dsmc_no_wall_friction",
                   (cdir / "paper" / "dsmc_no_wall_friction.toml").string(), md_sets};
    summary[st.name] = run_stage(st, opt.out / st.name, Method::dsmc, opt);
    runs_json.push_back({{"name", st.name},
                         {"config", st.config},
                         {"set", st.sets},
                         {"dir", (opt.out / st.name).string()},
                         {"wall_seconds", summary[st.name].value("wall_seconds", 0.0)}});
  }
  for (const auto& r : cont_runs) {
    const fs::path md = opt.out / r.md;
    fmt::print(
        "[paper {}/{}] continuum (Jenkins-Richman) {}: {} sigma cells, inlet and gravity from {}\n",
        ++stage, nstages, r.what, r.cell, md.string());
    std::fflush(stdout);
    std::vector<std::string> sets{
        fmt::format("continuum.cell={}", r.cell),
        fmt::format("inflow.from_fields={}", (md / "fields.h5").string()),
        fmt::format("gravity.from_summary={}", (md / "summary.json").string())};
    // the wall heat-flux coefficient measured from the same MD, as the paper set its 0.2 from its
    // own MD (docs/theory.md 5.3); the config's value where the MD measured none
    if (const double cw = num(summary[r.md], "wall_heat_flux_coefficient"); std::isfinite(cw))
      sets.push_back(fmt::format("wedge.heat_flux_coefficient={}", cw));
    sets.insert(sets.end(), r.extra.begin(), r.extra.end());
    const Stage cst{r.name, (cdir / "paper" / "continuum.toml").string(), sets};
    try {
      summary[r.name] = run_stage(cst, opt.out / r.name, Method::continuum, opt);
    } catch (const SimulationError& e) {
      // a continuum stage that diverges (or runs away) does not end the reproduction: its summary
      // and last finite state are on disk, and the rows that use it say so
      fmt::print("[paper]   {} diverged: {}\n", r.name, e.what());
      summary[r.name] = json::parse(read_text(opt.out / r.name / "summary.json"));
    }
    runs_json.push_back({{"name", r.name},
                         {"config", cst.config},
                         {"set", cst.sets},
                         {"dir", (opt.out / r.name).string()},
                         {"wall_seconds", summary[r.name].value("wall_seconds", 0.0)}});
  }

  fmt::print("[paper {}/{}] analysis: shocks, fans, comparisons\n", ++stage, nstages);
  std::fflush(stdout);
  std::map<std::string, fields::FieldSet> F;
  std::string cfg_text;
  for (const auto& r : md_runs)
    F[r.name] =
        fields::read_fields((opt.out / r.name / "fields.h5").string(),
                            r.name == std::string("md_wall_friction") ? &cfg_text : nullptr);
  for (const auto& r : cont_runs)
    F[r.name] = fields::read_fields((opt.out / r.name / "fields.h5").string());
  F["dsmc_no_wall_friction"] =
      fields::read_fields((opt.out / "dsmc_no_wall_friction" / "fields.h5").string());
  const auto w = wedge_of_config(cfg_text);
  if (!w) throw IoError("paper: the wall-friction MD fields record no wedge geometry");
  std::map<std::string, json> shock;
  for (const auto& [n, f] : F) shock[n] = analyse_shock(f, *w);
  const json& sw = summary["md_wall_friction"];
  const json& snf = summary["md_no_wall_friction"];

  std::vector<Claim> claims;
  // Mach at entry: the MD state at the inlet plane itself (4 rows fitted to the plane, as the
  // continuum's inlet), beside the injected state and the band 2-8 sigma below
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
    Claim r = numeric_row("mach_inlet", "Mach number at entry", 7.0, mach_plane, 0.15, "", "{:.1f}",
                          "MD with wall friction: mean Mach number (dense Jenkins-Richman sound "
                          "speed, 3-D T) at the inlet "
                          "plane, |x| <= 56 sigma (the 4 bin rows below the plane fitted by a line "
                          "and evaluated at it).");
    r.granshock += fmt::format(" (injected {:.1f}; 2-8 sigma below the inlet {:.1f})",
                               num(sw["inflow"], "mach"), num(sw, "mach_inlet"));
    claims.push_back(r);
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
  auto paper_free_stream = [&](const fields::FieldSet& f, const json& sh) {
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
        for (std::size_t p = 0; p + 1 < parts.size(); ++p)
          upstream = upstream && !parts[p].region(x, y);
        if (!upstream || !(std::abs(ux->value[k]) <= 2 * ux->stderr_[k]) ||
            !(std::abs(uy->value[k] - far) <= 2 * uy->stderr_[k]))
          continue;
        sm += m->value[k];
        ++r.bins;
      }
    }
    if (r.bins > 0) r.mach = sm / r.bins;
    return r;
  };
  {
    const FreeStream fs_tip = paper_free_stream(F["md_wall_friction"], shock["md_wall_friction"]);
    Claim r = numeric_row(
        "mach_tip", "Mach number at the tip", 12.0, fs_tip.mach, 0.15, "", "{:.1f}",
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
    r.granshock += fmt::format(" ({} bins; band 5 < |x| <= 56 sigma: {:.1f})", fs_tip.bins,
                               num(sw, "mach_tip"));
    claims.push_back(r);
  }
  claims.push_back(
      numeric_row("sound_speed", "typical sound speed", 0.09, num(sw, "sound_speed_inlet_ms"), 0.15,
                  " m/s", "{:.3f}",
                  "MD with wall friction: Jenkins-Richman sound speed from the measured fields "
                  "near the inlet (the paper: 'determined using our measured fields in the "
                  "continuum theory expression')."));
  claims.push_back(
      numeric_row("accel_wall_friction", "free-stream acceleration, wall friction", 8.9,
                  num(sw, "free_stream_acceleration_ms2"), 0.02, " m/s²", "{:.2f}",
                  "MD with wall friction (mu = 0.15 on the plates): slope of the free-stream mean "
                  "vertical speed against time of flight."));
  claims.push_back(numeric_row("accel_no_wall_friction",
                               "free-stream acceleration, no wall friction", 9.8,
                               num(snf, "free_stream_acceleration_ms2"), 0.02, " m/s²", "{:.2f}",
                               "MD without wall friction, as above."));
  {  // the wedge's heat-flux coefficient, measured from the frictionless-plate MD the continuum
     // takes its inlet from
    const json wall = snf.value("wall", json::object());
    const double cw = num(snf, "wall_heat_flux_coefficient"),
                 se = num(snf, "wall_heat_flux_coefficient_stderr");
    const double cw_tr = num(wall, "C_w_translational");
    const bool agrees = std::isfinite(cw) && std::abs(cw - 0.2) <= 3 * se;
    claims.push_back(row(
        "wall_heat_flux_coefficient", "the wedge's heat-flux coefficient C_w, measured from the MD",
        "0.2",
        std::isfinite(cw)
            ? fmt::format("{:.3f} ± {:.3f} (the whole translational loss: {:.2f})", cw, se, cw_tr)
            : "not measured",
        signed_difference(cw, 0.2, "{:.3f}", ""),
        Verdict{std::isfinite(cw) ? (agrees ? "agrees" : "disagrees") : "not_measured",
                std::isfinite(se) ? fmt::format("3 standard errors (±{:.3f})", 3 * se)
                                  : "3 standard errors"},
        "MD without wall friction (the wedge keeps the grains' e, mu, beta0): heat flux into the "
        "inclined faces per "
        "unit area (the translational energy the wedge takes, less the work of its friction on the "
        "slipping gas: "
        "what the continuum's C_w n T^{3/2} stands for, since its slip law books that work) over n "
        "T^{3/2} of the gas "
        "within 1 sigma of contact, time-averaged; ± one block standard error; negative: the wall "
        "heats the gas. "
        "The continuum stages use this value (docs/theory.md 5.3). Agrees within 3 standard "
        "errors.",
        0.2, std::isfinite(cw) ? json(cw) : json()));
  }
  {  // shock forms at the tip: denser, hotter, slower behind
    const json& s = shock["md_wall_friction"];
    const double dr = num(s, "density_ratio"), tr = num(s, "temperature_ratio"),
                 sr = num(s, "speed_ratio");
    const double al = num(s, "angle_left_deg"), ar = num(s, "angle_right_deg");
    const double sup = num(sw, "mach_inlet");
    const bool ok = std::isfinite(al) && std::isfinite(ar) && dr > 1 && tr > 1 && sr < 1 && sup > 1;
    claims.push_back(
        row("shock_forms",
            "supersonic flow; a shock at the tip with denser, hotter, slower flow behind it", "yes",
            fmt::format("{}: M = {:.1f} upstream; shock at {:.1f}° / {:.1f}° to the flow, "
                        "density ×{:.2f}, T ×{:.2f}, speed ×{:.2f}",
                        ok ? "yes" : "no", num(s, "mach_upstream"), al, ar, dr, tr, sr),
            "—", qualitative(ok),
            "MD with wall friction: front located on each row 20-70 sigma below the tip (steepest "
            "rise of u_x), "
            "straight-line fit; ratios of bins 3-7 behind over 3-7 ahead of the front.",
            true, ok));
  }
  {
    const json& s = shock["md_wall_friction"];
    const bool ok = s["fan_found"].is_boolean() && s["fan_found"].get<bool>();
    const json& fl = s["fans"]["left"];
    const json& fr = s["fans"]["right"];
    claims.push_back(
        row("expansion_fan", "an expansion fan forms at the base", "yes",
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
            true, ok));
  }
  // The comparisons use the paper's Fig. 2 window (130 x 104 sigma: x in [-65, 65], y in [-94, 10])
  // intersected with the bulk (or tip) region: the wake below the base is near vacuum, where
  // neither the MD fields (few samples) nor a continuum description mean much.
  const fields::Region bulk = region(*w, "window");
  const fields::Region tip = region(*w, "tip");
  // the parts of the flow (tip, shock band, post-shock layer, free stream) around an MD run's
  // fronts
  auto parts_of = [&](const char* md) {
    return flow_parts(*w, num(shock[md], "angle_left_deg"), num(shock[md], "angle_right_deg"));
  };
  const auto parts_nf = parts_of("md_no_wall_friction");
  const Cmp cb = compare_runs(F["md_no_wall_friction"], F["continuum"], bulk, parts_nf);
  const Cmp ct = compare_runs(F["md_no_wall_friction"], F["continuum"], tip);
  {
    const std::string floor = floor_text(cb);
    claims.push_back(row(
        "md_vs_continuum_bulk", "MD vs continuum without wall friction, bulk", "within 1 %",
        fmt::format("{:.1f} % (largest rms, {}; all: {})", 100 * cb.worst_rms, cb.worst_rms_field,
                    cmp_detail(cb, false)),
        "—", at_most(cb.worst_rms, 0.01),
        "rms relative difference |B-A|_2/|A|_2 of volume fraction, u_x, u_y and T over bins more "
        "than "
        "5 sigma from the wedge and 10 sigma from the tip, inside the paper's Fig. 2 window (|x| "
        "<= 65, "
        "-94 <= y <= 10 sigma) (A: MD, B: continuum); the largest of the four is "
        "compared with 1 %. MD statistical noise floor (rms block error / rms value): " +
            floor + ". Where the squared T difference lives: " + shares_text(cb, parts_nf, "T") +
            "." + energy_text(summary["continuum"]),
        0.01, cb.worst_rms));
    claims.push_back(row("md_vs_continuum_tip",
                         "MD vs continuum without wall friction, near the tip", "at most 10 %",
                         fmt::format("{:.1f} % (largest max, {}; all: {})", 100 * ct.worst_max,
                                     ct.worst_max_field, cmp_detail(ct, true)),
                         "—", at_most(ct.worst_max, 0.10),
                         "maximum relative difference max|B-A|/max|A| of the same four fields "
                         "within 5 sigma of the tip.",
                         0.10, ct.worst_max));
  }
  {  // the plate model against the MD with wall friction (docs/theory.md 3.5)
    const json& sp = summary["continuum_plates"];
    const double a_md = num(sw, "free_stream_acceleration_ms2"),
                 a_c = num(sp, "free_stream_acceleration_ms2");
    claims.push_back(numeric_row(
        "accel_wall_friction_continuum",
        "free-stream acceleration with wall friction: continuum with the plate model vs the MD",
        a_md, a_c, 0.02, " m/s²", "{:.2f}",
        "The 'paper' column here is the MD with wall friction (mu = 0.15 on the plates) measured "
        "in "
        "this run; the continuum (2 sigma, implicit) has the depth-averaged plates of "
        "docs/theory.md "
        "3.5 with the same coefficients and takes its inlet and g from that MD; both accelerations "
        "are the same fit of the free stream's mean vertical speed. Nothing is fitted to the "
        "wedge."));
    const Cmp pb = compare_runs(F["md_wall_friction"], F["continuum_plates"], bulk);
    claims.push_back(row(
        "md_friction_vs_continuum_drag_bulk",
        "MD with wall friction vs continuum with the plate model, bulk", "within 1 %",
        fmt::format("{:.1f} % (largest rms, {}; all: {})", 100 * pb.worst_rms, pb.worst_rms_field,
                    cmp_detail(pb, false)),
        "—", at_most(pb.worst_rms, 0.01),
        "as md_vs_continuum_bulk, for the paper's experiment stand-in (the MD with plate friction) "
        "against the continuum with the plate model (2 sigma cells, slip reading A, C_w measured "
        "from that MD); closes the chain experiment ~ MD with friction ~ continuum with drag." +
            energy_text(summary["continuum_plates"]),
        0.01, pb.worst_rms));
  }
  {  // the same comparisons with the kinetic-theory wedge wall (docs/theory.md 5.4)
    const Cmp kb = compare_runs(F["md_no_wall_friction"], F["continuum_kinetic"], bulk, parts_nf);
    const Cmp kt = compare_runs(F["md_no_wall_friction"], F["continuum_kinetic"], tip);
    claims.push_back(row(
        "md_vs_continuum_kinetic_wall_bulk",
        "MD vs continuum with the kinetic-theory wedge wall, bulk", "within 1 %",
        fmt::format("{:.1f} % (largest rms, {}; all: {}); reading A: {:.1f} %", 100 * kb.worst_rms,
                    kb.worst_rms_field, cmp_detail(kb, false), 100 * cb.worst_rms),
        "—", at_most(kb.worst_rms, 0.01),
        "as md_vs_continuum_bulk, the continuum with wedge.slip = kinetic: the wedge's stress and "
        "heat "
        "flux from one kinetic-theory derivation with the MD wedge's e = 0.97, mu = 0.15, beta0 = "
        "0.35 "
        "(docs/theory.md 5.4; the paper: 'better boundary conditions should be developed at the "
        "wedge tip')." +
            energy_text(summary["continuum_kinetic"]),
        0.01, kb.worst_rms));
    claims.push_back(row(
        "md_vs_continuum_kinetic_wall_tip",
        "MD vs continuum with the kinetic-theory wedge wall, near the tip", "at most 10 %",
        fmt::format("{:.1f} % (largest max, {}; all: {}); reading A: {:.1f} %", 100 * kt.worst_max,
                    kt.worst_max_field, cmp_detail(kt, true), 100 * ct.worst_max),
        "—", at_most(kt.worst_max, 0.10),
        "as md_vs_continuum_tip, the continuum with the kinetic-theory wedge wall.", 0.10,
        kt.worst_max));
  }
  {  // the three-way comparison: molecular chaos (MD vs DSMC), the closure (DSMC vs
     // continuum)
    const Cmp md_ds =
        compare_runs(F["md_no_wall_friction"], F["dsmc_no_wall_friction"], bulk, parts_nf);
    bool within = true;
    std::string detail;
    double worst_ratio = 0;
    for (const auto& n : kCompared) {
      if (!md_ds.rms.count(n)) continue;
      const double ratio = md_ds.rms.at(n) / md_ds.floor.at(n);
      within = within && ratio <= 2.0;
      worst_ratio = std::max(worst_ratio, ratio);
      detail += fmt::format("{}{} {:.1f} % ({:.2f} x the floor)", detail.empty() ? "" : ", ", n,
                            100 * md_ds.rms.at(n), ratio);
    }
    const bool measured = std::isfinite(md_ds.worst_rms);
    claims.push_back(
        row("md_vs_dsmc_bulk", "MD vs DSMC without wall friction, bulk (molecular chaos)",
            "— (not in the paper; target: within 2x the MD noise floor per field)",
            measured ? detail : "not measured", "—",
            Verdict{measured ? (within ? "agrees" : "disagrees") : "not_measured",
                    "≤ 2 × the MD noise floor, each field"},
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
            nullptr, measured ? json(worst_ratio) : json()));
    const Cmp ds_c = compare_runs(F["dsmc_no_wall_friction"], F["continuum"], bulk, parts_nf);
    const Cmp ds_k = compare_runs(F["dsmc_no_wall_friction"], F["continuum_kinetic"], bulk);
    claims.push_back(row(
        "dsmc_vs_continuum_bulk",
        "DSMC vs continuum without wall friction, bulk (the Navier-Stokes closure)",
        "within 1 % (the paper's MD-continuum claim)",
        fmt::format("{:.1f} % (largest rms, {}; all: {}); MD vs continuum: {:.1f} %; DSMC vs the "
                    "kinetic-wall continuum: {:.1f} % ({})",
                    100 * ds_c.worst_rms, ds_c.worst_rms_field, cmp_detail(ds_c, false),
                    100 * cb.worst_rms, 100 * ds_k.worst_rms, cmp_detail(ds_k, false)),
        "—", at_most(ds_c.worst_rms, 0.01),
        "as md_vs_continuum_bulk with the DSMC in place of the MD: the same kinetic equation's "
        "solution "
        "against its Navier-Stokes closure (the paper's continuum stage), so the difference is the "
        "closure's (and the wall laws'), not molecular chaos. DSMC noise floor: " +
            floor_text(ds_c) + ". Where the squared T difference lives: " +
            shares_text(ds_c, parts_nf, "T") + "." + energy_text(summary["continuum"]),
        0.01, ds_c.worst_rms));
  }
  {
    const Cmp cf = compare_runs(F["md_wall_friction"], F["continuum"], bulk);
    const bool ok = cf.mean_rms > cb.mean_rms;
    claims.push_back(
        row("wall_friction_effect",
            "the continuum differs more from the friction MD than from the frictionless MD", "yes",
            fmt::format("{}: mean bulk rms {:.1f} % against the friction MD, {:.1f} % against the "
                        "frictionless MD",
                        ok ? "yes" : "no", 100 * cf.mean_rms, 100 * cb.mean_rms),
            "—", qualitative(ok),
            "mean over volume fraction, u_x, u_y and T of the bulk rms relative differences (same "
            "region as above).",
            true, ok));
  }
  {
    const double u97 = num(summary["md_wall_friction"], "max_horizontal_velocity_ms");
    const double u90 = num(summary["md_e090"], "max_horizontal_velocity_ms");
    // the relative change of the largest |u_x| (the paper: -27 %, "decreases by 27 %")
    const double change = u90 / u97 - 1;
    const double r97 = max_abs_ux_on_row(F["md_wall_friction"], -40),
                 r90 = max_abs_ux_on_row(F["md_e090"], -40);
    const bool ok = std::isfinite(change) && std::abs(change + 0.27) <= 0.05;
    claims.push_back(
        row("e090_max_ux_drop",
            "lowering e from 0.97 to 0.90: change of the maximum horizontal velocity", "-27 %",
            fmt::format("{:+.1f} % ({:.3f} → {:.3f} m/s); on the cut y = -40 sigma: {:+.1f} % "
                        "({:.3f} → {:.3f} m/s)",
                        100 * change, u97, u90, 100 * (r90 / r97 - 1), r97, r90),
            std::isfinite(change) ? fmt::format("{:+.1f} percentage points", 100 * (change + 0.27))
                                  : "—",
            Verdict{std::isfinite(change) ? (ok ? "agrees" : "disagrees") : "not_measured",
                    "±5 percentage points"},
            "MD with wall friction at e = 0.97 and 0.90: largest |u_x| over bins with at least 50 "
            "samples, its relative change from e = 0.97 to 0.90.",
            -0.27, change));
  }
  {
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
        "elastic_shock",
        "the elastic gas also forms a shock; gravity curves the shocks toward the wedge", "yes",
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
        true, ok));
  }

  // ---- the fair comparison: the same physics, the speed-normalised reading, the
  // grid change and the Knudsen number of the free stream --------------------------------------
  {
    const auto parts_m = parts_of("md_matched");
    const Cmp cm = compare_runs(F["md_matched"], F["continuum_matched"], bulk, parts_m);
    const std::string floor = floor_text(cm);
    claims.push_back(row(
        "md_vs_continuum_matched_bulk", "theory-matched MD vs continuum, bulk (window)",
        "within 1 %",
        fmt::format("{:.1f} % (largest rms, {}; all: {})", 100 * cm.worst_rms, cm.worst_rms_field,
                    cmp_detail(cm, false)),
        "—", at_most(cm.worst_rms, 0.01),
        fmt::format(
            "configs/paper/wedge_matched.toml (smooth spheres, smooth wedge, elastic smooth "
            "plates, "
            "alpha = 1: the grains the smooth-sphere theory assumes) against the continuum with "
            "its inlet "
            "and g from that run, {} sigma cells (the finest the implicit solver converges on; see "
            "continuum_grid_change for whether it is converged); the window, metric and 1 % as in "
            "md_vs_continuum_bulk. MD noise floor: {}. Where the squared T difference lives: {}.",
            cell, floor, shares_text(cm, parts_m, "T")) +
            energy_text(summary["continuum_matched"]),
        0.01, cm.worst_rms));
    const Cmp ce = compare_runs(F["md_no_wall_friction"], F["continuum_effective"], bulk, parts_nf);
    claims.push_back(row(
        "md_vs_continuum_effective_restitution",
        "MD without wall friction vs continuum with e_eff, bulk (window)", "within 1 %",
        fmt::format("{:.1f} % (largest rms, {}; all: {}); with smooth e = 0.97: {:.1f} %",
                    100 * ce.worst_rms, ce.worst_rms_field, cmp_detail(ce, false),
                    100 * cb.worst_rms),
        "—", at_most(ce.worst_rms, 0.01),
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
            energy_text(summary["continuum_effective"]),
        0.01, ce.worst_rms));
  }
  {  // the velocity difference relative to the flow speed: a candidate reading of the paper's "1 %"
    const double su = cb.speed.count("ux") ? cb.speed.at("ux") : std::nan(""),
                 sv = cb.speed.count("uy") ? cb.speed.at("uy") : std::nan("");
    const double sn = std::isfinite(su) && std::isfinite(sv) ? std::max(su, sv) : std::nan("");
    claims.push_back(
        row("md_vs_continuum_speed_normalised",
            "MD vs continuum, velocity difference relative to the flow speed "
            "(a candidate reading of the paper's 1 %)",
            "within 1 %",
            fmt::format("{:.1f} % (u_x {:.1f} %, u_y {:.1f} %)", 100 * sn, 100 * su, 100 * sv), "—",
            at_most(sn, 0.01),
            "|B-A|_2 / |u_A|_2 for u_x and u_y over the md_vs_continuum_bulk window (A: MD without "
            "wall friction, "
            "B: the smooth e = 0.97 continuum), |u_A| the local flow speed; the larger of the two "
            "is compared "
            "with 1 %. The paper does not define its 1 %; this reading is an inference (issue "
            "#12), reported "
            "beside the field-relative rms of md_vs_continuum_bulk, not instead of it.",
            0.01, sn));
  }
  {  // grid convergence: the change between the two finest grids against the MD noise floor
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
          fine_b +=
              fmt::format("{}{} {:.1f} % (floor {:.1f} %)", n == kCompared.front() ? "" : ", ", n,
                          100 * cgb.rms.at(n), 100 * cnb.floor.at(n));
      for (const char* st : {"continuum_kinetic", "continuum_kinetic_fine"})
        if (summary[st].value("state", std::string()) == "diverged")
          fine_b += fmt::format(" ({} diverged: its last finite state is compared)", st);
    }
    claims.push_back(row(
        "continuum_grid_change",
        "the continuum is grid-converged (change between the two finest grids "
        "below the MD noise floor)",
        "converged (the paper: 'second order accurate', grid not stated)",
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
        true, cg.worst_rms));
  }
  {  // the strain Knudsen number of the free stream at tip height
    const double tipx = w->vertices[0].x, tipy = w->vertices[0].y;
    const fields::Region band = [tipx, tipy](double x, double y) {
      return std::abs(y - tipy) <= 3 && std::abs(x - tipx) > 5 && std::abs(x - tipx) <= 56;
    };
    const double kn_md = region_mean(F["md_no_wall_friction"], "kn_strain", band);
    const double kn_c = region_mean(F["continuum"], "kn_strain", band);
    const double ns_c = region_mean(F["continuum"], "ns_stress_ratio", band);
    claims.push_back(
        row("knudsen_tip", "strain Knudsen number of the free stream at the tip height",
            "≪ 1 (implied: a "
            "Navier-Stokes continuum)",
            fmt::format("{:.2f} (MD); continuum {:.2f}, its Navier-Stokes |tau|/p {:.2f}", kn_md,
                        kn_c, ns_c),
            "—",
            Verdict{std::isfinite(kn_md) ? (kn_md < 0.1 ? "agrees" : "disagrees") : "not_measured",
                    "< 0.1 (a convention)"},
            "kn_strain = collision time x |grad u| (docs/theory.md 8) averaged over the bins 3 "
            "sigma above and "
            "below the tip height with 5 < |x| <= 56 sigma (the band of mach_tip), MD without wall "
            "friction; "
            "agrees when below 0.1 (a convention: Navier-Stokes needs it small, the paper gives no "
            "number).",
            0.1, kn_md));
  }
  // ---- figures ---------------------------------------------------------------------------------
  std::vector<std::string> figs;
  if (opt.figures) {
    fmt::print("[paper {}/{}] figures\n", ++stage, nstages);
    std::fflush(stdout);
    std::vector<std::string> dirs;
    for (const char* n :
         {"md_wall_friction", "md_no_wall_friction", "continuum", "md_elastic", "md_e090"})
      dirs.push_back((opt.out / n).string());
    // the frictionless case by the three methods (MD, DSMC, continuum with reading A and the
    // kinetic wall)
    std::vector<std::string> methods;
    for (const char* n :
         {"md_no_wall_friction", "dsmc_no_wall_friction", "continuum", "continuum_kinetic"})
      methods.push_back((opt.out / n).string());
    run_figures(dirs, (opt.out / "figures").string(), methods);
    for (const char* f :
         {"fig2_ux.png", "fig4_profiles.png", "fig_methods_cut.png", "fig3_fan.png",
          "fig1_snapshot.png", "maps.png", "mach_freestream.png", "fig_free_fall.png"})
      if (fs::exists(opt.out / "figures" / f)) figs.push_back(std::string("figures/") + f);
  }

  // ---- the regime map (full mode): where the continuum holds
  // --------------------------------------
  json regime;
  if (!opt.quick && opt.regime) {
    fmt::print(
        "[paper] regime map: theory-matched MD vs continuum over Mach x volume fraction x e "
        "(several minutes)\n");
    std::fflush(stdout);
    run_regime_map(cdir.string(), (opt.out / "regime").string(), opt.resume);
    regime = json::parse(read_text(opt.out / "regime" / "regime.json"));
    if (opt.figures && fs::exists(opt.out / "regime" / "regime_map.png")) {
      fs::copy_file(opt.out / "regime" / "regime_map.png", opt.out / "figures" / "regime_map.png",
                    fs::copy_options::overwrite_existing);
      figs.push_back("figures/regime_map.png");
    }
  }

  // ---- report ----------------------------------------------------------------------------------
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int agree = 0;
  for (const auto& c : claims) agree += c.verdict == "agrees";
  const json& sc = summary["continuum"];
  const std::vector<std::string> defaults{
      fmt::format("Mode: {} (MD averaged over {} s of flow; continuum cells {} sigma).",
                  opt.quick ? "--quick" : "full", window, cell),
      "Wedge half-angle 15° (not stated in the paper; configs/paper/*.toml [wedge] "
      "half_angle_deg).",
      "Tangential restitution beta0 = 0.35 for particles and plates (not stated; docs/paper.md "
      "shows beta0 has no "
      "effect on the free-stream acceleration).",
      "Constant restitution e (the paper does not state an e(v) law).",
      "Cell width 160 sigma with periodic sides and an outlet 30 sigma below the wedge base (not "
      "stated).",
      "Inflow: volume fraction 0.018, 0.63 m/s downward, in-plane T 0.0045 m²/s² (sound speed 0.09 "
      "m/s, M = 7), "
      "alpha = 0.8.",
      fmt::format(
          "Continuum: transport set A, Carnahan-Starling g0, wall heat flux C_w = {:.3f} (measured "
          "from the "
          "frictionless-plate MD, row wall_heat_flux_coefficient; the paper: 0.2), wedge slip "
          "'tangential to normal strain-rate ratio = 1' read as d u_t/dn = d u_n/dn "
          "(docs/theory.md 5.2 reading A, "
          "r = 1; docs/paper.md compares readings B and C and free slip); inlet from "
          "the frictionless MD at the continuum's inlet plane (4 MD rows fitted to the plane: "
          "volume fraction "
          "{:.4f}, {:.3f} m/s, T {:.5f} m²/s²); gravity {:.3f} m/s² (the true g of the MD run); {} "
          "after {:.2f} s "
          "of flow, final residual {:.2e}.",
          num(snf, "wall_heat_flux_coefficient"), num(sc["inflow"], "volume_fraction"),
          num(sc["inflow"], "speed_ms"), num(sc["inflow"], "temperature_m2s2"),
          num(sc, "gravity_ms2"), sc.value("steady", false) ? "steady" : "NOT steady",
          num(sc, "time_final_s"), num(sc, "final_residual"))};

  figs = in_paper_order(figs);
  write_report(opt.out, Report{opt.quick, wall, claims, defaults, runs_json, figs});

  json report = provenance("paper");
  report["paper"] = "Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002)";
  report["mode"] = opt.quick ? "quick" : "full";
  report["wall_seconds"] = wall;
  report["claims"] = claims_json(claims);
  report["defaults"] = defaults;
  report["runs"] = runs_json;
  report["shock_analysis"] = shock;
  report["figures"] = figs;
  if (!regime.is_null()) report["regime_map"] = regime;
  null_non_finite(report);
  // report.json is the list of claims (the schema); the context goes to paper.json.
  write_text_atomic(opt.out / "report.json", report["claims"].dump(2) + "\n");
  write_text_atomic(opt.out / "paper.json", report.dump(2) + "\n");
  fmt::print(
      "granshock paper: {} of {} claims agree ({:.0f} s); wrote {}/report.md, report.html, "
      "report.json\n",
      agree, claims.size(), wall, opt.out.string());
  return report;
}

void run_regime_map(const std::string& configs, const std::string& out, bool resume) {
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("paper: cannot find this executable (/proc/self/exe) for the regime map");
  for (const auto& p : {self.string(), configs, out})
    if (p.find('\'') != std::string::npos)
      throw ConfigError(fmt::format("regime map: unsupported path '{}'", p));
  const std::string cmd = fmt::format(
      "/usr/bin/python3 '{}/granshock/regime_map.py' --granshock '{}' --configs '{}' --out '{}'{} "
      "> '{}.log' 2>&1",
      python_dir().string(), self.string(), configs, out, resume ? " --resume" : "", out);
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    throw IoError(fmt::format("paper: the regime map failed (exit {}); see {}.log", rc, out));
}

std::vector<std::string> run_figures(const std::vector<std::string>& dirs, const std::string& out,
                                     const std::vector<std::string>& methods) {
  std::string cmd =
      std::string("/usr/bin/python3 '") + python_dir().string() + "/granshock/figures.py'";
  auto quoted = [](const std::string& r) {
    if (r.find('\'') != std::string::npos)
      throw ConfigError(fmt::format("figures: unsupported path '{}'", r));
    return " '" + r + "'";
  };
  for (const auto& r : dirs) cmd += quoted(r);
  if (!methods.empty()) cmd += " --methods";
  for (const auto& r : methods) cmd += quoted(r);
  if (out.find('\'') != std::string::npos)
    throw ConfigError(fmt::format("figures: unsupported path '{}'", out));
  fs::create_directories(out);
  const fs::path log = fs::path(out) / "figures.log";
  cmd += " --out '" + out + "' > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string text = fs::exists(log) ? read_text(log) : std::string();
  // the script's own exit code (std::system returns a wait status: 256 meant exit 1)
  const int code = status == -1        ? -1
                   : WIFEXITED(status) ? WEXITSTATUS(status)
                                       : 128 + WTERMSIG(status);
  if (code != 0) {
    const std::size_t tail = text.size() > 1500 ? text.size() - 1500 : 0;
    throw IoError(fmt::format(
        "figures: the figure script (python/granshock/figures.py) exited with {}; its last "
        "output ({}):\n{}",
        code, log.string(), text.substr(tail)));
  }
  std::vector<std::string> made;  // the script prints one path per figure it wrote
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.size() > 4 && line.substr(line.size() - 4) == ".png") made.push_back(line);
  return made;
}

}  // namespace granshock::wedge
