// SPDX-License-Identifier: MIT
#include "fields/analysis.hpp"
#include "fields/schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/resources.hpp"

namespace granshock::fields {

FieldSet read_fields(const std::string& path, std::string* config) {
  h5::File f(path, h5::File::Mode::read);
  std::string format;
  try {
    format = f.read_attr_string("/", "format");
  } catch (const IoError&) {
    format = "";
  }
  if (format.rfind("granshock-fields", 0) != 0)
    throw IoError(
        fmt::format("'{}': not a granshock fields file (root attribute 'format' is '{}', "
                    "expected 'granshock-fields-1')",
                    path, format));
  FieldSet fs;
  {  // the whole set sized from the declared axes before anything is read: a crafted file may
     // declare 2^31 bin centres in a few MB, and each field and its error hold nx x ny values
    const auto sx = f.shape("x"), sy = f.shape("y");
    if (sx.size() != 1 || sy.size() != 1)
      throw IoError(fmt::format("'{}': x and y must be 1-D datasets, found ranks {} and {}", path,
                                sx.size(), sy.size()));
    const double values = static_cast<double>(sx[0]) * static_cast<double>(sy[0]);
    if (sx[0] > (1u << 30) || sy[0] > (1u << 30))
      throw IoError(fmt::format("'{}': x and y declare {} and {} bin centres; at most 2^30 each",
                                path, sx[0], sy[0]));
    try {
      require_memory(8.0 * values * (2.0 * static_cast<double>(std::size(kSchema)) + 1.0),
                     fmt::format("the fields of '{}' ({} x {} bins)", path, sy[0], sx[0]));
    } catch (const ConfigError& e) {
      throw IoError(e.what());
    }
  }
  const auto x = f.read_double("x"), y = f.read_double("y");
  if (x.size() < 2 || y.size() < 2)
    throw IoError(fmt::format("'{}': x and y need at least 2 bin centres each, found {} and {}",
                              path, x.size(), y.size()));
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
    throw IoError(fmt::format("'{}': 'count' has {} values, expected {} x {}", path,
                              fs.count.size(), g.ny, g.nx));
  for (const FieldInfo& info : kSchema) {
    const std::string n(info.name);
    if (n == "solid" || !f.exists(n)) continue;  // tracked experiments lack out-of-plane fields
    Field fl;
    fl.name = n;
    fl.value = f.read_double(n, x.size());
    if (fl.value.size() != g.size())
      throw IoError(fmt::format("'{}': dataset '{}' has {} values, expected {} x {}", path, n,
                                fl.value.size(), g.ny, g.nx));
    fl.units = f.read_attr_string(n, "units");
    const std::string se = n + "_stderr";
    fl.stderr_ =
        f.exists(se) ? f.read_double(se, x.size()) : std::vector<double>(g.size(), std::nan(""));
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
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nan("");  // never a bin index from NaN
  const double fx = (x - g.x0) / g.dx - 0.5, fy = (y - g.y0) / g.dy - 0.5;
  if (fx < 0 || fy < 0 || fx > g.nx - 1 || fy > g.ny - 1) return std::nan("");
  const int i = std::min(static_cast<int>(fx), g.nx - 2),
            j = std::min(static_cast<int>(fy), g.ny - 2);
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
  // a segment that never enters the grid is a mistake, not a profile of NaN
  const double gx1 = fs.grid.x0 + fs.grid.nx * fs.grid.dx,
               gy1 = fs.grid.y0 + fs.grid.ny * fs.grid.dy;
  bool inside = false;
  for (int k = 0; k < n && !inside; ++k) {
    const double t = static_cast<double>(k) / (n - 1), x = x0 + t * (x1 - x0),
                 y = y0 + t * (y1 - y0);
    inside = x >= fs.grid.x0 && x <= gx1 && y >= fs.grid.y0 && y <= gy1;
  }
  if (!inside)
    throw ConfigError(fmt::format(
        "profile: the segment ({}, {}) -> ({}, {}) lies outside the fields grid, x in [{:.4g}, "
        "{:.4g}], y in [{:.4g}, {:.4g}] sigma",
        x0, y0, x1, y1, fs.grid.x0, gx1, fs.grid.y0, gy1));
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1), x = x0 + t * (x1 - x0),
                 y = y0 + t * (y1 - y0);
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
  const Grid2D& g = (a_coarse ? a : b).grid;
  auto same = [](const Grid2D& p, const Grid2D& q) {
    auto eq = [](double u, double v, double h) { return std::abs(u - v) <= 1e-9 * h; };
    return p.nx == q.nx && p.ny == q.ny && eq(p.dx, q.dx, p.dx) && eq(p.dy, q.dy, p.dy) &&
           eq(p.x0, q.x0, p.dx) && eq(p.y0, q.y0, p.dy);
  };
  // the finer fields, conservatively coarse-grained onto the coarser grid (not interpolated)
  FieldSet fine_on_coarse;
  const bool same_grid = same(a.grid, b.grid);
  if (!same_grid) fine_on_coarse = coarse_grain(a_coarse ? b : a, g);
  const FieldSet& A = a_coarse || same_grid ? a : fine_on_coarse;
  const FieldSet& B = !a_coarse || same_grid ? b : fine_on_coarse;
  Comparison c;
  c.grid = g;
  c.coarse_grained = same_grid ? "" : (a_coarse ? "b" : "a");
  const Field *ax = A.find("ux"), *ay = A.find("uy");
  std::vector<double> speed2(g.size(), std::nan(""));  // |u_A|^2, for the speed-normalised metric
  if (ax && ay)
    for (std::size_t k = 0; k < g.size(); ++k)
      speed2[k] = ax->value[k] * ax->value[k] + ay->value[k] * ay->value[k];
  for (const auto& fa : A.fields) {
    const Field* fb = B.find(fa.name);
    if (!fb) continue;
    // the same quantity in other units would compare as a huge difference without a word
    if (!fa.units.empty() && !fb->units.empty() && fa.units != fb->units)
      throw IoError(fmt::format(
          "compare: field '{}' is in '{}' in the first file and in '{}' in the second; convert "
          "one of them (granshock writes SI: docs/architecture.md)",
          fa.name, fa.units, fb->units));
    FieldDifference d;
    d.name = fa.name;
    d.difference.assign(g.size(), std::nan(""));
    double s2d = 0, s2a = 0, maxd = 0, maxa = 0, s2e = 0, s2u = 0;
    std::size_t significant = 0, with_errors = 0;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const double x = g.xc(i), y = g.yc(j);
        if (region && !region(x, y)) continue;
        const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
        const double va = fa.value[k], vb = fb->value[k];
        if (!std::isfinite(va) || !std::isfinite(vb) || !(A.count[k] > 0) || !(B.count[k] > 0))
          continue;
        d.difference[k] = vb - va;
        const double ea = fa.stderr_.empty() ? std::nan("") : fa.stderr_[k];
        const double eb = fb->stderr_.empty() ? std::nan("") : fb->stderr_[k];
        const double e2 = (std::isfinite(ea) ? ea * ea : 0.0) + (std::isfinite(eb) ? eb * eb : 0.0);
        if (std::isfinite(ea) || std::isfinite(eb)) {
          ++with_errors;
          if (std::abs(vb - va) > 2.0 * std::sqrt(e2)) ++significant;
        }
        s2e += e2;
        s2d += (vb - va) * (vb - va);
        s2a += va * va;
        if (std::isfinite(speed2[k])) s2u += speed2[k];
        maxd = std::max(maxd, std::abs(vb - va));
        maxa = std::max(maxa, std::abs(va));
        ++d.bins;
      }
    d.rms_relative = d.bins == 0 ? std::nan("")
                     : s2a > 0   ? std::sqrt(s2d / s2a)
                                 : (s2d > 0 ? INFINITY : 0.0);
    d.max_relative = d.bins == 0 ? std::nan("")
                     : maxa > 0  ? maxd / maxa
                                 : (maxd > 0 ? INFINITY : 0.0);
    d.significant_fraction =
        with_errors ? static_cast<double>(significant) / with_errors : std::nan("");
    d.noise_floor = with_errors && s2a > 0 ? std::sqrt(s2e / s2a) : std::nan("");
    if (fa.name == "ux" || fa.name == "uy" || fa.name == "uz")
      d.speed_normalised = s2u > 0 ? std::sqrt(s2d / s2u) : std::nan("");
    d.sum_squared = s2d;
    c.fields.push_back(std::move(d));
  }
  return c;
}

std::vector<double> squared_difference_shares(const FieldDifference& d, const Grid2D& g,
                                              const std::vector<Region>& parts) {
  std::vector<double> sum(parts.size() + 1, 0.0);
  double total = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double v = d.difference[static_cast<std::size_t>(j) * g.nx + i];
      if (!std::isfinite(v)) continue;
      total += v * v;
      std::size_t p = 0;
      while (p < parts.size() && !parts[p](g.xc(i), g.yc(j))) ++p;
      sum[p] += v * v;
    }
  for (double& s : sum) s = total > 0 ? s / total : std::nan("");
  return sum;
}

PlaneValues values_at_plane(const FieldSet& fs, const Field& f, double y_plane, int rows) {
  const Grid2D& g = fs.grid;
  const double face = (y_plane - g.y0) / g.dy;  // the plane as a row-face index
  const int top = static_cast<int>(std::lround(face));
  if (rows < 1 || std::abs(face - top) > 1e-6 || top - rows < 0 || top > g.ny)
    throw IoError(fmt::format(
        "the plane y = {} sigma is not a row face of the fields grid with {} rows below it "
        "(rows of {} sigma from y = {} to {})",
        y_plane, rows, g.dy, g.y0, g.y0 + g.ny * g.dy));
  // least-squares line through (y_j, v_j), evaluated at the plane: v* = sum_j a_j v_j
  std::vector<double> a(static_cast<std::size_t>(rows));
  double ym = 0, sxx = 0;
  for (int r = 0; r < rows; ++r) ym += g.yc(top - 1 - r) / rows;
  for (int r = 0; r < rows; ++r) sxx += (g.yc(top - 1 - r) - ym) * (g.yc(top - 1 - r) - ym);
  for (int r = 0; r < rows; ++r)
    a[r] = 1.0 / rows + (sxx > 0 ? (y_plane - ym) * (g.yc(top - 1 - r) - ym) / sxx : 0.0);
  PlaneValues pv;
  const double nan = std::nan("");
  pv.value.assign(g.nx, nan);
  pv.stderr_.assign(g.nx, nan);
  pv.count.assign(g.nx, 0.0);
  for (int i = 0; i < g.nx; ++i) {
    double v = 0, e2 = 0, c = 0;
    bool ok = true, errors = !f.stderr_.empty();
    for (int r = 0; r < rows && ok; ++r) {
      const std::size_t k = static_cast<std::size_t>(top - 1 - r) * g.nx + i;
      ok = std::isfinite(f.value[k]) && fs.count[k] > 0;
      v += a[r] * f.value[k];
      c += fs.count[k];
      if (errors && std::isfinite(f.stderr_[k]))
        e2 += a[r] * a[r] * f.stderr_[k] * f.stderr_[k];
      else
        errors = false;
    }
    if (!ok) continue;
    pv.value[i] = v;
    pv.stderr_[i] = errors ? std::sqrt(e2) : nan;
    pv.count[i] = c;
  }
  return pv;
}

FieldSet coarse_grain(const FieldSet& fine, const Grid2D& coarse) {
  const Grid2D& f = fine.grid;
  const Field* nu = fine.find("volume_fraction");
  auto mass_weighted = [](const std::string& n) {
    return !(n == "volume_fraction" || n == "area_fraction" || n.rfind("pressure", 0) == 0);
  };
  // overlap of fine bin i with coarse bin I along one axis, as a fraction of the fine bin
  auto overlaps = [](double f0, double fd, int fn, double c0, double cd, int cn) {
    std::vector<std::vector<std::pair<int, double>>> o(static_cast<std::size_t>(fn));
    for (int i = 0; i < fn; ++i) {
      const double a = f0 + i * fd, b = a + fd;
      const int I0 = std::max(0, static_cast<int>(std::floor((a - c0) / cd))),
                I1 = std::min(cn - 1, static_cast<int>(std::floor((b - c0) / cd)));
      for (int I = I0; I <= I1; ++I) {
        const double lo = std::max(a, c0 + I * cd), hi = std::min(b, c0 + (I + 1) * cd);
        if (hi > lo) o[i].push_back({I, (hi - lo) / fd});
      }
    }
    return o;
  };
  const auto ox = overlaps(f.x0, f.dx, f.nx, coarse.x0, coarse.dx, coarse.nx);
  const auto oy = overlaps(f.y0, f.dy, f.ny, coarse.y0, coarse.dy, coarse.ny);
  FieldSet out;
  out.grid = coarse;
  const std::size_t nc = coarse.size();
  out.count.assign(nc, 0.0);
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const double c = fine.count[static_cast<std::size_t>(j) * f.nx + i];
      if (!(c > 0)) continue;
      for (const auto& [J, wy] : oy[j])
        for (const auto& [I, wx] : ox[i])
          out.count[static_cast<std::size_t>(J) * coarse.nx + I] += wx * wy * c;
    }
  for (const auto& fl : fine.fields) {
    // intensive fields per unit volume (volume fraction, pressures): area weights, so that the
    // integral over the covered area is kept; velocities and temperatures: mass weights
    const bool mw = mass_weighted(fl.name) && nu;
    std::vector<double> sw(nc, 0.0), swv(nc, 0.0), sw2e2(nc, 0.0);
    std::vector<char> errors(nc, 1);
    for (int j = 0; j < f.ny; ++j)
      for (int i = 0; i < f.nx; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * f.nx + i;
        const double v = fl.value[k], m = mw ? nu->value[k] : 1.0;
        if (!std::isfinite(v) || !std::isfinite(m) || (mw && !(fine.count[k] > 0))) continue;
        const double e = fl.stderr_.empty() ? std::nan("") : fl.stderr_[k];
        for (const auto& [J, wy] : oy[j])
          for (const auto& [I, wx] : ox[i]) {
            const std::size_t K = static_cast<std::size_t>(J) * coarse.nx + I;
            const double w = wx * wy * f.dx * f.dy * m;
            sw[K] += w;
            swv[K] += w * v;
            if (std::isfinite(e))
              sw2e2[K] += w * w * e * e;
            else
              errors[K] = 0;
          }
      }
    Field o{fl.name, fl.units, std::vector<double>(nc, std::nan("")),
            std::vector<double>(nc, std::nan(""))};
    for (std::size_t K = 0; K < nc; ++K) {
      if (sw[K] == 0) continue;  // nothing (or zero mass) fell here
      o.value[K] = swv[K] / sw[K];
      if (errors[K]) o.stderr_[K] = std::sqrt(sw2e2[K]) / sw[K];
    }
    out.fields.push_back(std::move(o));
  }
  return out;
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
        !dir(x + 0.5 * ds * k2x, y + 0.5 * ds * k2y, k3x, k3y) ||
        !dir(x + ds * k3x, y + ds * k3y, k4x, k4y))
      break;
    x += ds / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    y += ds / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
    pts.emplace_back(x, y);
  }
  return pts;
}

std::string streamlines_csv(const FieldSet& fs, int count, double step) {
  if (!(step > 0) || !std::isfinite(step))  // NaN passes any range check
    throw ConfigError(
        fmt::format("streamlines --step: expected a positive step [sigma], found {}", step));
  const auto& g = fs.grid;
  std::string csv = "# streamlines through (ux, uy); x, y in sigma\nline,x,y\n";
  for (int k = 0; k < count; ++k) {
    const double x = g.x0 + (k + 0.5) * g.nx * g.dx / count, y = g.yc(g.ny - 2);
    for (const auto& [px, py] : streamline(fs, x, y, step, 100000))
      csv += fmt::format("{},{:.6g},{:.6g}\n", k, px, py);
  }
  return csv;
}

}  // namespace granshock::fields
