// SPDX-License-Identifier: MIT
#include "fields/analysis.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/h5.hpp"

namespace granshock::fields {

namespace {
const char* kNames[] = {"volume_fraction", "area_fraction", "ux", "uy", "uz", "T_xx", "T_yy", "T_zz",
                        "T_inplane", "T", "pressure_kinetic", "pressure_collisional", "sound_speed",
                        "sound_speed_ideal", "mach", "mach_ideal"};
}

FieldSet read_fields(const std::string& path, std::string* config) {
  h5::File f(path, h5::File::Mode::read);
  std::string format;
  try {
    format = f.read_attr_string("/", "format");
  } catch (const IoError&) {
    format = "";
  }
  if (format.rfind("granshock-fields", 0) != 0)
    throw IoError(fmt::format("'{}': not a granshock fields file (root attribute 'format' is '{}', "
                              "expected 'granshock-fields-1')", path, format));
  FieldSet fs;
  const auto x = f.read_double("x"), y = f.read_double("y");
  if (x.size() < 2 || y.size() < 2)
    throw IoError(fmt::format("'{}': x and y need at least 2 bin centres each, found {} and {}", path,
                              x.size(), y.size()));
  Grid2D& g = fs.grid;
  g.nx = static_cast<int>(x.size());
  g.ny = static_cast<int>(y.size());
  g.dx = x[1] - x[0];
  g.dy = y[1] - y[0];
  if (!(g.dx > 0) || !(g.dy > 0))
    throw IoError(fmt::format("'{}': x and y must increase (dx = {}, dy = {})", path, g.dx, g.dy));
  g.x0 = x[0] - 0.5 * g.dx;
  g.y0 = y[0] - 0.5 * g.dy;
  fs.count = f.read_double("count", x.size());
  if (fs.count.size() != g.size())
    throw IoError(fmt::format("'{}': 'count' has {} values, expected {} x {}", path, fs.count.size(), g.ny, g.nx));
  for (const char* n : kNames) {
    if (!f.exists(n)) continue;  // tracked experiments lack out-of-plane fields
    Field fl;
    fl.name = n;
    fl.value = f.read_double(n, x.size());
    if (fl.value.size() != g.size())
      throw IoError(fmt::format("'{}': dataset '{}' has {} values, expected {} x {}", path, n,
                                fl.value.size(), g.ny, g.nx));
    fl.units = f.read_attr_string(n, "units");
    const std::string se = std::string(n) + "_stderr";
    fl.stderr_ = f.exists(se) ? f.read_double(se, x.size()) : std::vector<double>(g.size(), std::nan(""));
    fs.fields.push_back(std::move(fl));
  }
  if (config) {
    try {
      *config = f.read_attr_string("/", "config");
    } catch (const IoError&) {
      config->clear();
    }
  }
  return fs;
}

double sample(const FieldSet& fs, const Field& f, double x, double y) {
  const Grid2D& g = fs.grid;
  const double fx = (x - g.x0) / g.dx - 0.5, fy = (y - g.y0) / g.dy - 0.5;
  if (fx < 0 || fy < 0 || fx > g.nx - 1 || fy > g.ny - 1) return std::nan("");
  const int i = std::min(static_cast<int>(fx), g.nx - 2), j = std::min(static_cast<int>(fy), g.ny - 2);
  const double tx = fx - i, ty = fy - j;
  auto v = [&](int a, int b) { return f.value[static_cast<std::size_t>(b) * g.nx + a]; };
  return (1 - tx) * (1 - ty) * v(i, j) + tx * (1 - ty) * v(i + 1, j) + (1 - tx) * ty * v(i, j + 1) +
         tx * ty * v(i + 1, j + 1);
}

std::string profile_csv(const FieldSet& fs, double x0, double y0, double x1, double y1, int n) {
  if (n < 2) throw ConfigError(fmt::format("profile: --points must be at least 2, found {}", n));
  std::string out = "# profile from (" + fmt::format("{}, {}) to ({}, {})", x0, y0, x1, y1) +
                    "; s, x, y in sigma; units: ";
  for (const auto& f : fs.fields) out += f.name + " [" + f.units + "] ";
  out += "\ns,x,y";
  for (const auto& f : fs.fields) out += "," + f.name + "," + f.name + "_stderr";
  out += "\n";
  const double L = std::hypot(x1 - x0, y1 - y0);
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1), x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
    out += fmt::format("{:.12g},{:.12g},{:.12g}", t * L, x, y);
    for (const auto& f : fs.fields) {
      Field se{f.name, f.units, f.stderr_, {}};
      out += fmt::format(",{:.12g},{:.6g}", sample(fs, f, x, y), sample(fs, se, x, y));
    }
    out += "\n";
  }
  return out;
}

Comparison compare(const FieldSet& a, const FieldSet& b, const Region& region) {
  const bool a_coarse = a.grid.dx * a.grid.dy >= b.grid.dx * b.grid.dy;
  const FieldSet& base = a_coarse ? a : b;
  Comparison c;
  c.grid = base.grid;
  const Grid2D& g = base.grid;
  Field count_a{"count", "", a.count, {}}, count_b{"count", "", b.count, {}};
  for (const auto& fa : a.fields) {
    const Field* fb = b.find(fa.name);
    if (!fb) continue;
    FieldDifference d;
    d.name = fa.name;
    d.difference.assign(g.size(), std::nan(""));
    double s2d = 0, s2a = 0, maxd = 0, maxa = 0;
    std::size_t significant = 0, with_errors = 0;
    Field se_a{fa.name, "", fa.stderr_, {}}, se_b{fb->name, "", fb->stderr_, {}};
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const double x = g.xc(i), y = g.yc(j);
        if (region && !region(x, y)) continue;
        const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
        double va, vb, ca, cb;
        if (a_coarse) {
          va = fa.value[k]; ca = a.count[k];
          vb = sample(b, *fb, x, y); cb = sample(b, count_b, x, y);
        } else {
          vb = fb->value[k]; cb = b.count[k];
          va = sample(a, fa, x, y); ca = sample(a, count_a, x, y);
        }
        if (!std::isfinite(va) || !std::isfinite(vb) || !(ca > 0) || !(cb > 0)) continue;
        d.difference[k] = vb - va;
        const double ea = a_coarse ? fa.stderr_[k] : sample(a, se_a, x, y);
        const double eb = a_coarse ? sample(b, se_b, x, y) : fb->stderr_[k];
        const double e2 = (std::isfinite(ea) ? ea * ea : 0.0) + (std::isfinite(eb) ? eb * eb : 0.0);
        if (std::isfinite(ea) || std::isfinite(eb)) {
          ++with_errors;
          if (std::abs(vb - va) > 2.0 * std::sqrt(e2)) ++significant;
        }
        s2d += (vb - va) * (vb - va);
        s2a += va * va;
        maxd = std::max(maxd, std::abs(vb - va));
        maxa = std::max(maxa, std::abs(va));
        ++d.bins;
      }
    d.rms_relative = s2a > 0 ? std::sqrt(s2d / s2a) : (s2d > 0 ? INFINITY : 0.0);
    d.max_relative = maxa > 0 ? maxd / maxa : (maxd > 0 ? INFINITY : 0.0);
    d.significant_fraction = with_errors ? static_cast<double>(significant) / with_errors : std::nan("");
    c.fields.push_back(std::move(d));
  }
  return c;
}

std::vector<std::pair<double, double>> streamline(const FieldSet& fs, double x, double y, double ds,
                                                  int max_steps) {
  const Field* ux = fs.find("ux");
  const Field* uy = fs.find("uy");
  std::vector<std::pair<double, double>> pts;
  if (!ux || !uy) return pts;
  // Unit direction of the velocity field, so that the step is a fixed arc length ds.
  auto dir = [&](double px, double py, double& dx, double& dy) {
    const double vx = sample(fs, *ux, px, py), vy = sample(fs, *uy, px, py);
    const double v = std::hypot(vx, vy);
    if (!std::isfinite(v) || v == 0) return false;
    dx = vx / v;
    dy = vy / v;
    return true;
  };
  pts.emplace_back(x, y);
  for (int k = 0; k < max_steps; ++k) {
    double k1x, k1y, k2x, k2y, k3x, k3y, k4x, k4y;
    if (!dir(x, y, k1x, k1y) || !dir(x + 0.5 * ds * k1x, y + 0.5 * ds * k1y, k2x, k2y) ||
        !dir(x + 0.5 * ds * k2x, y + 0.5 * ds * k2y, k3x, k3y) || !dir(x + ds * k3x, y + ds * k3y, k4x, k4y))
      break;
    x += ds / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    y += ds / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
    pts.emplace_back(x, y);
  }
  return pts;
}

}  // namespace granshock::fields
