// SPDX-License-Identifier: MIT
/// @file The local sources: gravity and collisional cooling (docs/theory.md 3).
///
/// Gravity g adds rho g to the momentum and rho u . g to the energy. Collisional cooling removes
/// gamma = C T^{3/2} of energy per volume and time, with C independent of T at fixed n; the
/// explicit schemes integrate (3/2) n dT/dt = -C T^{3/2} exactly over a step (T stays positive
/// however large the step), the implicit residual carries -gamma as a source.
///
/// REFERENCES
/// - P. K. Haff, J. Fluid Mech. 134, 401 (1983): T^{3/2} cooling; its exact solution is Haff's law.
#pragma once
#include <cmath>

#include "continuum/state.hpp"

namespace granshock::continuum {

inline void add_gravity(Cons& rate, const Cons& c, double gx, double gy) {
  rate[1] += c[0] * gx;
  rate[2] += c[0] * gy;
  rate[3] += c[1] * gx + c[2] * gy;
}

/// T after a step dt of pure cooling at rate gamma (the current cooling power per volume).
inline double cooled_temperature(double n, double T, double gamma, double dt) {
  const double C = gamma / (T * std::sqrt(T));
  const double s = std::sqrt(T) / (1.0 + C * dt * std::sqrt(T) / (3.0 * n));
  return s * s;
}

}  // namespace granshock::continuum
