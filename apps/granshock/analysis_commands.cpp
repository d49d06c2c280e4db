// SPDX-License-Identifier: MIT
/// @file `granshock profile`, `compare`, `shock` and `streamlines`: thin shells (parse the
/// options, call, print) over src/fields/analysis.* and src/analysis/wedge_analysis.* (named cuts,
/// compare_files, analyse_shock), reading any fields.h5 (MD, continuum or experiment).
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <tuple>
#include <numbers>
#include <string>

#include "commands.hpp"
#include "options.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/run_dir.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "fields/analysis.hpp"
#include "fields/shock.hpp"
#include "md/prism.hpp"
#include "parallel/parallel.hpp"
#include "analysis/wedge_analysis.hpp"
#include "drivers/run_kind.hpp"
#include "drivers/continuum_run.hpp"
#include "drivers/dsmc_run.hpp"
#include "paper/paper.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::app {

namespace {

std::pair<double, double> parse_point(const std::string& s, const char* opt) {
  const auto v = parse_numbers(s, 2, opt, "X,Y in sigma (e.g. -40,-20)");
  return {v[0], v[1]};
}

// The wedge: from --wedge HEIGHT,HALF_ANGLE_DEG,APEX_X when given (fields made elsewhere: a user's
// own data), else the [wedge] table of the file's stored config.
std::unique_ptr<md::Prism2D> wedge_of(const std::string& config, const std::string& given = "") {
  const auto v = given.empty() ? std::vector<double>{}
                               : parse_numbers(given, 3, "--wedge", wedge::kWedgeExpected);
  return wedge::wedge_given_or_recorded(v, config, "--wedge");
}

// A file command's output (profile, compare, shock, streamlines): -o,--output FILE. --out, which
// names a directory for every other command, is still taken here as the older spelling (hidden
// from --help) so that scripts keep working.
void add_output_file(CLI::App* c, std::string& out, const std::string& what) {
  c->add_option("-o,--output", out, what + " (a file; required)");
  c->add_option("--out", out, "")->group("");
}
void require_output(const std::string& out, const char* what) {
  if (out.empty())
    throw ConfigError(fmt::format("--output: required: the {} to write (a file path)", what));
}

}  // namespace

namespace {

// granshock profile
void add_profile_subcommand(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string in, from, to, cut, config, out;
    int points = 200;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("profile", "Sample every field along a segment (bilinear), as CSV");
  c->add_option("fields", o->in, "fields.h5")->required();
  c->add_option("--from", o->from, "start X0,Y0 [sigma from the wedge tip]");
  c->add_option("--to", o->to, "end X1,Y1 [sigma]");
  c->add_option("--cut", o->cut,
                "a named cut instead of --from/--to: from --config [cuts], or built in "
                "(row10 ... row100: horizontal, every 10 sigma below the tip; fig4a: y = -40; "
                "fan: 15 sigma below the wedge base)");
  c->add_option("--config", o->config,
                "TOML file with a [cuts] table: name = [[x0, y0], [x1, y1]]");
  c->add_option("--points", o->points, "number of points (default 200)");
  add_output_file(c, o->out, "the profile CSV");
  c->callback([o, &run] {
    run = [o] {
      require_output(o->out, "profile CSV");
      std::string cfg_text;
      const auto fs = fields::read_fields(o->in, &cfg_text);
      double x0, y0, x1, y1;
      if (!o->cut.empty()) {
        if (!o->from.empty() || !o->to.empty())
          throw ConfigError("profile: give --cut or --from/--to, not both");
        const auto w = wedge_of(cfg_text);
        const wedge::Cut cut = wedge::named_cut(fs, w.get(), o->cut, o->config);
        std::tie(x0, y0, x1, y1) = std::tuple{cut.x0, cut.y0, cut.x1, cut.y1};
      } else {
        if (o->from.empty() || o->to.empty())
          throw ConfigError("profile: give --from X0,Y0 and --to X1,Y1, or --cut NAME");
        std::tie(x0, y0) = parse_point(o->from, "--from");
        std::tie(x1, y1) = parse_point(o->to, "--to");
      }
      write_csv_atomic(o->out, fields::profile_csv(fs, x0, y0, x1, y1, o->points));
      fmt::print("granshock profile: {} points from ({}, {}) to ({}, {}); wrote {}\n", o->points,
                 x0, y0, x1, y1, o->out);
    };
  });
}

// granshock compare
void add_compare_subcommand(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string a, b, region = "all", out, wedge;
    double distance = 5.0, tip = 5.0, kn_max = 0.0;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("compare", "RMS and maximum relative differences of two fields files");
  c->add_option("a", o->a, "reference fields.h5")->required();
  c->add_option("b", o->b, "compared fields.h5")->required();
  c->add_option("--region", o->region,
                "all | bulk (the whole cell beyond 5 sigma of the wedge, wake included) | tip | "
                "window (the bulk "
                "inside the paper's Fig. 2 window: what granshock paper compares)")
      ->check(CLI::IsMember({"bulk", "tip", "all", "window"}));
  c->add_option("--distance", o->distance, "bulk: minimum distance from the wedge surface [sigma]");
  c->add_option("--tip-radius", o->tip, "tip: radius around the tip [sigma]");
  c->add_option(
      "--wedge", o->wedge,
      "HEIGHT,HALF_ANGLE_DEG,APEX_X: the wedge, for files that record none (sigma, deg, sigma)");
  c->add_option(
      "--kn-max", o->kn_max,
      "only bins where kn_gradient and kn_strain of both files are below this (0: all bins)");
  // checked in compare_files (CLI and Python alike): CLI11's NonNegativeNumber printed a
  // 309-digit upper bound
  add_output_file(c, o->out, "compare.json (per-bin differences go to the .h5 beside it)");
  c->callback([o, &run] {
    run = [o] {
      require_output(o->out, "comparison JSON");
      std::string cfg;
      const auto a = fields::read_fields(o->a, &cfg);
      const auto b = fields::read_fields(o->b);
      const auto w = wedge_of(cfg, o->wedge);
      std::filesystem::path h5p(o->out);
      h5p.replace_extension(".h5");
      const auto r = wedge::compare_files(
          {o->a, o->b, o->region, o->distance, o->tip, o->kn_max, h5p.string()}, w.get(), a, b);
      const auto& cmp = r.comparison;
      const auto& j = r.report;
      write_text_atomic(o->out, j.dump(2) + "\n");
      for (const auto& f : cmp.fields)
        if (f.name == "ux" || f.name == "uy" || f.name == "volume_fraction" || f.name == "T" ||
            f.name == "T_inplane")
          fmt::print("{:>16}: rms {:.4f} (noise floor {:.4f}), max {:.4f} relative over {} bins\n",
                     f.name, f.rms_relative, f.noise_floor, f.max_relative, f.bins);
      fmt::print("granshock compare: wrote {}\n", o->out);
    };
  });
}

// granshock shock
void add_shock_subcommand(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string in, out, wedge;
    double y0 = -70, y1 = -20, gamma = 5.0 / 3.0;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("shock", "Shock fronts, angles, jumps and expansion fans of wedge fields");
  c->add_option("fields", o->in, "fields.h5 of a wedge run")->required();
  c->add_option(
      "--wedge", o->wedge,
      "HEIGHT,HALF_ANGLE_DEG,APEX_X: the wedge, for files that record none (sigma, deg, sigma)");
  c->add_option("--rows", o->y0, "lowest row used for the fit [sigma, below the tip]");
  add_output_file(c, o->out, "shock.json");
  c->callback([o, &run] {
    run = [o] {
      require_output(o->out, "shock JSON");
      std::string cfg;
      const auto fs = fields::read_fields(o->in, &cfg);
      const auto w = wedge_of(cfg, o->wedge);
      const nlohmann::ordered_json j =
          wedge::shock_report(o->in, fs, w.get(), o->y0, o->y1, o->gamma);
      auto num = [&](const char* k) {
        return j[k].is_number() ? j[k].get<double>() : std::nan("");
      };
      write_text_atomic(o->out, j.dump(2) + "\n");
      fmt::print(
          "granshock shock: angles {:.2f} / {:.2f} deg (ideal gas {:.2f} at M = {:.2f}), density "
          "x{:.2f}, "
          "T x{:.2f}, fans {}; wrote {}\n",
          num("angle_left_deg"), num("angle_right_deg"), num("ideal_gas_angle_deg"),
          num("mach_upstream"), num("density_ratio"), num("temperature_ratio"),
          j["fan_found"].get<bool>() ? "found" : "not found", o->out);
    };
  });
}

// granshock streamlines
void add_streamlines_subcommand(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string in, out;
    int count = 24;
    double step = 0.25;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("streamlines", "Streamlines (RK4) seeded across the top row, as CSV");
  c->add_option("fields", o->in, "fields.h5")->required();
  c->add_option("--count", o->count, "number of streamlines (default 24)")
      ->check(CLI::Range(1, 100000));
  c->add_option("--step", o->step, "arc-length step [sigma] (default 0.25)");
  add_output_file(c, o->out, "streamlines.csv");
  c->callback([o, &run] {
    run = [o] {
      require_output(o->out, "streamlines CSV");
      const std::string csv =
          fields::streamlines_csv(fields::read_fields(o->in), o->count, o->step);
      write_csv_atomic(o->out, csv);
      fmt::print("granshock streamlines: {} lines; wrote {}\n", o->count, o->out);
    };
  });
}

}  // namespace

void add_analysis_commands(CLI::App& app, std::function<void()>& run) {
  add_profile_subcommand(app, run);
  add_compare_subcommand(app, run);
  add_shock_subcommand(app, run);
  add_streamlines_subcommand(app, run);
}

}  // namespace granshock::app

namespace granshock::app {

namespace {
// `CMD CONFIG --out DIR` or `CMD --resume DIR` (which continues DIR with
// DIR/config.effective.toml): checks that exactly one form was given, fills config and out for a
// resume; true for a resume
bool resume_or_fresh(const char* cmd, const std::string& resume_dir, std::string& config,
                     std::string& out) {
  const bool resume = !resume_dir.empty();
  if (resume && (!config.empty() || !out.empty()))
    throw ConfigError(
        fmt::format("{} --resume DIR takes no CONFIG or --out (it continues DIR with "
                    "DIR/config.effective.toml)",
                    cmd));
  if (!resume && (config.empty() || out.empty()))
    throw ConfigError(
        fmt::format("{}: a CONFIG and --out DIR are required (or --resume DIR)", cmd));
  if (resume) {
    config = (std::filesystem::path(resume_dir) / "config.effective.toml").string();
    out = resume_dir;
  }
  return resume;
}
}  // namespace

void add_continuum_command(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string config, out, resume;
    std::vector<std::string> sets;
    bool quiet = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand(
      "continuum", "Jenkins-Richman granular Navier-Stokes on the wedge, to steady state");
  c->add_option("config", o->config,
                "TOML config (configs/paper/continuum.toml, configs/continuum/*.toml)");
  c->add_option("--set", o->sets, "Override a config key: section.key=value (repeatable)")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("-o,--out", o->out, "Output directory");
  c->add_option("--resume", o->resume,
                "Continue the run in DIR from DIR/checkpoint.h5 (its config.effective.toml)");
  c->add_flag("--quiet", o->quiet, "No progress line");
  c->add_flag("--force", o->force, "Replace a finished run in --out DIR (otherwise refused)");
  c->callback([o, &run] {
    run = [o] {
      const bool resume = resume_or_fresh("continuum", o->resume, o->config, o->out);
      Config cfg = Config::load(o->config, o->sets);
      if (wedge::classify(cfg) != wedge::RunKind::continuum)
        throw ConfigError(fmt::format(
            "{}: {}; a continuum config needs a [continuum] table{}", o->config,
            wedge::describe(wedge::classify(cfg)),
            resume ? fmt::format(" ('{}' holds no continuum run: resume it with the command "
                                 "that wrote it)",
                                 o->out)
                   : ""));
      if (parallel::rank() == 0)  // one claim for all ranks of a distributed solve
        claim_run_directory(o->out, resume     ? RunDirMode::resume
                                    : o->force ? RunDirMode::force
                                               : RunDirMode::fresh);
      // under mpirun the implicit solver spans every rank; rank 0 reports. Without a launcher
      // nothing is distributed (and an explicit solve never opens the PETSc plugin)
      const auto s = wedge::run_continuum(cfg, o->out, o->quiet, parallel::active(), resume);
      if (parallel::rank() != 0) return;
      if (s.ten_moment) {
        fmt::print(
            "granshock continuum: ten-moment, {} after {} steps ({:.3g} s of flow), residual "
            "{:.2e}, {} realizability cuts, {:.1f} s wall; wrote {}/fields.h5\n",
            s.state, s.steps, s.time_final_s, s.residual, s.realizability_cuts, s.wall_seconds,
            o->out);
        return;
      }
      if (s.implicit)
        fmt::print(
            "granshock continuum: {} after {} implicit steps on {} rank(s) ({}), mass-flux "
            "criterion {:.2e}, "
            "residual drop {:.2e}, {:.1f} s wall; wrote {}/fields.h5\n",
            s.steady ? "steady" : "NOT steady", s.steps, s.ranks, s.stop_reason, s.residual,
            s.residual_relative, s.wall_seconds, o->out);
      else
        fmt::print(
            "granshock continuum: {} after {} steps ({:.3g} s of flow), residual {:.2e}, {:.3g} "
            "cell-updates/s, "
            "{} positivity fallbacks; wrote {}/fields.h5\n",
            s.steady ? "steady" : "NOT steady", s.steps, s.time_final_s, s.residual,
            s.cell_updates_per_second, s.positivity_fallbacks, o->out);
      if (const auto& a = s.energy_audit; a.created_energy)
        fmt::print(stderr,
                   "granshock: warning: the continuum created energy: a cell at (x, y) = ({:.3g}, "
                   "{:.3g}) sigma holds "
                   "{:.3g} m^2/s^2 per unit mass, {:.3g} x the inflow's total enthalpy plus "
                   "gravity's work ({:.3g} "
                   "m^2/s^2); walls, cooling and plates only remove energy, so the wall law is "
                   "injecting it (a negative "
                   "wedge.heat_flux_coefficient, or slip-law work against the slip); see "
                   "docs/theory.md 5.5\n",
                   a.x_sigma, a.y_sigma, a.max_specific_energy_m2s2, a.max_ratio, a.supply_m2s2);
    };
  });
}

void add_dsmc_command(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string config, out, resume;
    std::vector<std::string> sets;
    bool quiet = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand(
      "dsmc", "Monte Carlo (DSMC) of the inelastic Enskog-Boltzmann equation on the wedge");
  c->add_option("config", o->config,
                "TOML config with a [dsmc] table (configs/paper/dsmc_no_wall_friction.toml)");
  c->add_option("--set", o->sets, "Override a config key: section.key=value (repeatable)")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  c->add_option("-o,--out", o->out, "Output directory");
  c->add_option("--resume", o->resume,
                "Continue the run in DIR from DIR/checkpoint.h5 (its config.effective.toml)");
  c->add_flag("--quiet", o->quiet, "No progress line");
  c->add_flag("--force", o->force, "Replace a finished run in --out DIR (otherwise refused)");
  c->callback([o, &run] {
    run = [o] {
      const bool resume = resume_or_fresh("dsmc", o->resume, o->config, o->out);
      Config cfg = Config::load(o->config, o->sets);
      if (wedge::classify(cfg) != wedge::RunKind::dsmc)
        throw ConfigError(fmt::format(
            "{}: {}; a DSMC config is a wedge config ([cell], [wedge], ...) with a [dsmc] "
            "table{}",
            o->config, wedge::describe(wedge::classify(cfg)),
            resume ? fmt::format(" ('{}' holds no DSMC run: resume it with the command that "
                                 "wrote it)",
                                 o->out)
                   : ""));
      claim_run_directory(o->out, resume     ? RunDirMode::resume
                                  : o->force ? RunDirMode::force
                                             : RunDirMode::fresh);
      const auto s = wedge::run_dsmc(cfg, o->out, o->quiet, resume);
      fmt::print(
          "granshock dsmc: {:.3g} s of flow averaged after {:.3g} s, {:.0f} grains in the cell, "
          "{:.3g} pair "
          "collisions ({:.3g}/s), free-stream acceleration {:.3f} m/s^2; wrote {}/fields.h5\n",
          s.averaging_window_s, s.steady_state_time_s, s.grains_in_cell_mean,
          static_cast<double>(s.collisions_total), s.collisions_per_second,
          s.free_stream_acceleration_ms2, o->out);
      if (!s.resolution_warning.empty())
        fmt::print(stderr, "granshock: warning: {}\n", s.resolution_warning);
    };
  });
}

void add_figures_command(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::vector<std::string> runs;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand(
      "figures", "Draw the paper's figure set from run directories (Python/matplotlib)");
  c->add_option("runs", o->runs, "run directories with fields.h5 (the first is the main run)")
      ->required();
  c->add_option("-o,--out", o->out, "figure directory")->required();
  c->callback([o, &run] {
    run = [o] {
      const auto made = wedge::run_figures(o->runs, o->out);
      fmt::print("granshock figures: wrote {} figures to {}:", made.size(), o->out);
      for (const auto& m : made) fmt::print(" {}", std::filesystem::path(m).filename().string());
      fmt::print("\n");
    };
  });
}

void add_paper_command(CLI::App& app, std::function<void()>& run) {
  auto o = std::make_shared<wedge::PaperOptions>();
  auto* c = app.add_subcommand(
      "paper", "Reproduce Rericha et al. (2002) end to end: runs, analysis, figures, report");
  c->add_option("-o,--out", o->out, "output directory (default out/paper)");
  c->add_flag("--quick", o->quick, "short averaging (3 s), no regime map: under 2 minutes");
  c->add_flag("--resume", o->resume,
              "reuse stages already finished with the same inputs; continue a killed MD run");
  c->add_option("--configs", o->configs,
                "directory holding paper/*.toml (default: the source tree's configs/)");
  c->add_flag(
      "--no-figures", [o](std::int64_t) { o->figures = false; },
      "skip the figures (no Python needed)");
  c->add_flag(
      "--no-regime", [o](std::int64_t) { o->regime = false; },
      "full mode: skip the regime map (18 MD + continuum points)");
  c->add_flag("--quiet", o->quiet, "no progress lines from the runs");
  c->callback([o, &run] {
    run = [o] {
      // the lock only: one paper at a time in --out (its stages decide what --resume reuses)
      claim_run_directory(o->out, RunDirMode::resume);
      wedge::run_paper(*o);
    };
  });
}

}  // namespace granshock::app
