// SPDX-License-Identifier: MIT
/// @file Wedge-flow analysis (see analysis.hpp).
#include "analysis/wedge_analysis.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <algorithm>
#include <map>
#include <cmath>
#include <numbers>
#include <utility>
#include <tuple>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/io.hpp"
#include "core/json.hpp"
#include "fields/shock.hpp"

namespace granshock::wedge {

std::unique_ptr<md::Prism2D> wedge_of_config(const std::string& config) {
  if (config.empty()) return nullptr;
  try {
    const toml::table t = toml::parse(config);
    const toml::table* w = t["wedge"].as_table();
    if (!w) return nullptr;
    const double H = (*w)["height"].value_or(100.0), a = (*w)["half_angle_deg"].value_or(15.0),
                 x0 = (*w)["apex_x"].value_or(0.0);
    return std::make_unique<md::Prism2D>(
        md::make_wedge({x0, 0.0}, H, a * std::numbers::pi / 180.0, {}));
  } catch (const toml::parse_error&) {
    return nullptr;
  }
}

std::unique_ptr<md::Prism2D> wedge_given_or_recorded(const std::vector<double>& v,
                                                     const std::string& config,
                                                     const std::string& option) {
  if (v.empty()) return wedge_of_config(config);
  if (v.size() != 3 ||
      !std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }) || !(v[0] > 0) ||
      !(v[1] > 0.5 && v[1] < 80))
    throw ConfigError(
        fmt::format("{}: expected {}, found {}", option, kWedgeExpected, fmt::join(v, ",")));
  return std::make_unique<md::Prism2D>(
      md::make_wedge({v[2], 0.0}, v[0], v[1] * std::numbers::pi / 180.0, {}));
}

fields::Region region(const md::Prism2D& w, const std::string& name, double d, double r) {
  const double tipx = w.vertices[0].x, tipy = w.vertices[0].y;
  if (name == "bulk")
    return [w, d, tipx, tipy](double x, double y) {
      return w.signed_distance(x, y) > d && std::hypot(x - tipx, y - tipy) > 2 * d;
    };
  if (name == "tip")
    return [w, r, tipx, tipy](double x, double y) {
      return w.signed_distance(x, y) > 0 && std::hypot(x - tipx, y - tipy) < r;
    };
  if (name == "window")  // the paper's Fig. 2 window, relative to the tip, and the bulk inside it
    return [w, d, tipx, tipy](double x, double y) {
      const double dx = x - tipx, dy = y - tipy;
      return std::abs(dx) <= 65 && dy >= -94 && dy <= 10 && w.signed_distance(x, y) > d &&
             std::hypot(dx, dy) > 2 * d;
    };
  if (name != "all")
    throw ConfigError(
        fmt::format("comparison region '{}': expected all, bulk, tip or window", name));
  return {};
}

std::vector<FlowPart> flow_parts(const md::Prism2D& w, double angle_left_deg,
                                 double angle_right_deg, double band, double tip_radius) {
  const double tipx = w.vertices[0].x, tipy = w.vertices[0].y, base = w.vertices[1].y;
  std::vector<FlowPart> parts;
  parts.push_back(
      {"tip", [=](double x, double y) { return std::hypot(x - tipx, y - tipy) < tip_radius; }});
  if (!std::isfinite(angle_left_deg) || !std::isfinite(angle_right_deg)) return parts;
  const double bl = angle_left_deg * std::numbers::pi / 180.0,
               br = angle_right_deg * std::numbers::pi / 180.0;
  // signed distance from the front on the point's side: > 0 outside (upstream), < 0 inside
  auto front = [=](double x, double y) {
    const double dx = x - tipx, dy = y - tipy, b = dx < 0 ? bl : br;
    return std::abs(dx) * std::cos(b) + dy * std::sin(b);
  };
  parts.push_back({"shock_band", [=](double x, double y) {
                     return y < tipy && y > base && std::abs(front(x, y)) <= band;
                   }});
  parts.push_back(
      {"post_shock", [=](double x, double y) { return y < tipy && y > base && front(x, y) < 0; }});
  // upstream of the fronts (or above the tip), split at 30 sigma from them: the near part holds
  // the continuum's preheated precursor, the far part the undisturbed stream
  parts.push_back({"upstream_4_30", [=](double x, double y) {
                     return (y >= tipy || front(x, y) > 0) && front(x, y) <= 30.0;
                   }});
  parts.push_back({"far_upstream", [=](double x, double y) {
                     return (y >= tipy || front(x, y) > 0) && front(x, y) > 30.0;
                   }});
  return parts;
}

std::vector<FlowPart> flow_parts(const fields::FieldSet& reference, const md::Prism2D& w) {
  const auto sh = analyse_shock(reference, w);
  auto ang = [&](const char* k) { return sh[k].is_number() ? sh[k].get<double>() : std::nan(""); };
  return flow_parts(w, ang("angle_left_deg"), ang("angle_right_deg"));
}

const char* const kComparisonDefinitions =
    "A: reference (first file), B: compared; where the grids differ the finer file is "
    "conservatively coarse-grained "
    "onto the coarser grid (area weights for volume fraction and pressures, mass weights for "
    "velocities and "
    "temperatures). Over the region's bins finite and sampled in both: rms_relative = |B-A|_2 / "
    "|A|_2; max_relative = "
    "max|B-A| / max|A|; significant_fraction = share of bins with |B-A| > 2 sqrt(se_A^2 + se_B^2); "
    "noise_floor = "
    "sqrt(Sum(se_A^2 + se_B^2) / Sum A^2), the rms_relative that the block standard errors alone "
    "would give; "
    "speed_normalised (ux, uy) = |B-A|_2 / |u_A|_2 with |u_A| the local flow speed of A; "
    "squared_difference_share = "
    "the part's share of Sum (B-A)^2 (parts: tip within 20 sigma of the tip, shock_band within 4 "
    "sigma of A's fitted "
    "fronts, post_shock between the fronts and the wedge, upstream_4_30 outside the band and "
    "within "
    "30 sigma of the fronts (or their extension above the tip), far_upstream beyond 30 sigma, "
    "other: the rest).";

nlohmann::ordered_json comparison_json(const fields::Comparison& c,
                                       const std::vector<FlowPart>& parts) {
  nlohmann::ordered_json j;
  std::vector<fields::Region> regions;
  for (const auto& p : parts) regions.push_back(p.region);
  auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
  };
  for (const auto& f : c.fields) {
    nlohmann::ordered_json o = {{"rms_relative", num(f.rms_relative)},
                                {"max_relative", num(f.max_relative)},
                                {"bins", f.bins},
                                {"significant_fraction", num(f.significant_fraction)},
                                {"noise_floor", num(f.noise_floor)}};
    if (f.name == "ux" || f.name == "uy" || f.name == "uz")
      o["speed_normalised"] = num(f.speed_normalised);
    if (!parts.empty()) {
      const auto sh = fields::squared_difference_shares(f, c.grid, regions);
      for (std::size_t k = 0; k < parts.size(); ++k)
        o["squared_difference_share"][parts[k].name] = num(sh[k]);
      o["squared_difference_share"]["other"] = num(sh.back());
    }
    j[f.name] = o;
  }
  return j;
}

fields::Region below_knudsen(const fields::Region& base, const fields::FieldSet& a,
                             const fields::FieldSet& b, double kn_max) {
  std::vector<std::pair<const fields::FieldSet*, const fields::Field*>> kn;
  for (const auto* s : {&a, &b})
    for (const char* n : {"kn_gradient", "kn_strain"})
      if (const auto* f = s->find(n)) kn.push_back({s, f});
  return [base, kn, kn_max](double x, double y) {
    if (base && !base(x, y)) return false;
    for (const auto& [s, f] : kn) {
      const int i = static_cast<int>(std::floor((x - s->grid.x0) / s->grid.dx));
      const int j = static_cast<int>(std::floor((y - s->grid.y0) / s->grid.dy));
      if (i < 0 || j < 0 || i >= s->grid.nx || j >= s->grid.ny) return false;
      if (!(f->value[static_cast<std::size_t>(j) * s->grid.nx + i] < kn_max)) return false;
    }
    return true;
  };
}

double max_abs_ux_on_row(const fields::FieldSet& fs, double y, int points) {
  const fields::Field* ux = fs.find("ux");
  if (!ux) return std::nan("");
  const double xl = fs.grid.x0 + 0.5 * fs.grid.dx,
               xr = fs.grid.x0 + (fs.grid.nx - 0.5) * fs.grid.dx;
  double m = std::nan("");
  for (int k = 0; k < points; ++k) {
    const double v = fields::sample(fs, *ux, xl + (xr - xl) * k / (points - 1), y);
    if (std::isfinite(v) && !(std::abs(v) <= m)) m = std::abs(v);
  }
  return m;
}

namespace {

// mean of a field over a box and its standard error (bins taken as independent); NaN where the
// field is missing or the box empty
std::pair<double, double> box_mean(const fields::FieldSet& fs, const char* name, double xa,
                                   double xb, double ya, double yb) {
  const fields::Field* f = fs.find(name);
  if (!f) return std::pair{std::nan(""), std::nan("")};
  double s = 0, se2 = 0;
  int n = 0;
  for (int j = 0; j < fs.grid.ny; ++j)
    for (int i = 0; i < fs.grid.nx; ++i) {
      const double x = fs.grid.xc(i), y = fs.grid.yc(j);
      const std::size_t k = static_cast<std::size_t>(j) * fs.grid.nx + i;
      const double v = f->value[k];
      if (x >= xa && x <= xb && y >= ya && y <= yb && std::isfinite(v)) {
        s += v, ++n;
        if (!f->stderr_.empty() && std::isfinite(f->stderr_[k]))
          se2 += f->stderr_[k] * f->stderr_[k];
      }
    }
  // mean over the box and its standard error (bins taken as independent)
  return n ? std::pair{s / n, std::sqrt(se2) / n} : std::pair{std::nan(""), std::nan("")};
}

// the expansion fan below one base corner (side -1: left, +1: right) against the face layer above
// it; `found` as the summary's fan_definition says
nlohmann::ordered_json fan_at(const fields::FieldSet& fs, const char* mach, double tipx, double yb,
                              double hb, int side, bool& found) {
  auto box = [&](const char* name, double xa, double xb, double ya, double yb_) {
    return box_mean(fs, name, xa, xb, ya, yb_);
  };
  auto rng = [&](double a, double b) {
    return std::pair{std::min(tipx + side * a, tipx + side * b),
                     std::max(tipx + side * a, tipx + side * b)};
  };
  const auto [fa, fb] = rng(hb - 5, hb + 3);
  const auto [ga, gb] = rng(hb, hb + 10);
  const auto [nu_face, se_nu_face] = box("volume_fraction", fa, fb, yb + 5, yb + 15);
  const auto [nu_fan, se_nu_fan] = box("volume_fraction", ga, gb, yb - 25, yb - 10);
  const auto [m_face, se_m_face] = box(mach, fa, fb, yb + 5, yb + 15);
  const auto [m_fan, se_m_fan] = box(mach, ga, gb, yb - 25, yb - 10);
  // A fan: density lower and Mach number higher by at least 10 % each, and each change larger
  // than 3 combined standard errors of the box means (so that noise cannot make one).
  found = nu_fan < 0.9 * nu_face && m_fan > 1.1 * m_face &&
          nu_face - nu_fan > 3 * std::hypot(se_nu_face, se_nu_fan) &&
          m_fan - m_face > 3 * std::hypot(se_m_face, se_m_fan);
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
  return {{"density_ratio", nu_fan / nu_face},
          {"mach_ratio", m_fan / m_face},
          {"density_change_sigmas", (nu_face - nu_fan) / std::hypot(se_nu_face, se_nu_fan)},
          {"mach_change_sigmas", (m_fan - m_face) / std::hypot(se_m_face, se_m_fan)},
          {"angular_extent_deg", extent},
          {"from_deg", psi_hi},
          {"to_deg", psi_lo},
          {"found", found}};
}

// |u| / sqrt(T) is a number only when T is in the square of u's units ("m/s" and "m^2/s^2")
void require_velocity_squared(const fields::Field& ux, const fields::Field& uy,
                              const fields::Field& T) {
  const auto slash = ux.units.find('/');
  const std::string squared = slash == std::string::npos ? ux.units + "^2"
                                                         : ux.units.substr(0, slash) + "^2/" +
                                                               ux.units.substr(slash + 1) + "^2";
  if (uy.units != ux.units || T.units != squared)
    throw IoError(fmt::format(
        "shock analysis: a Mach number needs '{}' in the square of the velocity's units: ux is "
        "in '{}', uy in '{}', so '{}' was expected, found '{}'",
        T.name, ux.units, uy.units, squared, T.units));
}

}  // namespace

nlohmann::ordered_json analyse_shock(const fields::FieldSet& fs_in, const md::Prism2D& w,
                                     double y0_in, double y1_in, double gamma) {
  for (const char* need : {"ux", "uy", "volume_fraction"})
    if (!fs_in.find(need))
      throw IoError(
          fmt::format("shock analysis: the fields lack '{}' (needed to locate the fronts)", need));
  // a Mach number: the file's, or the ideal-gas one |u| / sqrt(5/3 T) from the temperature (T, or
  // for in-plane data, whose camera frames lack the 3-D T, T_inplane), labelled as such
  fields::FieldSet derived;
  std::string mach_from;
  if (!fs_in.find("mach_ideal") && !fs_in.find("mach")) {
    const fields::Field *ux = fs_in.find("ux"), *uy = fs_in.find("uy");
    const fields::Field* Tf = fs_in.find("T") ? fs_in.find("T") : fs_in.find("T_inplane");
    if (!Tf)
      throw IoError(
          "shock analysis: the fields have no Mach number ('mach') and no temperature ('T' or "
          "'T_inplane') to make one from");
    require_velocity_squared(*ux, *uy, *Tf);
    derived = fs_in;
    fields::Field m{"mach_ideal", "1", std::vector<double>(fs_in.grid.size()), {}};
    for (std::size_t k = 0; k < m.value.size(); ++k)
      m.value[k] = std::hypot(ux->value[k], uy->value[k]) / std::sqrt(5.0 / 3.0 * Tf->value[k]);
    derived.fields.push_back(std::move(m));
    mach_from = fmt::format("mach_ideal from {} (no Mach number in the file)", Tf->name);
  }
  const fields::FieldSet& fs = mach_from.empty() ? fs_in : derived;
  const double tipx = w.vertices[0].x, tipy = w.vertices[0].y;
  const double H = tipy - w.vertices[1].y;
  const double theta = std::atan((w.vertices[2].x - tipx) / H);
  const double y0 = std::max(y0_in, -0.7 * H), y1 = std::min(y1_in, -0.2 * H);
  const char* mach = fs.find("mach_ideal") ? "mach_ideal" : "mach";
  const auto right = fields::locate_shock(fs, mach, tipx, y0, y1, +1);
  const auto left = fields::locate_shock(fs, mach, tipx, y0, y1, -1);
  // stand-off: along the centreline from above, where T first exceeds twice its value 15 sigma up
  const fields::Field* T = fs.find("T") ? fs.find("T") : fs.find("T_inplane");
  double standoff = std::nan("");
  if (T) {
    const double T_up = fields::sample(fs, *T, tipx, tipy + 15);
    for (double y = tipy + 15; y > tipy; y -= 0.1)
      if (fields::sample(fs, *T, tipx, y) > 2 * T_up) {
        standoff = y - tipy;
        break;
      }
  }
  // expansion fans: below each base corner compared with the layer on the face above it
  const double yb = tipy - H, hb = w.vertices[2].x - tipx;
  nlohmann::ordered_json fan;
  bool fan_found = true;
  for (int side : {-1, 1}) {
    bool found = false;
    fan[side < 0 ? "left" : "right"] = fan_at(fs, mach, tipx, yb, hb, side, found);
    fan_found = fan_found && found;
  }
  const double m_up = 0.5 * (right.mach_upstream + left.mach_upstream);
  const double deg = 180.0 / std::numbers::pi;
  nlohmann::ordered_json j;
  j["wedge_half_angle_deg"] = theta * deg;
  j["rows_sigma"] = {y0, y1};
  j["angle_left_deg"] = left.angle * deg;
  j["angle_right_deg"] = right.angle * deg;
  j["fit_rms_sigma"] = {left.rms, right.rms};
  j["standoff_sigma"] = standoff;
  j["mach_upstream"] = m_up;
  j["mach_definition"] = mach_from.empty() ? std::string(mach) : mach_from;
  j["density_ratio"] = 0.5 * (left.density_ratio + right.density_ratio);
  j["temperature_ratio"] = 0.5 * (left.temperature_ratio + right.temperature_ratio);
  j["speed_ratio"] = 0.5 * (left.speed_ratio + right.speed_ratio);
  j["mach_ratio"] = 0.5 * (left.mach_ratio + right.mach_ratio);
  j["ideal_gas_angle_deg"] = fields::oblique_shock_beta(m_up, theta, gamma) * deg;
  j["ideal_gas_detachment_deg"] = fields::detachment_angle(m_up, gamma) * deg;
  j["fan_found"] = fan_found;
  j["fan_definition"] =
      "found: mean volume fraction 10-25 sigma below a base corner at least 10 % lower, and Mach "
      "number at least 10 % higher, than in the face layer 5-15 sigma above it, each change larger "
      "than 3 standard errors of the box means. Extent: angles from the downward vertical, "
      "positive away from the wedge, on an arc of 10 sigma "
      "around each base corner; starting in the face layer (largest ux), extent = where ux falls "
      "from 90 % to 10 % "
      "of its drop toward the wake";
  j["fans"] = fan;
  null_non_finite(j);
  return j;
}

double free_stream_acceleration(const fields::FieldSet& fs, double apex_x, double width,
                                double inlet_height, double sigma_m) {
  const fields::Field* uy = fs.find("uy");
  if (!uy) return std::nan("");
  const auto& g = fs.grid;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, nfit = 0;
  for (int j = 0; j < g.ny; ++j) {
    const double y = g.yc(j);
    if (y < 4.0 || y > inlet_height - 4.0) continue;
    double sum = 0, w = 0;
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      const double ax = std::abs(g.xc(i) - apex_x);
      if (ax > 0.5 * width || ax < 0.25 * width || !std::isfinite(uy->value[k]) ||
          !(fs.count[k] > 0))
        continue;
      sum += uy->value[k] * fs.count[k];
      w += fs.count[k];
    }
    if (!(w > 0)) continue;
    const double v = sum / w, ym = y * sigma_m;
    sx += ym;
    sy += v * v;
    sxx += ym * ym;
    sxy += ym * v * v;
    nfit += 1;
  }
  if (nfit <= 2) return std::nan("");
  return -0.5 * (nfit * sxy - sx * sy) / (nfit * sxx - sx * sx);
}

Cut named_cut(const fields::FieldSet& fs, const md::Prism2D* w, const std::string& name,
              const std::string& cuts_toml) {
  if (!cuts_toml.empty()) {
    Config cc = Config::load(cuts_toml);
    Section s = cc.section("cuts");
    if (s.has(name)) {
      const auto pts = s.get_vec3_list(name, "sigma");  // accepts [x, y, 0] triples
      if (pts.size() != 2)
        s.fail(name, "two points [[x0, y0, 0], [x1, y1, 0]]", fmt::format("{} points", pts.size()));
      return {pts[0].x, pts[0].y, pts[1].x, pts[1].y};
    }
  }
  const double xl = fs.grid.x0, xr = fs.grid.x0 + fs.grid.nx * fs.grid.dx;
  std::map<std::string, Cut> cuts;
  for (int k = 1; k <= 10; ++k) cuts[fmt::format("row{}", 10 * k)] = {xl, -10.0 * k, xr, -10.0 * k};
  cuts["fig4a"] = {xl, -40, xr, -40};
  if (w) {
    const double yb = w->vertices[1].y;
    cuts["fan"] = {xl, yb - 15, xr, yb - 15};
  }
  const auto it = cuts.find(name);
  if (it == cuts.end()) {
    std::string known;
    for (const auto& [k, v] : cuts) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(fmt::format("profile --cut '{}': no such cut (known: {})", name, known));
  }
  return it->second;
}

namespace {
// x, y and one FIELD_difference dataset per field, written atomically
void write_difference_maps(const fields::Comparison& cmp, const std::string& path) {
  AtomicPath ap(path);
  {
    h5::File f(ap.str(), h5::File::Mode::truncate);
    std::vector<double> x(cmp.grid.nx), y(cmp.grid.ny);
    for (int i = 0; i < cmp.grid.nx; ++i) x[i] = cmp.grid.xc(i);
    for (int k = 0; k < cmp.grid.ny; ++k) y[k] = cmp.grid.yc(k);
    f.write("x", x, 1, "sigma");
    f.write("y", y, 1, "sigma");
    for (const auto& fd : cmp.fields)
      f.write(fd.name + "_difference", fd.difference, static_cast<std::size_t>(cmp.grid.nx));
    f.attr("/", "format", "granshock-compare-1");
    f.close();  // checked: a failed final write is an error, not a rename
  }
  ap.commit();
}
}  // namespace

nlohmann::ordered_json shock_report(const std::string& path, const fields::FieldSet& fs,
                                    const md::Prism2D* w, double y0, double y1, double gamma) {
  if (!w)
    throw IoError(
        fmt::format("'{}': no wedge geometry recorded in its 'config' attribute; give --wedge "
                    "HEIGHT,HALF_ANGLE_DEG,APEX_X (Python: wedge=(H, angle, apex_x))",
                    path));
  // the fitted rows must exist (--rows 1e9 gave all-NaN fits and exit 0)
  const double grid_y0 = fs.grid.y0, grid_y1 = fs.grid.y0 + fs.grid.ny * fs.grid.dy;
  if (!std::isfinite(y0) || !(std::max(y0, grid_y0) < std::min(y1, grid_y1)))
    throw ConfigError(
        fmt::format("--rows (rows): expected a row below {:.4g} sigma that leaves some of the "
                    "grid's rows (from {:.4g} sigma) to fit, found {}",
                    std::min(y1, grid_y1), grid_y0, y0));
  nlohmann::ordered_json j;
  j["fields"] = path;
  j.update(analyse_shock(fs, *w, y0, y1, gamma));
  return j;
}

CompareResult compare_files(const CompareRequest& req, const md::Prism2D* w,
                            const fields::FieldSet& a, const fields::FieldSet& b) {
  // the CLI's options and the Python arguments both arrive here: checked once, named as both
  for (const auto& [name, v, lo] : {std::tuple{"--kn-max (kn_max)", req.kn_max, 0.0},
                                    std::tuple{"--distance (distance)", req.distance, 0.0},
                                    std::tuple{"--tip-radius (tip_radius)", req.tip_radius, 0.0}})
    if (!std::isfinite(v) || v < lo)
      throw ConfigError(
          fmt::format("compare {}: expected a finite number >= {:g}, found {:g}", name, lo, v));
  if (req.region != "all" && !w)
    throw ConfigError(
        fmt::format("compare --region {}: '{}' does not record a wedge geometry "
                    "(no wedge config in its 'config' attribute); give --wedge H,ANGLE,APEX_X",
                    req.region, req.a));
  fields::Region reg = w ? region(*w, req.region, req.distance, req.tip_radius) : fields::Region{};
  if (req.kn_max > 0) {
    for (const auto* f : {&a, &b})
      if (!f->find("kn_strain"))
        throw IoError(
            fmt::format("compare --kn-max: '{}' has no Knudsen fields (kn_strain); written before "
                        "granshock 0.2? rerun it",
                        f == &a ? req.a : req.b));
    reg = below_knudsen(reg, a, b, req.kn_max);
  }
  CompareResult r{fields::compare(a, b, reg), {}};
  const fields::Comparison& cmp = r.comparison;
  // where the squared difference lives: parts of the flow around the reference's shock
  const std::vector<FlowPart> parts = w ? flow_parts(a, *w) : std::vector<FlowPart>{};
  nlohmann::ordered_json& j = r.report;
  j["a"] = req.a;
  j["b"] = req.b;
  j["region"] = req.region;
  j["kn_max"] = req.kn_max > 0 ? nlohmann::ordered_json(req.kn_max) : nlohmann::ordered_json();
  j["grid"] = {
      {"dx_sigma", cmp.grid.dx},
      {"dy_sigma", cmp.grid.dy},
      {"nx", cmp.grid.nx},
      {"ny", cmp.grid.ny},
      {"coarse_grained", cmp.coarse_grained.empty() ? "none (same grid)" : cmp.coarse_grained}};
  j["definitions"] = kComparisonDefinitions;
  if (w)
    j["parts"] =
        "tip, shock_band, post_shock, upstream_4_30, far_upstream around the fronts fitted on the "
        "first file "
        "(see definitions)";
  j["fields"] = comparison_json(cmp, parts);
  if (!req.difference_maps.empty()) {
    write_difference_maps(cmp, req.difference_maps);
    j["difference_maps"] = req.difference_maps;
  }
  return r;
}

}  // namespace granshock::wedge
