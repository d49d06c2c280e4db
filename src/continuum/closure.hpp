// SPDX-License-Identifier: MIT
/// @file Closures of the Jenkins-Richman granular Navier-Stokes equations: pure
/// functions of (n, T) for smooth inelastic spheres. T is in energy units (k_B = 1).
///
/// REFERENCES
/// - J. T. Jenkins & M. W. Richman, Phys. Fluids 28, 3485 (1985); C. K. K. Lun et al., JFM 140,
///   223 (1984); Bougie et al., PRE 66, 051301 (2002): set A (docs/theory.md 3.3).
/// - V. Garzo & J. W. Dufty, PRE 59, 5895 (1999), as implemented in MFIX: set B
/// (docs/theory.md 3.4).
/// - Carnahan & Starling (1969); Torquato (1995) / Bougie et al. form; Lun & Savage (1986): g0.
#pragma once
#include <cmath>

namespace granshock::continuum {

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

/// Sonine coefficient c* (= a2) of the homogeneous cooling state used by set B.
double garzo_dufty_cstar(double e);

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

}  // namespace granshock::continuum
