// SPDX-License-Identifier: MIT
#include "fields/shock.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <limits>

namespace granshock::fields {

namespace {
double theta_of_beta(double M, double beta, double g) {
  const double num = 2.0 / std::tan(beta) * (M * M * std::sin(beta) * std::sin(beta) - 1.0);
  const double den = M * M * (g + std::cos(2.0 * beta)) + 2.0;
  return std::atan(num / den);
}
// beta at the maximum deflection: golden-section search of theta(beta) on (mu, pi/2).
double beta_at_max(double M, double g) {
  double a = std::asin(1.0 / M), b = 0.5 * std::acos(-1.0);
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (theta_of_beta(M, c, g) > theta_of_beta(M, d, g))
      b = d;
    else
      a = c;
  }
  return 0.5 * (a + b);
}
}  // namespace

double detachment_angle(double M, double g) { return theta_of_beta(M, beta_at_max(M, g), g); }

double oblique_shock_beta(double M, double theta, double g) {
  if (!(M > 1.0)) return std::numeric_limits<double>::quiet_NaN();
  const double bmax = beta_at_max(M, g);
  if (theta > theta_of_beta(M, bmax, g)) return std::numeric_limits<double>::quiet_NaN();
  double a = std::asin(1.0 / M), b = bmax;  // theta(beta) increases on the weak branch
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (a + b);
    (theta_of_beta(M, m, g) < theta ? a : b) = m;
  }
  return 0.5 * (a + b);
}

NormalShock normal_shock(double M, double g) {
  NormalShock n;
  const double M2 = M * M;
  n.density_ratio = (g + 1) * M2 / ((g - 1) * M2 + 2);
  n.pressure_ratio = (2 * g * M2 - (g - 1)) / (g + 1);
  n.temperature_ratio = n.pressure_ratio / n.density_ratio;
  n.mach_downstream = std::sqrt(((g - 1) * M2 + 2) / (2 * g * M2 - (g - 1)));
  return n;
}

double prandtl_meyer(double M, double g) {
  const double a = std::sqrt((g + 1) / (g - 1)), m = std::sqrt(M * M - 1);
  return a * std::atan(m / a) - std::atan(m);
}

double prandtl_meyer_inverse(double nu, double g) {
  double lo = 1.0, hi = 1e6;  // nu(M) increases monotonically from 0 at M = 1
  for (int it = 0; it < 300; ++it) {
    const double mid = std::sqrt(lo * hi);
    (prandtl_meyer(mid, g) < nu ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

ShockFit locate_shock(const FieldSet& fs, const std::string& mach_field, double x_apex, double y0,
                      double y1, int side) {
  const Grid2D& g = fs.grid;
  const Field* ux = fs.find("ux");
  const Field* mach = fs.find(mach_field);
  const Field* nu = fs.find("volume_fraction");
  const Field* T = fs.find("T") ? fs.find("T") : fs.find("T_inplane");
  const Field* uy = fs.find("uy");
  if (!ux) throw IoError("shock locator: the fields lack 'ux'");
  if (!mach) throw IoError(fmt::format("shock locator: the fields lack '{}'", mach_field));
  std::vector<double> ys, xs, ms, rn, rt, rs, rm;
  // mean of f over bins i + side*d, d in [d0, d1], on row j
  auto row_mean = [&](const Field* f, int j, int i, int d0, int d1) {
    if (!f) return std::nan("");
    double sum = 0;
    int cnt = 0;
    for (int d = d0; d <= d1; ++d) {
      const int ii = i + d;
      if (ii < 0 || ii >= g.nx) continue;
      const double v = f->value[static_cast<std::size_t>(j) * g.nx + ii];
      if (!std::isnan(v)) sum += v, ++cnt;
    }
    return cnt ? sum / cnt : std::nan("");
  };
  for (int j = 0; j < g.ny; ++j) {
    const double y = g.yc(j);
    if (y < y0 || y > y1) continue;
    // indices from the wedge side outward
    std::vector<int> cols;
    for (int i = 0; i < g.nx; ++i)
      if ((g.xc(i) - x_apex) * side > 0) cols.push_back(i);
    if (side < 0) std::reverse(cols.begin(), cols.end());
    double umax = 0;
    for (int i : cols) {
      const double u = ux->value[static_cast<std::size_t>(j) * g.nx + i] * side;
      if (!std::isnan(u)) umax = std::max(umax, u);
    }
    if (!(umax > 0)) continue;
    // scan inward from the outer edge: the first bin reaching half the maximum
    double xs_row = std::nan("");
    double m_up = std::nan("");
    for (auto it = cols.rbegin(); it != cols.rend(); ++it) {
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + *it;
      const double u = ux->value[k] * side;
      if (std::isnan(u)) continue;
      if (u >= 0.5 * umax) {
        xs_row = g.xc(*it) - x_apex;
        // upstream Mach: mean over the 5 bins just outside
        double ms_sum = 0;
        int n = 0;
        for (int d = 3; d <= 7; ++d) {
          const int ii = *it + side * d;
          if (ii < 0 || ii >= g.nx) continue;
          const double mv = mach->value[static_cast<std::size_t>(j) * g.nx + ii];
          if (!std::isnan(mv)) ms_sum += mv, ++n;
        }
        if (n) m_up = ms_sum / n;
        // jumps: behind = toward the wedge (-side), ahead = outward (+side)
        const int i0 = *it;
        auto ahead = [&](const Field* f) {
          return side > 0 ? row_mean(f, j, i0, 3, 7) : row_mean(f, j, i0, -7, -3);
        };
        auto behind = [&](const Field* f) {
          return side > 0 ? row_mean(f, j, i0, -7, -3) : row_mean(f, j, i0, 3, 7);
        };
        rn.push_back(behind(nu) / ahead(nu));
        rt.push_back(behind(T) / ahead(T));
        const double sa = std::hypot(ahead(ux), ahead(uy)), sb = std::hypot(behind(ux), behind(uy));
        rs.push_back(sb / sa);
        rm.push_back(behind(mach) / ahead(mach));
        break;
      }
    }
    if (std::isnan(xs_row)) continue;
    ys.push_back(y);
    xs.push_back(std::abs(xs_row));
    ms.push_back(m_up);
  }
  ShockFit f;
  f.rows = static_cast<int>(ys.size());
  if (f.rows < 3) return f;
  double sy = 0, sx = 0, syy = 0, sxy = 0, mm = 0;
  int nm = 0;
  for (int k = 0; k < f.rows; ++k) {
    sy += ys[k];
    sx += xs[k];
    syy += ys[k] * ys[k];
    sxy += ys[k] * xs[k];
    if (!std::isnan(ms[k])) mm += ms[k], ++nm;
  }
  const double n = f.rows;
  const double slope =
      (n * sxy - sy * sx) / (n * syy - sy * sy);  // dx/dy (negative: widens downward)
  f.intercept = (sx - slope * sy) / n;
  f.angle = std::atan(std::abs(slope));
  double r2 = 0;
  for (int k = 0; k < f.rows; ++k) r2 += std::pow(xs[k] - (f.intercept + slope * ys[k]), 2);
  f.rms = std::sqrt(r2 / n);
  f.mach_upstream = nm ? mm / nm : std::nan("");
  auto mean_finite = [](const std::vector<double>& v) {
    double sum = 0;
    int cnt = 0;
    for (double x : v)
      if (std::isfinite(x)) sum += x, ++cnt;
    return cnt ? sum / cnt : std::nan("");
  };
  f.density_ratio = mean_finite(rn);
  f.temperature_ratio = mean_finite(rt);
  f.speed_ratio = mean_finite(rs);
  f.mach_ratio = mean_finite(rm);
  return f;
}

}  // namespace granshock::fields
