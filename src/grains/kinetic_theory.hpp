// SPDX-License-Identifier: MIT
/// @file Kinetic theory of smooth and rough inelastic hard spheres, in one place for every method:
/// the pair correlation at contact g0 (one definition, used by the MD's reference values, the
/// DSMC's Enskog factor, the continuum's equation of state and the Knudsen fields), equations of
/// state, Enskog collision rates, homogeneous cooling, and the Navier-Stokes transport coefficients
/// of the Jenkins-Richman (set A) and Garzo-Dufty (set B) closures. Pure functions of (n or nu, T);
/// T in energy units (k_B = 1); reduced units (sigma = m = 1 unless a mass or diameter is passed).
///
/// REFERENCES
/// - N. F. Carnahan & K. E. Starling, J. Chem. Phys. 51, 635 (1969); Torquato (1995) / Bougie et
///   al. form; Lun & Savage (1986): g0.
/// - H. Hansen-Goos, J. Chem. Phys. 144, 164506 (2016), Eq. 6 (coefficients as listed in
///   docs/validation-cases.md A1).
/// - P. K. Haff, J. Fluid Mech. 134, 401 (1983); T. van Noije & M. Ernst, Granul. Matter 1, 57
///   (1998) for the Sonine coefficient a2.
/// - T. Huthmann & A. Zippelius, PRE 56, R6275 (1997); S. Luding et al., PRE 58, 3416 (1998):
///   coupled cooling of rough spheres (docs/validation-cases.md B2).
/// - J. T. Jenkins & M. W. Richman, Phys. Fluids 28, 3485 (1985); C. K. K. Lun et al., JFM 140,
///   223 (1984); Bougie et al., PRE 66, 051301 (2002): set A (docs/theory.md 3.3).
/// - V. Garzo & J. W. Dufty, PRE 59, 5895 (1999), as implemented in MFIX: set B
///   (docs/theory.md 3.4).
#pragma once
#include <cmath>
#include <numbers>

#include "core/spheres.hpp"

namespace granshock::grains {

enum class RadialDistribution { carnahan_starling, bougie, lun_savage };

/// Pair correlation at contact g0(nu) and its derivative (inline: several per face of every
/// residual).
inline double g0(RadialDistribution rd, double nu, double nu_max = 0.65);
inline double dg0_dnu(RadialDistribution rd, double nu, double nu_max = 0.65);

/// Transport and source coefficients at one state.
struct Transport {
  double pressure;      ///< p = n T [1 + 2 (1+e) nu g0]
  double shear;         ///< eta
  double bulk;          ///< lambda
  double conductivity;  ///< kappa, for q = -kappa grad T
  double mu_n;          ///< coefficient of the density-gradient heat flux q = -mu_n grad n (set B)
  double cooling;       ///< gamma, energy lost per volume per time
};

/// Set A: Jenkins-Richman elastic-limit brackets (Bougie style), inelasticity only in p and gamma.
Transport transport_a(double n, double T, double e, double g0, double m = 1.0, double sigma = 1.0);
/// Set B: Garzo-Dufty 1999, any e, with the density-gradient heat flux. `dg0` = d g0 / d nu.
Transport transport_b(double n, double T, double e, double g0, double dg0, double m = 1.0,
                      double sigma = 1.0);

inline double g0(RadialDistribution rd, double nu, double nu_max) {
  switch (rd) {
    case RadialDistribution::carnahan_starling: {
      const double h = 1.0 - nu;  // integer powers as products: std::pow is 20 % of a residual
      return (1.0 - 0.5 * nu) / (h * h * h);
    }
    case RadialDistribution::bougie:
      return 1.0 / (1.0 - std::pow(nu / nu_max, 4.0 * nu_max / 3.0));
    case RadialDistribution::lun_savage:
      return std::pow(1.0 - nu / nu_max, -2.5 * nu_max);
  }
  return 1.0;
}

inline double dg0_dnu(RadialDistribution rd, double nu, double nu_max) {
  switch (rd) {
    case RadialDistribution::carnahan_starling: {
      const double h2 = (1.0 - nu) * (1.0 - nu);
      return (2.5 - nu) / (h2 * h2);
    }
    case RadialDistribution::bougie: {
      const double a = 4.0 * nu_max / 3.0, x = std::pow(nu / nu_max, a);
      return nu > 0 ? a * x / nu / ((1.0 - x) * (1.0 - x)) : 0.0;
    }
    case RadialDistribution::lun_savage:
      return 2.5 * std::pow(1.0 - nu / nu_max, -2.5 * nu_max - 1.0);
  }
  return 0.0;
}

/// Carnahan-Starling pair correlation at contact, g0(carnahan_starling, phi).
inline double g0_cs(double phi) { return g0(RadialDistribution::carnahan_starling, phi); }

/// c / sqrt(T/m) for the Jenkins-Richman equation of state p = nT[1 + 2(1+e) nu g0(nu)] with
/// Carnahan-Starling g0 (docs/theory.md 4): c^2 = (T/m)[Z + nu dZ/dnu + (2/3) Z^2]. The sound
/// speed of the fields' Mach numbers and of `inflow.mach`.
inline double sound_speed_factor(double nu, double e) {
  const double g0 = g0_cs(nu), dg0 = dg0_dnu(RadialDistribution::carnahan_starling, nu);
  const double Z = 1.0 + 2.0 * (1.0 + e) * nu * g0;
  const double nudZ = 2.0 * (1.0 + e) * nu * (g0 + nu * dg0);
  return std::sqrt(Z + nudZ + (2.0 / 3.0) * Z * Z);
}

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
/// Garzo-Dufty's c* of set B: their f = f_M [1 + (c*/4)(c^4 - 5 c^2 + 15/4)] with c = v/sqrt(2T/m)
/// is f_M [1 + (c*/2) S_2(c^2)], so c* = 2 a2 (exactly, in floating point too: 2 is a power of 2).
inline double garzo_dufty_cstar(double e) { return 2.0 * sonine_a2(e); }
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

}  // namespace granshock::grains
