// SPDX-License-Identifier: MIT
/// @file `granshock paper` (see paper.hpp). Every number in the report is measured by the runs
/// made here; the paper's values are quoted from Rericha et al., PRL 88, 014302 (2002)
/// (Rericha et al., PRL 88, 014302, 2002) and the verdict tolerances are stated beside each row.
#include "paper/paper.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>

#include "core/provenance.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "fields/analysis.hpp"
#include "granshock/version.hpp"
#include "analysis/wedge_analysis.hpp"
#include "drivers/continuum_run.hpp"
#include "drivers/dsmc_run.hpp"
#include "paper/paper_claims.hpp"
#include "paper/regime_map.hpp"
#include "paper/report.hpp"
#include "drivers/md_wedge.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::wedge {

namespace fs = std::filesystem;

std::string verdict_within(double ours, double paper, double rel_tol) {
  if (!std::isfinite(ours)) return "not_measured";
  return std::abs(ours - paper) <= rel_tol * std::abs(paper) ? "agrees" : "disagrees";
}

namespace {

using json = nlohmann::ordered_json;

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
    s = run_continuum(cfg, dir, opt.quiet).summary;
  } else if (method == Method::dsmc) {
    s = run_dsmc(cfg, dir, opt.quiet).summary;
  } else {
    WedgeConfig wc = parse_wedge_config(cfg);
    WedgeRunOptions wo;
    wo.out = dir;
    wo.quiet = opt.quiet;
    wo.resume = opt.resume && same && fs::exists(dir / "checkpoint.h5");
    s = json::parse(run_wedge(wc, wo).summary.dump());
  }
  return json::parse(s.dump());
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

// ---- the plan: which stages, with which configs and overrides

struct MdRun {
  const char* name;
  const char* file;
  const char* what;
};
struct ContinuumRun {
  const char* name;
  const char* md;  ///< the MD stage whose inlet and g it takes
  double cell;
  std::vector<std::string> extra;
  const char* what;
};
struct PaperPlan {
  double window = 16.0;  ///< [s] of flow averaged in each MD and DSMC stage
  // the continuum on the finest grid the implicit solver converges on (2 sigma; 1 sigma does not
  // yet: bench/RESULTS.md), and on 4 sigma for the grid change; the same in both modes
  double cell = 2.0, coarse_cell = 4.0;
  std::vector<MdRun> md_runs;
  std::vector<ContinuumRun> cont_runs;
  int stages() const { return static_cast<int>(md_runs.size() + cont_runs.size()) + 3; }
};

PaperPlan paper_plan(bool quick) {
  PaperPlan p;
  p.window = quick ? 3.0 : 16.0;
  p.md_runs = {
      {"md_wall_friction", "wedge.toml", "MD with wall friction (the experiment's stand-in)"},
      {"md_no_wall_friction", "wedge_no_wall_friction.toml", "MD without wall friction"},
      {"md_elastic", "wedge_elastic.toml", "MD, elastic frictionless reference"},
      {"md_e090", "wedge_e090.toml", "MD with e = 0.90"},
      {"md_matched", "wedge_matched.toml",
       "MD, theory-matched (smooth spheres, wedge and elastic plates)"}};
  p.cont_runs = {
      {"continuum", "md_no_wall_friction", p.cell, {}, "smooth spheres, e = 0.97"},
      {"continuum_coarse",
       "md_no_wall_friction",
       p.coarse_cell,
       {},
       "the same on the coarser grid"},
      {"continuum_matched",
       "md_matched",
       p.cell,
       {},
       "smooth spheres against the theory-matched MD"},
      // the thin cell's plates (docs/theory.md 3.5; the grid of the frictionless comparison)
      // against the MD with wall friction, whose inlet it takes: the paper's missing
      // "two-dimensional model for frictional drag"
      {"continuum_plates",
       "md_wall_friction",
       p.cell,
       {"plates.enabled=true", "plates.friction=0.15", "plates.restitution=0.97",
        "plates.tangential_restitution=0.35"},
       "with the depth-averaged plates (drag, plate collisions, T_zz, the slab's pairs), against "
       "the MD with wall "
       "friction"},
      {"continuum_kinetic",
       "md_no_wall_friction",
       p.cell,
       {"wedge.slip=kinetic"},
       "the kinetic-theory wedge wall (its stress and heat flux from the wedge's Walton "
       "coefficients)"},
      {"continuum_effective",
       "md_no_wall_friction",
       p.cell,
       {"collision.model=effective_restitution", "collision.friction=0.15",
        "collision.tangential_restitution=0.35"},
       "the rough grains of the MD through e_eff (Jenkins & Zhang)"},
      // the anisotropic-Gaussian continuum (docs/theory.md 12) with the MD's plates (their
      // restitution cools T_zz; frictionless, as in that MD); explicit: 1 s of flow is three
      // transits, after which its mass-flux residual stays at ~5e-4
      {"continuum_ten_moment",
       "md_no_wall_friction",
       p.cell,
       {"continuum.model=ten_moment", "plates.enabled=true", "plates.restitution=0.97",
        "plates.friction=0", "run.max_time=1.0"},
       "the 10-moment (anisotropic-Gaussian) model"}};
  // full mode: the grid change down to 1 sigma, with the kinetic wall (reading A, the default, has
  // no steady state at 1 sigma: its prescribed traction accelerates the face layer without bound;
  // reading B with the measured C_w runs away at 2 and 1 sigma, docs/paper.md)
  if (!quick)
    p.cont_runs.push_back({"continuum_kinetic_fine",
                           "md_no_wall_friction",
                           1.0,
                           {"wedge.slip=kinetic"},
                           "the kinetic-theory wedge wall, 1 sigma"});
  return p;
}

// ---- 1. the stages: the MD series, the DSMC, the continuum runs (each reused with --resume)

struct StageResults {
  std::map<std::string, json> summary;
  json runs = json::array();  ///< the report's list of runs
  void add(const Stage& st, const fs::path& dir) {
    runs.push_back({{"name", st.name},
                    {"config", st.config},
                    {"set", st.sets},
                    {"dir", dir.string()},
                    {"wall_seconds", summary[st.name].value("wall_seconds", 0.0)}});
  }
};

void progress_line(int& stage, const PaperPlan& plan, const std::string& what) {
  fmt::print("[paper {}/{}] {}\n", ++stage, plan.stages(), what);
  std::fflush(stdout);
}

StageResults run_stages(const PaperPlan& plan, const fs::path& cdir, const PaperOptions& opt,
                        int& stage) {
  StageResults res;
  const std::vector<std::string> md_sets{fmt::format("sample.window={}", plan.window)};
  for (const auto& r : plan.md_runs) {
    progress_line(stage, plan, fmt::format("{}: {} s averaged ({})", r.what, plan.window, r.file));
    const Stage st{r.name, (cdir / "paper" / r.file).string(), md_sets};
    res.summary[r.name] = run_stage(st, opt.out / r.name, Method::md, opt);
    res.add(st, opt.out / r.name);
  }
  {  // the third method: DSMC of the frictionless case (molecular chaos, no Navier-Stokes closure)
    progress_line(
        stage, plan,
        fmt::format("DSMC (inelastic Enskog-Boltzmann) without wall friction: {} s averaged",
                    plan.window));
    const Stage st{"dsmc_no_wall_friction",
                   (cdir / "paper" / "dsmc_no_wall_friction.toml").string(), md_sets};
    res.summary[st.name] = run_stage(st, opt.out / st.name, Method::dsmc, opt);
    res.add(st, opt.out / st.name);
  }
  for (const auto& r : plan.cont_runs) {
    const fs::path md = opt.out / r.md;
    progress_line(stage, plan,
                  fmt::format("continuum {}: {} sigma cells, inlet and gravity "
                              "from {}",
                              r.what, r.cell, md.string()));
    std::vector<std::string> sets{
        fmt::format("continuum.cell={}", r.cell),
        fmt::format("inflow.from_fields={}", (md / "fields.h5").string()),
        fmt::format("gravity.from_summary={}", (md / "summary.json").string())};
    // the wall heat-flux coefficient measured from the same MD, as the paper set its 0.2 from its
    // own MD (docs/theory.md 5.3); the config's value where the MD measured none
    if (const double cw = num(res.summary[r.md], "wall_heat_flux_coefficient"); std::isfinite(cw))
      sets.push_back(fmt::format("wedge.heat_flux_coefficient={}", cw));
    sets.insert(sets.end(), r.extra.begin(), r.extra.end());
    const Stage cst{r.name, (cdir / "paper" / "continuum.toml").string(), sets};
    try {
      res.summary[r.name] = run_stage(cst, opt.out / r.name, Method::continuum, opt);
    } catch (const SimulationError& e) {
      // a continuum stage that diverges (or runs away) does not end the reproduction: its summary
      // and last finite state are on disk, and the rows that use it say so
      fmt::print("[paper]   {} diverged: {}\n", r.name, e.what());
      res.summary[r.name] = json::parse(read_text(opt.out / r.name / "summary.json"));
    }
    res.add(cst, opt.out / r.name);
  }
  return res;
}

// ---- 2. the stages' fields, the wedge, the shock analysis of each

PaperRuns load_runs(const PaperPlan& plan, StageResults& res, const fs::path& out) {
  PaperRuns runs;
  runs.cell = plan.cell;
  runs.coarse_cell = plan.coarse_cell;
  runs.summary = res.summary;
  auto& F = runs.fields;
  std::string cfg_text;
  for (const auto& r : plan.md_runs)
    F[r.name] =
        fields::read_fields((out / r.name / "fields.h5").string(),
                            r.name == std::string("md_wall_friction") ? &cfg_text : nullptr);
  for (const auto& r : plan.cont_runs)
    F[r.name] = fields::read_fields((out / r.name / "fields.h5").string());
  F["dsmc_no_wall_friction"] =
      fields::read_fields((out / "dsmc_no_wall_friction" / "fields.h5").string());
  runs.wedge = wedge_of_config(cfg_text);
  if (!runs.wedge) throw IoError("paper: the wall-friction MD fields record no wedge geometry");
  for (const auto& [n, f] : F) runs.shock[n] = analyse_shock(f, *runs.wedge);
  return runs;
}

// ---- 4. the figures (python/granshock/figures.py) and, in full mode, the regime map

std::vector<std::string> draw_figures(const fs::path& out) {
  std::vector<std::string> dirs;
  for (const char* n :
       {"md_wall_friction", "md_no_wall_friction", "continuum", "md_elastic", "md_e090"})
    dirs.push_back((out / n).string());
  // the frictionless case by the three methods (MD, DSMC, continuum with reading A and the
  // kinetic wall)
  std::vector<std::string> methods;
  for (const char* n :
       {"md_no_wall_friction", "dsmc_no_wall_friction", "continuum", "continuum_kinetic"})
    methods.push_back((out / n).string());
  run_figures(dirs, (out / "figures").string(), methods);
  std::vector<std::string> figs;
  for (const char* f :
       {"fig2_ux.png", "fig4_profiles.png", "fig_methods_cut.png", "fig3_fan.png",
        "fig1_snapshot.png", "maps.png", "mach_freestream.png", "fig_free_fall.png"})
    if (fs::exists(out / "figures" / f)) figs.push_back(std::string("figures/") + f);
  return figs;
}

json regime_map_stage(RegimeMapRun& map, const PaperOptions& opt, std::vector<std::string>& figs) {
  fmt::print("[paper] regime map: waiting for it to finish (log: {}/regime.log)\n",
             opt.out.string());
  std::fflush(stdout);
  map.wait();
  json regime = json::parse(read_text(opt.out / "regime" / "regime.json"));
  if (opt.figures && fs::exists(opt.out / "regime" / "regime_map.png")) {
    fs::copy_file(opt.out / "regime" / "regime_map.png", opt.out / "figures" / "regime_map.png",
                  fs::copy_options::overwrite_existing);
    figs.push_back("figures/regime_map.png");
  }
  return regime;
}

// ---- 5. the report: what granshock assumed where the paper is silent

std::vector<std::string> defaults_text(const PaperPlan& plan, bool quick, const json& snf,
                                       const json& sc) {
  return {
      fmt::format("Mode: {} (MD averaged over {} s of flow; continuum cells {} sigma).",
                  quick ? "--quick" : "full", plan.window, plan.cell),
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
}

}  // namespace

// The reproduction in five numbered stages: 1. the stage runs (run_stages); 2. their fields and
// shock analyses (load_runs); 3. every claim measured (measure_claims, paper_claims.cpp); 4. the
// figures and, in full mode, the regime map; 5. the report (report.*), report.json and
// paper.json.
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
  const PaperPlan plan = paper_plan(opt.quick);
  int stage = 0;
  // the regime map (full mode) runs from the start in a process of its own, beside the stages:
  // it shares none of their inputs or outputs, and on two cores the two finish together
  std::unique_ptr<RegimeMapRun> regime_run;
  if (!opt.quick && opt.regime) {
    fmt::print(
        "[paper] regime map: theory-matched MD vs continuum over Mach x volume fraction x e, "
        "started beside the stages (several minutes; log: {}/regime.log)\n",
        opt.out.string());
    std::fflush(stdout);
    regime_run =
        std::make_unique<RegimeMapRun>(cdir.string(), (opt.out / "regime").string(), opt.resume);
  }
  // 1. the stages
  StageResults res = run_stages(plan, cdir, opt, stage);
  // 2. their fields and shocks
  progress_line(stage, plan, "analysis: shocks, fans, comparisons");
  PaperRuns runs = load_runs(plan, res, opt.out);
  // 3. the claims
  const std::vector<Claim> claims = measure_claims(runs);
  // 4. the figures and the regime map
  std::vector<std::string> figs;
  if (opt.figures) {
    progress_line(stage, plan, "figures");
    figs = draw_figures(opt.out);
  }
  json regime;
  if (regime_run) regime = regime_map_stage(*regime_run, opt, figs);
  // 5. the report
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int agree = 0;
  for (const auto& c : claims) agree += c.verdict == "agrees";
  const std::vector<std::string> defaults =
      defaults_text(plan, opt.quick, res.summary["md_no_wall_friction"], res.summary["continuum"]);
  figs = in_paper_order(figs);
  write_report(opt.out, Report{opt.quick, wall, claims, defaults, res.runs, figs});

  json report = provenance("paper");
  report["paper"] = "Rericha, Bizon, Shattuck & Swinney, PRL 88, 014302 (2002)";
  report["mode"] = opt.quick ? "quick" : "full";
  report["wall_seconds"] = wall;
  report["claims"] = claims_json(claims);
  report["defaults"] = defaults;
  report["runs"] = res.runs;
  report["shock_analysis"] = runs.shock;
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

namespace {

// Runs `argv` (no shell: any path), its output appended to `log`; returns its exit status.
int run_program(const std::vector<std::string>& argv, const fs::path& log) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(143);
    if (std::FILE* f = std::fopen(log.c_str(), "a")) {
      ::dup2(::fileno(f), 1);
      ::dup2(::fileno(f), 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The regime map's child process: the map (a library call), then its figure (one Python call);
// its output goes to OUT.log, and an error ends it with the message there.
[[noreturn]] void regime_map_child(const std::string& configs, const std::string& out,
                                   bool resume) {
  const fs::path log = out + ".log";
  if (std::FILE* f = std::fopen(log.c_str(), "w")) {
    ::dup2(::fileno(f), 1);
    ::dup2(::fileno(f), 2);
    std::fclose(f);
  }
  int rc = 0;
  try {
    // its points' continuum runs two at a time where there are cores for them: the stages and
    // the map then share the machine (the total work over two cores), on one core one at a time
    RegimeMapOptions o;
    o.configs = configs;
    o.out = out;
    o.jobs = ::sysconf(_SC_NPROCESSORS_ONLN) >= 2 ? 2 : 1;
    o.resume = resume;
    const auto reg = run_regime_map(o);
    fmt::print("regime map: {} points; wrote {}/regime.csv, regime.json\n", reg["points"].size(),
               out);
    const int fig =
        run_program({"/usr/bin/python3", (python_dir() / "granshock" / "regime_map.py").string(),
                     "--figure-only", out},
                    log);
    if (fig != 0) fmt::print(stderr, "regime map: the figure script exited with {}\n", fig);
  } catch (const std::exception& e) {
    fmt::print(stderr, "granshock: error: {}\n", e.what());
    rc = 2;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(rc);
}

}  // namespace

RegimeMapRun::RegimeMapRun(const std::string& configs, const std::string& out, bool resume)
    : out_(out) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw IoError("paper: cannot start the regime map (fork failed)");
  if (pid == 0) {
    // the child: stop with the parent (SIGTERM, which ends the map's own point processes too)
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(143);
    regime_map_child(configs, out, resume);
  }
  pid_ = pid;
}

RegimeMapRun::~RegimeMapRun() {
  if (pid_ <= 0) return;
  ::kill(static_cast<pid_t>(pid_), SIGTERM);
  int status = 0;
  ::waitpid(static_cast<pid_t>(pid_), &status, 0);
}

void RegimeMapRun::wait() {
  if (pid_ <= 0) return;
  int status = 0;
  const pid_t r = ::waitpid(static_cast<pid_t>(pid_), &status, 0);
  pid_ = -1;
  const int code = r < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (code != 0)
    throw IoError(fmt::format("paper: the regime map failed (exit {}); see {}.log", code, out_));
}

std::vector<std::string> run_figures(const std::vector<std::string>& dirs, const std::string& out,
                                     const std::vector<std::string>& methods) {
  // no shell: any path, the script's own exit code
  std::vector<std::string> argv = {"/usr/bin/python3",
                                   (python_dir() / "granshock" / "figures.py").string()};
  argv.insert(argv.end(), dirs.begin(), dirs.end());
  if (!methods.empty()) {
    argv.push_back("--methods");
    argv.insert(argv.end(), methods.begin(), methods.end());
  }
  argv.push_back("--out");
  argv.push_back(out);
  fs::create_directories(out);
  const fs::path log = fs::path(out) / "figures.log";
  fs::remove(log);
  const int code = run_program(argv, log);
  const std::string text = fs::exists(log) ? read_text(log) : std::string();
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
