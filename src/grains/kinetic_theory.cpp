// SPDX-License-Identifier: MIT
#include "grains/kinetic_theory.hpp"

#include <cmath>
#include <numbers>

namespace granshock::grains {

namespace {
constexpr double kPi = std::numbers::pi;
double sqrt_pi() { return std::sqrt(kPi); }
}  // namespace

Transport transport_a(double n, double T, double e, double g0v, double m, double sigma) {
  // docs/theory.md 3.3; nu = n pi sigma^3 / 6, G = nu g0
  const double nu = n * kPi * sigma * sigma * sigma / 6.0, G = nu * g0v;
  const double s = sigma * n * std::sqrt(m * T);
  Transport t;
  t.pressure = n * T * (1.0 + 2.0 * (1.0 + e) * G);
  t.shear = (5.0 * sqrt_pi() / 96.0) * s *
            (1.0 / G + 16.0 / 5.0 + (64.0 / 25.0) * (1.0 + 12.0 / kPi) * G);
  t.bulk = (8.0 / (3.0 * sqrt_pi())) * s * G * (0.5 * (1.0 + e));
  t.conductivity = (25.0 * sqrt_pi() / 128.0) * sigma * n * std::sqrt(T / m) *
                   (1.0 / G + 24.0 / 5.0 + (144.0 / 25.0) * (1.0 + 32.0 / (9.0 * kPi)) * G);
  t.mu_n = 0.0;
  t.cooling =
      (12.0 / sqrt_pi()) * (1.0 - e * e) * n * (T * std::sqrt(T)) * G / (sigma * std::sqrt(m));
  return t;
}

Transport transport_b(double n, double T, double a, double chi, double dchi, double m,
                      double sigma) {
  // docs/theory.md 3.4 (Garzo & Dufty 1999 as MFIX implements them, gt_pde_gd); phi = nu, chi = g0,
  // alpha = e.
  const double phi = n * kPi * sigma * sigma * sigma / 6.0;
  const double eta0 = (5.0 / (16.0 * sigma * sigma)) * std::sqrt(m * T / kPi);
  const double kappa0 = 15.0 * eta0 / (4.0 * m);
  const double nu0 = n * T / eta0;
  const double c = garzo_dufty_cstar(a);
  const double zeta0 = (5.0 / 12.0) * chi * (1.0 - a * a) * (1.0 + 3.0 * c / 32.0);
  const double nu_eta = chi * (1.0 - 0.25 * (1.0 - a) * (1.0 - a)) * (1.0 - c / 64.0);
  const double lambda_s = (128.0 / (5.0 * kPi)) * phi * phi * chi * (1.0 + a) * (1.0 - c / 32.0);
  const double eta_k =
      (1.0 - 0.4 * (1.0 + a) * (1.0 - 3.0 * a) * phi * chi) / (nu_eta - 0.5 * zeta0);
  const double eta_s = eta_k * (1.0 + 0.8 * phi * chi * (1.0 + a)) + 0.6 * lambda_s;
  const double nu_kappa =
      (chi / 3.0) * (1.0 + a) * (1.0 + (33.0 / 16.0) * (1.0 - a) + ((19.0 - 3.0 * a) / 1024.0) * c);
  const double p_s = 1.0 + 2.0 * (1.0 + a) * phi * chi;
  const double kappa_k = (2.0 / 3.0) *
                         (1.0 + 0.5 * (1.0 + p_s) * c +
                          0.6 * phi * chi * (1.0 + a) * (1.0 + a) *
                              (2.0 * a - 1.0 + (0.5 * (1.0 + a) - 5.0 / (3.0 * (1.0 + a))) * c)) /
                         (nu_kappa - 2.0 * zeta0);
  const double kappa_s =
      kappa_k * (1.0 + 1.2 * phi * chi * (1.0 + a)) +
      (256.0 / (25.0 * kPi)) * phi * phi * chi * (1.0 + a) * (1.0 + 7.0 * c / 32.0);
  const double dlnchi = phi * dchi / chi;
  const double mu_k = 2.0 *
                      ((1.0 + dlnchi) * zeta0 * kappa_k +
                       (p_s / 3.0 + (2.0 / 3.0) * phi * (1.0 + a) * (chi + phi * dchi)) * c -
                       0.8 * phi * chi * (1.0 + 0.5 * phi * dchi / chi) * (1.0 + a) *
                           (a * (1.0 - a) + 0.25 * (4.0 / 3.0 + a * (1.0 - a)) * c)) /
                      (2.0 * nu_kappa - 3.0 * zeta0);
  const double mu_s = mu_k * (1.0 + 1.2 * phi * chi * (1.0 + a));
  Transport t;
  t.pressure = n * T * p_s;
  t.shear = eta0 * eta_s;
  t.bulk = eta0 * lambda_s;
  t.conductivity = kappa0 * kappa_s;
  t.mu_n = (T * kappa0 / n) * mu_s;
  t.cooling = 1.5 * n * T * zeta0 * nu0;
  return t;
}

}  // namespace granshock::grains
