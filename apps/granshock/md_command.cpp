// SPDX-License-Identifier: MIT
/// @file `granshock md CONFIG.toml [--set k=v]... --out DIR` and `granshock md --resume DIR`.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/run_dir.hpp"
#include "md/config.hpp"
#include "md/run.hpp"
#include "parallel/parallel.hpp"
#include "drivers/run_kind.hpp"
#include "drivers/continuum_run.hpp"
#include "drivers/dsmc_run.hpp"
#include "drivers/ensemble.hpp"
#include "drivers/md_wedge.hpp"
#include "setups/wedge/wedge.hpp"

namespace granshock::app {

namespace {
// the box run's one-line result, and its warnings (inelastic collapse) on stderr
void print_box_result(const nlohmann::json& s, const std::string& out) {
  auto num = [&](const char* k) {
    return s.contains(k) && s[k].is_number() ? s[k].get<double>() : std::nan("");
  };
  fmt::print(
      "granshock md: {} particles, {} collisions, {} wall collisions, t = {:.6g} tau, "
      "{:.3g} collisions/s; T_trans = {:.6g}, T_rot = {:.6g}, Z = {:.6g} +/- {:.2g}; "
      "wrote {}/summary.json\n",
      s["particles"].get<std::size_t>(), s["collisions_total"].get<std::uint64_t>(),
      s["wall_collisions_total"].get<std::uint64_t>(), num("time_final"),
      num("collisions_per_second"), num("temperature_translational"), num("temperature_rotational"),
      num("compressibility_factor"), num("compressibility_factor_stderr"), out);
  if (s.contains("warnings"))
    for (const auto& w : s["warnings"])
      fmt::print(stderr, "granshock: warning: {}\n", w.get<std::string>());
}
}  // namespace

void add_md_command(CLI::App& app, std::function<void()>& run) {
  struct Opts {
    std::string config, out, resume;
    std::vector<std::string> sets;
    bool quiet = false, resume_ensemble = false, force = false;
    int replicas = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* md =
      app.add_subcommand("md", "Event-driven molecular dynamics of rough inelastic spheres");
  md->add_option("config", o->config, "TOML config (see configs/ and docs/config.md)");
  md->add_option("--set", o->sets, "Override a config key: section.key=value (repeatable)")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  md->add_option("-o,--out", o->out, "Output directory");
  md->add_option("--resume", o->resume, "Continue the run in DIR from DIR/checkpoint.h5");
  md->add_flag("--quiet", o->quiet, "No progress line");
  md->add_flag("--force", o->force, "Replace a finished run in --out DIR (otherwise refused)");
  md->add_option("--replicas", o->replicas,
                 "Run K independent replicas (seeds from run.seed and the replica index) "
                 "into DIR/replica-K/ and merge their fields exactly into DIR/fields.h5; "
                 "spread over the ranks under mpirun");
  md->add_flag("--resume-replicas", o->resume_ensemble,
               "With --replicas: keep finished replicas, continue the others");
  md->callback([o, &run] {
    run = [o] {
      if (o->replicas != 0) {
        if (!o->resume.empty())
          throw ConfigError("--replicas: use --resume-replicas to continue a replica set");
        if (o->config.empty() || o->out.empty())
          throw ConfigError("md --replicas: give a config file and --out DIR");
        if (o->replicas < 1 || o->replicas > 100000)
          throw ConfigError(
              fmt::format("--replicas: expected 1 to 100000 replicas, found {}", o->replicas));
        if (parallel::rank() == 0)  // one claim for all ranks
          claim_run_directory(o->out, o->resume_ensemble ? RunDirMode::resume
                                      : o->force         ? RunDirMode::force
                                                         : RunDirMode::fresh);
        const auto s = wedge::run_replicas(
            {o->config, o->sets, o->out, o->quiet, o->resume_ensemble}, o->replicas);
        if (s.root)
          fmt::print(
              "granshock md --replicas: {} replicas on {} rank(s) in {:.1f} s; merged fields in "
              "{}/fields.h5\n",
              s.replicas, s.ranks, s.wall_seconds, o->out);
        return;
      }
      std::string cfg_path = o->config;
      std::string out = o->out;
      if (!o->resume.empty()) {
        if (!cfg_path.empty())
          throw ConfigError(
              "--resume DIR takes the config from DIR/config.effective.toml; do not "
              "also give a config file");
        cfg_path = (std::filesystem::path(o->resume) / "config.effective.toml").string();
        if (out.empty()) out = o->resume;
        if (std::filesystem::path(out) != std::filesystem::path(o->resume))
          throw ConfigError("--resume DIR writes into DIR; --out must be omitted or equal to DIR");
      }
      if (cfg_path.empty()) throw ConfigError("md: give a config file (or --resume DIR)");
      if (out.empty()) throw ConfigError("md: --out DIR is required");
      auto claim = [&](const std::string& dir) {
        claim_run_directory(dir, !o->resume.empty() ? RunDirMode::resume
                                 : o->force         ? RunDirMode::force
                                                    : RunDirMode::fresh);
      };
      Config cfg = Config::load(cfg_path, o->sets);
      const wedge::RunKind kind =
          wedge::require_kind(cfg, {wedge::RunKind::box_md, wedge::RunKind::wedge_md}, cfg_path,
                              false, o->resume.empty() ? "" : " --resume");
      if (kind == wedge::RunKind::wedge_md) {
        const wedge::WedgeConfig wc = wedge::parse_wedge_config(cfg);
        claim(
            out);  // after the config is known to be good: a bad config leaves the directory alone
        const auto s = wedge::run_wedge(wc, {out, o->quiet, !o->resume.empty(), {}});
        fmt::print(
            "granshock md (wedge): {:.3g} s of flow averaged after {:.3g} s warm-up, {:.0f} "
            "particles in the cell; Mach {:.3g} at the inlet, {:.3g} at the tip; free-stream "
            "acceleration {:.4g} m/s^2; max |ux| {:.3g} m/s; in/out {:.4g}/{:.4g} per s; "
            "{:.3g} events/s; wrote {}/fields.h5\n",
            s.averaging_window_s, s.steady_state_time_s, s.particles_in_cell_mean, s.mach_inlet,
            s.mach_tip, s.free_stream_acceleration_ms2, s.max_horizontal_velocity_ms, s.inflow_rate,
            s.outflow_rate, s.events_per_second, out);
        return;
      }
      const md::MdConfig mc = md::parse_md_config(cfg);
      claim(out);
      md::RunOptions ro;
      ro.out = out;
      ro.resume = !o->resume.empty();
      ro.quiet = o->quiet;
      const auto s = md::run_md(mc, ro);
      print_box_result(s, out);
    };
  });
}

}  // namespace granshock::app
