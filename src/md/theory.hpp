// SPDX-License-Identifier: MIT
/// @file Reference formulas of kinetic theory that the MD is validated against and that
/// `summary.json` reports beside the measured values. Pure functions, reduced units
/// (sigma = m = 1 unless a mass or diameter is passed).
///
/// REFERENCES
/// - N. F. Carnahan & K. E. Starling, J. Chem. Phys. 51, 635 (1969).
/// - H. Hansen-Goos, J. Chem. Phys. 144, 164506 (2016), Eq. 6 (coefficients as listed in
///   docs/validation-cases.md A1).
/// - P. K. Haff, J. Fluid Mech. 134, 401 (1983); T. van Noije & M. Ernst, Granul. Matter 1, 57
///   (1998) for the Sonine coefficient a2.
/// - T. Huthmann & A. Zippelius, PRE 56, R6275 (1997); S. Luding et al., PRE 58, 3416 (1998):
///   coupled cooling of rough spheres (docs/validation-cases.md B2).
#pragma once
#include <cmath>
#include <numbers>

#include "core/spheres.hpp"

namespace granshock::md::theory {

/// Carnahan-Starling pair correlation at contact.
inline double g0_cs(double phi) { return (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3); }
/// Carnahan-Starling compressibility factor Z = p/(nT).
inline double z_cs(double phi) {
  return (1.0 + phi + phi * phi - phi * phi * phi) / std::pow(1.0 - phi, 3);
}
/// Hansen-Goos (2016) compressibility factor, accurate to ~1e-4 in the stable fluid.
inline double z_hg(double phi) {
  const double c[] = {9.0, -19.0, 47.0 / 3.0, -2.635232, -1.265575, 0.041212, 0.248245, -0.096495};
  double p = 0.0, x = 1.0;
  for (double ck : c) {
    p += ck * x;
    x *= phi;
  }
  return 8.0 * std::log(1.0 - phi) / phi + p / std::pow(1.0 - phi, 3);
}
/// Contact value implied by the Hansen-Goos EOS: g0 = (Z - 1)/(4 phi).
inline double g0_hg(double phi) { return (z_hg(phi) - 1.0) / (4.0 * phi); }

using granshock::number_density;  // n = 6 phi / (pi sigma^3), core/spheres.hpp
/// Enskog collision frequency per particle, Gamma_E = 4 n sigma^2 g0 sqrt(pi T/m).
inline double enskog_rate(double phi, double g0, double T, double m = 1.0, double sigma = 1.0) {
  return 4.0 * number_density(phi, sigma) * sigma * sigma * g0 *
         std::sqrt(std::numbers::pi * T / m);
}
/// Sonine coefficient a2 of the homogeneous cooling state (van Noije & Ernst 1998).
inline double sonine_a2(double e) {
  return 16.0 * (1.0 - e) * (1.0 - 2.0 * e * e) / (81.0 - 17.0 * e + 30.0 * e * e * (1.0 - e));
}
/// Haff time t0 of T(t) = T0/(1 + t/t0)^2 for smooth spheres: 1/t0 = (1-e^2) Gamma_E(T0)/6,
/// optionally with the Sonine factor (1 + 3 a2/16).
inline double haff_t0(double e, double gamma0, bool sonine = true) {
  const double f = sonine ? 1.0 + 3.0 * sonine_a2(e) / 16.0 : 1.0;
  return 6.0 / ((1.0 - e * e) * gamma0 * f);
}

/// Coefficients of the Huthmann-Zippelius / Luding et al. cooling equations
///   dT_tr/dt  = (4/3) Gamma_E(T_tr) [ -A T_tr + B T_rot ]
///   dT_rot/dt = (4/3) Gamma_E(T_tr) [  B T_tr - C T_rot ]
/// for constant tangential restitution beta and moment-of-inertia factor q.
struct RoughCooling {
  double eta_t, A, B, C;
  /// Asymptotic ratio R = T_rot/T_tr.
  double r_inf() const {
    return ((A - C) + std::sqrt((A - C) * (A - C) + 4.0 * B * B)) / (2.0 * B);
  }
  /// (1/t0)/Gamma_E(T_tr0) of the late-time Haff decay.
  double rate_factor() const { return (2.0 / 3.0) * (A - B * r_inf()); }
};
inline RoughCooling rough_cooling(double e, double beta, double q = 0.4) {
  RoughCooling r;
  r.eta_t = q * (1.0 + beta) / (2.0 * (1.0 + q));
  r.A = (1.0 - e * e) / 4.0 + r.eta_t * (1.0 - r.eta_t);
  r.B = r.eta_t * r.eta_t / q;
  r.C = (r.eta_t / q) * (1.0 - r.eta_t / q);
  return r;
}

}  // namespace granshock::md::theory
