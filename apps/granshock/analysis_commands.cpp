// SPDX-License-Identifier: MIT
/// @file `granshock profile`, `compare`, `shock` and `streamlines`: thin shells over
/// src/fields/analysis.* and shock.*, reading any fields.h5 (MD, continuum or experiment).
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <tuple>
#include <numbers>
#include <string>

#include "commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "fields/analysis.hpp"
#include "fields/shock.hpp"
#include "md/prism.hpp"
#include "wedge/continuum_run.hpp"
#include "wedge/wedge.hpp"

namespace granshock::app {

namespace {

std::pair<double, double> parse_point(const std::string& s, const char* opt) {
  const auto comma = s.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    return {std::stod(s.substr(0, comma)), std::stod(s.substr(comma + 1))};
  } catch (const std::exception&) {
    throw ConfigError(fmt::format("{}: expected X,Y in sigma (e.g. -40,-20), found '{}'", opt, s));
  }
}

// The wedge a fields file was made for, from the [wedge] table of its stored config (MD or
// continuum runs). Only the geometry keys are read.
std::unique_ptr<md::Prism2D> wedge_of(const std::string& config, const std::string& /*path*/) {
  if (config.empty()) return nullptr;
  try {
    const toml::table t = toml::parse(config);
    const toml::table* w = t["wedge"].as_table();
    if (!w) return nullptr;
    const double H = (*w)["height"].value_or(100.0), a = (*w)["half_angle_deg"].value_or(15.0),
                 x0 = (*w)["apex_x"].value_or(0.0);
    return std::make_unique<md::Prism2D>(md::make_wedge({x0, 0.0}, H, a * std::numbers::pi / 180.0, {}));
  } catch (const toml::parse_error&) {
    return nullptr;
  }
}

}  // namespace

void add_analysis_commands(CLI::App& app, std::function<void()>& run) {
  {  // profile
    struct Opts { std::string in, from, to, cut, config, out; int points = 200; };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("profile", "Sample every field along a segment (bilinear), as CSV");
    c->add_option("fields", o->in, "fields.h5")->required();
    c->add_option("--from", o->from, "start X0,Y0 [sigma from the wedge tip]");
    c->add_option("--to", o->to, "end X1,Y1 [sigma]");
    c->add_option("--cut", o->cut, "a named cut instead of --from/--to: from --config [cuts], or built in "
                                   "(row10 ... row100: horizontal, every 10 sigma below the tip; fig4a: y = -40; "
                                   "fan: 15 sigma below the wedge base)");
    c->add_option("--config", o->config, "TOML file with a [cuts] table: name = [[x0, y0], [x1, y1]]");
    c->add_option("--points", o->points, "number of points (default 200)");
    c->add_option("--out", o->out, "output CSV")->required();
    c->callback([o, &run] {
      run = [o] {
        std::string cfg_text;
        const auto fs = fields::read_fields(o->in, &cfg_text);
        double x0, y0, x1, y1;
        if (!o->cut.empty()) {
          if (!o->from.empty() || !o->to.empty()) throw ConfigError("profile: give --cut or --from/--to, not both");
          const double xl = fs.grid.x0, xr = fs.grid.x0 + fs.grid.nx * fs.grid.dx;
          std::map<std::string, std::array<double, 4>> cuts;
          for (int k = 1; k <= 10; ++k) cuts[fmt::format("row{}", 10 * k)] = {xl, -10.0 * k, xr, -10.0 * k};
          cuts["fig4a"] = {xl, -40, xr, -40};
          if (const auto w = wedge_of(cfg_text, o->in)) {
            const double yb = w->vertices[1].y;
            cuts["fan"] = {xl, yb - 15, xr, yb - 15};
          }
          if (!o->config.empty()) {
            Config cc = Config::load(o->config);
            for (auto& name : std::vector<std::string>{o->cut}) {
              Section s = cc.section("cuts");
              if (s.has(name)) {
                const auto pts = s.get_vec3_list(name, "sigma");  // accepts [x, y, 0] triples
                if (pts.size() != 2) s.fail(name, "two points [[x0, y0, 0], [x1, y1, 0]]", fmt::format("{} points", pts.size()));
                cuts[name] = {pts[0].x, pts[0].y, pts[1].x, pts[1].y};
              }
            }
          }
          const auto it = cuts.find(o->cut);
          if (it == cuts.end()) {
            std::string known;
            for (const auto& [k, v] : cuts) known += (known.empty() ? "" : ", ") + k;
            throw ConfigError(fmt::format("profile --cut '{}': no such cut (known: {})", o->cut, known));
          }
          std::tie(x0, y0, x1, y1) = std::tuple{it->second[0], it->second[1], it->second[2], it->second[3]};
        } else {
          if (o->from.empty() || o->to.empty()) throw ConfigError("profile: give --from X0,Y0 and --to X1,Y1, or --cut NAME");
          std::tie(x0, y0) = parse_point(o->from, "--from");
          std::tie(x1, y1) = parse_point(o->to, "--to");
        }
        write_text_atomic(o->out, fields::profile_csv(fs, x0, y0, x1, y1, o->points));
        fmt::print("granshock profile: {} points from ({}, {}) to ({}, {}); wrote {}\n", o->points, x0, y0, x1,
                   y1, o->out);
      };
    });
  }
  {  // compare
    struct Opts { std::string a, b, region = "all", out; double distance = 5.0, tip = 5.0; };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("compare", "RMS and maximum relative differences of two fields files");
    c->add_option("a", o->a, "reference fields.h5")->required();
    c->add_option("b", o->b, "compared fields.h5")->required();
    c->add_option("--region", o->region, "bulk | tip | all")->check(CLI::IsMember({"bulk", "tip", "all"}));
    c->add_option("--distance", o->distance, "bulk: minimum distance from the wedge surface [sigma]");
    c->add_option("--tip-radius", o->tip, "tip: radius around the tip [sigma]");
    c->add_option("--out", o->out, "compare.json (per-bin differences go to the .h5 beside it)")->required();
    c->callback([o, &run] {
      run = [o] {
        std::string cfg;
        const auto a = fields::read_fields(o->a, &cfg);
        const auto b = fields::read_fields(o->b);
        const auto w = wedge_of(cfg, o->a);
        if (o->region != "all" && !w)
          throw ConfigError(fmt::format("compare --region {}: '{}' does not record a wedge geometry "
                                        "(no wedge config in its 'config' attribute)", o->region, o->a));
        fields::Region region;
        if (o->region == "bulk") {
          const double d = o->distance, tipx = w->vertices[0].x, tipy = w->vertices[0].y;
          region = [w = *w, d, tipx, tipy](double x, double y) {
            return w.signed_distance(x, y) > d && std::hypot(x - tipx, y - tipy) > 2 * d;
          };
        } else if (o->region == "tip") {
          const double r = o->tip, tipx = w->vertices[0].x, tipy = w->vertices[0].y;
          region = [w = *w, r, tipx, tipy](double x, double y) {
            return w.signed_distance(x, y) > 0 && std::hypot(x - tipx, y - tipy) < r;
          };
        }
        const auto cmp = fields::compare(a, b, region);
        nlohmann::ordered_json j;
        j["a"] = o->a;
        j["b"] = o->b;
        j["region"] = o->region;
        j["definitions"] = "rms_relative = |B-A|_2 / |A|_2, max_relative = max|B-A| / max|A| over the region's bins; "
                           "significant_fraction: share of bins with |B-A| > 2 sqrt(se_A^2 + se_B^2)";
        for (const auto& f : cmp.fields)
          j["fields"][f.name] = {{"rms_relative", f.rms_relative}, {"max_relative", f.max_relative}, {"bins", f.bins},
                                 {"significant_fraction", std::isfinite(f.significant_fraction) ? nlohmann::json(f.significant_fraction) : nlohmann::json()}};
        std::filesystem::path h5p(o->out);
        h5p.replace_extension(".h5");
        {
          AtomicPath ap(h5p);
          {
            h5::File f(ap.str(), h5::File::Mode::truncate);
            std::vector<double> x(cmp.grid.nx), y(cmp.grid.ny);
            for (int i = 0; i < cmp.grid.nx; ++i) x[i] = cmp.grid.xc(i);
            for (int k = 0; k < cmp.grid.ny; ++k) y[k] = cmp.grid.yc(k);
            f.write("x", x, 1, "sigma");
            f.write("y", y, 1, "sigma");
            for (const auto& fd : cmp.fields) f.write(fd.name + "_difference", fd.difference, static_cast<std::size_t>(cmp.grid.nx));
            f.attr("/", "format", "granshock-compare-1");
          }
          ap.commit();
        }
        j["difference_maps"] = h5p.string();
        write_text_atomic(o->out, j.dump(2) + "\n");
        for (const auto& f : cmp.fields)
          if (f.name == "ux" || f.name == "volume_fraction" || f.name == "T")
            fmt::print("{:>16}: rms {:.4f}, max {:.4f} relative over {} bins\n", f.name, f.rms_relative,
                       f.max_relative, f.bins);
        fmt::print("granshock compare: wrote {}\n", o->out);
      };
    });
  }
  {  // shock
    struct Opts { std::string in, out; double y0 = -70, y1 = -20, gamma = 5.0 / 3.0; };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("shock", "Shock fronts, angles, jumps and expansion fans of wedge fields");
    c->add_option("fields", o->in, "fields.h5 of a wedge run")->required();
    c->add_option("--rows", o->y0, "lowest row used for the fit [sigma, below the tip]");
    c->add_option("--out", o->out, "shock.json")->required();
    c->callback([o, &run] {
      run = [o] {
        std::string cfg;
        const auto fs = fields::read_fields(o->in, &cfg);
        const auto w = wedge_of(cfg, o->in);
        if (!w) throw IoError(fmt::format("'{}': no wedge geometry recorded in its 'config' attribute", o->in));
        const double tipx = w->vertices[0].x, tipy = w->vertices[0].y;
        const double H = tipy - w->vertices[1].y;
        const double theta = std::atan((w->vertices[2].x - tipx) / H);
        const double y0 = std::max(o->y0, -0.7 * H), y1 = std::min(o->y1, -0.2 * H);
        const char* mach = fs.find("mach_ideal") ? "mach_ideal" : "mach";
        const auto right = fields::locate_shock(fs, mach, tipx, y0, y1, +1);
        const auto left = fields::locate_shock(fs, mach, tipx, y0, y1, -1);
        // stand-off: along the centreline from above, where T first exceeds twice its value 15 sigma up
        const fields::Field* T = fs.find("T") ? fs.find("T") : fs.find("T_inplane");
        const double T_up = fields::sample(fs, *T, tipx, tipy + 15);
        double standoff = std::nan("");
        for (double y = tipy + 15; y > tipy; y -= 0.1)
          if (fields::sample(fs, *T, tipx, y) > 2 * T_up) { standoff = y - tipy; break; }
        // expansion fans: below each base corner compared with the layer on the face above it
        auto box = [&](const char* name, double xa, double xb, double ya, double yb) {
          const fields::Field* f = fs.find(name);
          double s = 0; int n = 0;
          for (int j = 0; j < fs.grid.ny; ++j)
            for (int i = 0; i < fs.grid.nx; ++i) {
              const double x = fs.grid.xc(i), y = fs.grid.yc(j);
              const double v = f->value[static_cast<std::size_t>(j) * fs.grid.nx + i];
              if (x >= xa && x <= xb && y >= ya && y <= yb && std::isfinite(v)) s += v, ++n;
            }
          return n ? s / n : std::nan("");
        };
        const double yb = tipy - H, hb = w->vertices[2].x - tipx;
        nlohmann::ordered_json fan;
        bool fan_found = true;
        for (int side : {-1, 1}) {
          auto rng = [&](double a, double b) { return std::pair{std::min(tipx + side * a, tipx + side * b), std::max(tipx + side * a, tipx + side * b)}; };
          const auto [fa, fb] = rng(hb - 5, hb + 3);
          const auto [ga, gb] = rng(hb, hb + 10);
          const double nu_face = box("volume_fraction", fa, fb, yb + 5, yb + 15), nu_fan = box("volume_fraction", ga, gb, yb - 25, yb - 10);
          const double m_face = box(mach, fa, fb, yb + 5, yb + 15), m_fan = box(mach, ga, gb, yb - 25, yb - 10);
          const bool found = nu_fan < 0.75 * nu_face && m_fan > 1.3 * m_face;
          fan_found = fan_found && found;
          // Angular extent: ux sampled on an arc of radius 10 sigma around the corner, angle psi
          // from the downward vertical (positive away from the wedge). The fan spans the angles
          // where ux falls from 90 % to 10 % of its drop between the face flow and the turned flow.
          const fields::Field* ux = fs.find("ux");
          const double cx = tipx + side * hb, rad = 10.0;
          std::vector<std::pair<double, double>> arc;
          for (double psi = 60; psi >= -60; psi -= 1.0) {
            const double a = psi * std::numbers::pi / 180.0;
            const double v = fields::sample(fs, *ux, cx + side * rad * std::sin(a), yb - rad * std::cos(a));
            if (std::isfinite(v)) arc.emplace_back(psi, side * v);
          }
          double extent = std::nan(""), psi_hi = std::nan(""), psi_lo = std::nan("");
          if (arc.size() > 10) {
            // start at the face layer (largest ux, behind the shock), then go inward
            std::size_t kmax = 0;
            for (std::size_t k = 0; k < arc.size(); ++k)
              if (arc[k].second > arc[kmax].second) kmax = k;
            const double u1 = arc[kmax].second;
            double u2 = u1;
            for (std::size_t k = kmax; k < arc.size(); ++k) u2 = std::min(u2, arc[k].second);
            for (std::size_t k = kmax; k < arc.size(); ++k) {
              if (std::isnan(psi_hi) && arc[k].second < u1 - 0.1 * (u1 - u2)) psi_hi = arc[k].first;
              if (std::isnan(psi_lo) && arc[k].second < u1 - 0.9 * (u1 - u2)) psi_lo = arc[k].first;
            }
            extent = psi_hi - psi_lo;
          }
          fan[side < 0 ? "left" : "right"] = {{"density_ratio", nu_fan / nu_face}, {"mach_ratio", m_fan / m_face},
                                               {"angular_extent_deg", extent}, {"from_deg", psi_hi}, {"to_deg", psi_lo},
                                               {"found", found}};
        }
        const double m_up = 0.5 * (right.mach_upstream + left.mach_upstream);
        const double deg = 180.0 / std::numbers::pi;
        nlohmann::ordered_json j;
        j["fields"] = o->in;
        j["wedge_half_angle_deg"] = theta * deg;
        j["rows_sigma"] = {y0, y1};
        j["angle_left_deg"] = left.angle * deg;
        j["angle_right_deg"] = right.angle * deg;
        j["fit_rms_sigma"] = {left.rms, right.rms};
        j["standoff_sigma"] = standoff;
        j["mach_upstream"] = m_up;
        j["mach_definition"] = mach;
        j["density_ratio"] = 0.5 * (left.density_ratio + right.density_ratio);
        j["temperature_ratio"] = 0.5 * (left.temperature_ratio + right.temperature_ratio);
        j["speed_ratio"] = 0.5 * (left.speed_ratio + right.speed_ratio);
        j["mach_ratio"] = 0.5 * (left.mach_ratio + right.mach_ratio);
        j["ideal_gas_angle_deg"] = fields::oblique_shock_beta(m_up, theta, o->gamma) * deg;
        j["ideal_gas_detachment_deg"] = fields::detachment_angle(m_up, o->gamma) * deg;
        j["fan_found"] = fan_found;
        j["fan_definition"] = "angles from the downward vertical, positive away from the wedge, on an arc of 10 sigma "
                              "around each base corner; starting in the face layer (largest ux), extent = where ux falls from 90 % to 10 % "
                              "of its drop toward the wake";
        j["fans"] = fan;
        auto clean = [](auto& self, nlohmann::ordered_json& x) -> void {
          if (x.is_number_float() && !std::isfinite(x.get<double>())) x = nullptr;
          if (x.is_structured()) for (auto& v : x) self(self, v);
        };
        clean(clean, j);
        write_text_atomic(o->out, j.dump(2) + "\n");
        fmt::print("granshock shock: angles {:.2f} / {:.2f} deg (ideal gas {:.2f} at M = {:.2f}), density x{:.2f}, "
                   "T x{:.2f}, fans {}; wrote {}\n", left.angle * deg, right.angle * deg,
                   fields::oblique_shock_beta(m_up, theta, o->gamma) * deg, m_up,
                   j["density_ratio"].is_number() ? j["density_ratio"].get<double>() : std::nan(""),
                   j["temperature_ratio"].is_number() ? j["temperature_ratio"].get<double>() : std::nan(""),
                   fan_found ? "found" : "not found", o->out);
      };
    });
  }
  {  // streamlines
    struct Opts { std::string in, out; int count = 24; double step = 0.25; };
    auto o = std::make_shared<Opts>();
    auto* c = app.add_subcommand("streamlines", "Streamlines (RK4) seeded across the top row, as CSV");
    c->add_option("fields", o->in, "fields.h5")->required();
    c->add_option("--count", o->count, "number of streamlines (default 24)");
    c->add_option("--step", o->step, "arc-length step [sigma] (default 0.25)");
    c->add_option("--out", o->out, "streamlines.csv")->required();
    c->callback([o, &run] {
      run = [o] {
        const auto fs = fields::read_fields(o->in);
        const auto& g = fs.grid;
        std::string csv = "# streamlines through (ux, uy); x, y in sigma\nline,x,y\n";
        for (int k = 0; k < o->count; ++k) {
          const double x = g.x0 + (k + 0.5) * g.nx * g.dx / o->count, y = g.yc(g.ny - 2);
          for (const auto& [px, py] : fields::streamline(fs, x, y, o->step, 100000))
            csv += fmt::format("{},{:.6g},{:.6g}\n", k, px, py);
        }
        write_text_atomic(o->out, csv);
        fmt::print("granshock streamlines: {} lines; wrote {}\n", o->count, o->out);
      };
    });
  }
}

}  // namespace granshock::app

namespace granshock::app {

void add_continuum_command(CLI::App& app, std::function<void()>& run) {
  struct Opts { std::string config, out; std::vector<std::string> sets; bool quiet = false; };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("continuum", "Jenkins-Richman granular Navier-Stokes on the wedge, to steady state");
  c->add_option("config", o->config, "TOML config (configs/paper/continuum.toml, configs/continuum/*.toml)")->required();
  c->add_option("--set", o->sets, "Override a config key: section.key=value (repeatable)");
  c->add_option("--out", o->out, "Output directory")->required();
  c->add_flag("--quiet", o->quiet, "No progress line");
  c->callback([o, &run] {
    run = [o] {
      Config cfg = Config::load(o->config, o->sets);
      if (!wedge::is_continuum_config(cfg))
        throw ConfigError(fmt::format("{}: a continuum config needs a [continuum] table", o->config));
      const auto s = wedge::run_continuum(cfg, o->out, o->quiet);
      fmt::print("granshock continuum: {} after {} steps ({:.3g} s of flow), residual {:.2e}, {:.3g} cell-updates/s, "
                 "{} positivity fallbacks; wrote {}/fields.h5\n",
                 s["steady"].get<bool>() ? "steady" : "NOT steady", s["steps"].get<std::uint64_t>(),
                 s["time_final_s"].get<double>(), s["final_residual"].is_number() ? s["final_residual"].get<double>() : NAN,
                 s["cell_updates_per_second"].get<double>(), s["positivity_fallbacks"].get<std::uint64_t>(), o->out);
    };
  });
}

void add_figures_command(CLI::App& app, std::function<void()>& run) {
  struct Opts { std::vector<std::string> runs; std::string out; };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("figures", "Draw the paper's figure set from run directories (Python/matplotlib)");
  c->add_option("runs", o->runs, "run directories with fields.h5 (the first is the main run)")->required();
  c->add_option("--out", o->out, "figure directory")->required();
  c->callback([o, &run] {
    run = [o] {
      std::string cmd = std::string("/usr/bin/python3 '") + GRANSHOCK_PYTHON_DIR + "/granshock/figures.py'";
      for (const auto& r : o->runs) {
        if (r.find('\'') != std::string::npos) throw ConfigError(fmt::format("figures: unsupported path '{}'", r));
        cmd += " '" + r + "'";
      }
      cmd += " --out '" + o->out + "'";
      const int rc = std::system(cmd.c_str());
      if (rc != 0) throw IoError(fmt::format("figures: the figure script failed (exit {}): {}", rc, cmd));
    };
  });
}

}  // namespace granshock::app
