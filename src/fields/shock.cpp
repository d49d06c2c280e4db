// SPDX-License-Identifier: MIT
#include "fields/shock.hpp"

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
    if (theta_of_beta(M, c, g) > theta_of_beta(M, d, g)) b = d;
    else a = c;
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

ShockFit locate_shock(const FieldSet& fs, const std::string& mach_field, double x_apex, double y0,
                      double y1, int side) {
  const Grid2D& g = fs.grid;
  const Field* ux = fs.find("ux");
  const Field* mach = fs.find(mach_field);
  std::vector<double> ys, xs, ms;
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
    sy += ys[k]; sx += xs[k]; syy += ys[k] * ys[k]; sxy += ys[k] * xs[k];
    if (!std::isnan(ms[k])) mm += ms[k], ++nm;
  }
  const double n = f.rows;
  const double slope = (n * sxy - sy * sx) / (n * syy - sy * sy);  // dx/dy (negative: widens downward)
  f.intercept = (sx - slope * sy) / n;
  f.angle = std::atan(std::abs(slope));
  double r2 = 0;
  for (int k = 0; k < f.rows; ++k) r2 += std::pow(xs[k] - (f.intercept + slope * ys[k]), 2);
  f.rms = std::sqrt(r2 / n);
  f.mach_upstream = nm ? mm / nm : std::nan("");
  return f;
}

}  // namespace granshock::fields
