// SPDX-License-Identifier: MIT
#include "fields/knudsen.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "grains/kinetic_theory.hpp"

namespace granshock::fields {

bool add_knudsen_fields(FieldSet& fs, const KnudsenParams& p) {
  const Field *fnu = fs.find("volume_fraction"), *fux = fs.find("ux"), *fuy = fs.find("uy"),
              *fT = fs.find("T");
  if (!fT) fT = fs.find("T_inplane");  // tracked experiments measure the in-plane temperature only
  if (!fnu || !fux || !fuy || !fT) return false;
  const Grid2D& g = fs.grid;
  const std::size_t nb = g.size();
  const double nan = std::nan(""), pi = std::numbers::pi;
  // copies: appending to fs.fields below may move the vectors the pointers refer to
  const std::vector<double> nu = fnu->value, ux = fux->value, uy = fuy->value, T = fT->value;
  auto ok = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= g.nx || j >= g.ny) return false;
    const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
    return fs.count[k] > 0 && nu[k] > 0 && std::isfinite(ux[k]) && std::isfinite(uy[k]) && T[k] > 0;
  };
  // d/dx (axis 0) or d/dy (axis 1) of f at bin (i, j) [per sigma]
  auto deriv = [&](const std::vector<double>& f, int i, int j, int axis) {
    const int di = axis == 0, dj = axis == 1;
    const double h = axis == 0 ? g.dx : g.dy;
    const bool lo = ok(i - di, j - dj), hi = ok(i + di, j + dj);
    auto at = [&](int a, int b) { return f[static_cast<std::size_t>(b) * g.nx + a]; };
    if (lo && hi) return (at(i + di, j + dj) - at(i - di, j - dj)) / (2 * h);
    if (hi) return (at(i + di, j + dj) - at(i, j)) / h;
    if (lo) return (at(i, j) - at(i - di, j - dj)) / h;
    return nan;
  };
  std::vector<double> mfp(nb, nan), tc(nb, nan), kg(nb, nan), ks(nb, nan), ns(nb, nan);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (!ok(i, j)) continue;
      const std::size_t k = static_cast<std::size_t>(j) * g.nx + i;
      const double v = std::min(nu[k], 0.6);
      const double n = 6.0 * v / pi;  // per sigma^3
      const double g0 = grains::g0(grains::RadialDistribution::carnahan_starling, v);
      mfp[k] = 1.0 / (std::sqrt(2.0) * pi * n * g0);
      // omega [1/s] = 4 sqrt(pi) n sigma^2 g0 sqrt(T/m), sqrt(T/m) in m/s over sigma in m
      tc[k] = 1.0 / (4.0 * std::sqrt(pi) * n * g0 * std::sqrt(T[k]) / p.sigma_m);
      const double dnx = deriv(nu, i, j, 0), dny = deriv(nu, i, j, 1);
      kg[k] = mfp[k] * std::hypot(dnx, dny) / nu[k];
      // velocity gradient [1/s]: (m/s) per sigma, over sigma in m
      const double a = deriv(ux, i, j, 0) / p.sigma_m,
                   b = deriv(ux, i, j, 1) / p.sigma_m;  // du_x/dx, du_x/dy
      const double c = deriv(uy, i, j, 0) / p.sigma_m,
                   d = deriv(uy, i, j, 1) / p.sigma_m;  // du_y/dx, du_y/dy
      ks[k] = tc[k] * std::sqrt(a * a + b * b + c * c + d * d);
      // Navier-Stokes stress over pressure, in units of m = 1, sigma = 1 m (the ratio is unitless:
      // lengths in metres, T in m^2/s^2)
      const double nm = n / (p.sigma_m * p.sigma_m * p.sigma_m);
      const auto tr = grains::transport_a(nm, T[k], p.restitution, g0, 1.0, p.sigma_m);
      const double div = a + d, dev = -(2.0 / 3.0) * div;
      const double txx = tr.shear * (2 * a + dev) + tr.bulk * div,
                   tyy = tr.shear * (2 * d + dev) + tr.bulk * div;
      const double tzz = tr.shear * dev + tr.bulk * div, txy = tr.shear * (b + c);
      ns[k] = std::sqrt(txx * txx + tyy * tyy + tzz * tzz + 2 * txy * txy) / tr.pressure;
    }
  auto put = [&](const char* name, const char* units, std::vector<double>&& val) {
    std::erase_if(fs.fields, [&](const Field& f) { return f.name == name; });
    fs.fields.push_back({name, units, std::move(val), {}});
  };
  put("mean_free_path", "sigma", std::move(mfp));
  put("collision_time", "s", std::move(tc));
  put("kn_gradient", "1", std::move(kg));
  put("kn_strain", "1", std::move(ks));
  put("ns_stress_ratio", "1", std::move(ns));
  return true;
}

}  // namespace granshock::fields
