// SPDX-License-Identifier: MIT
/// @file The granular equation of state of smooth inelastic spheres and its sound speed
/// (docs/theory.md 4): p = n T Z with Z = 1 + 2 (1 + e) nu g0(nu), nu = n pi sigma^3 / 6, and the
/// adiabatic sound speed c^2 = (T/m) [Z + nu dZ/dnu + (2/3) Z^2] of a gas with three
/// translational degrees of freedom. The one place the volume fraction is computed from n.
///
/// REFERENCES
/// - J. T. Jenkins & M. W. Richman, Phys. Fluids 28, 3485 (1985): the equation of state.
/// - N. F. Carnahan & K. E. Starling, J. Chem. Phys. 51, 635 (1969): g0.
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "continuum/closure.hpp"
#include "core/spheres.hpp"

namespace granshock::continuum {

struct Eos {
  double mass = 1, diameter = 1, restitution = 1;
  RadialDistribution g0_form = RadialDistribution::carnahan_starling;

  /// nu = n pi sigma^3 / 6
  double volume_fraction(double n) const { return granshock::volume_fraction(n, diameter); }
  double pressure(double n, double T) const {
    const double nu = volume_fraction(n);
    return n * T * (1.0 + 2.0 * (1.0 + restitution) * nu * g0(g0_form, nu));
  }
  double sound_speed(double n, double T) const { return pressure_and_sound_speed(n, T).second; }
  /// Both at once, from one evaluation of g0 and its derivative (a Riemann flux needs both on
  /// each side of every face); the same values as pressure() and sound_speed() bit for bit.
  std::pair<double, double> pressure_and_sound_speed(double n, double T) const {
    const double nu = volume_fraction(n);
    const double g = g0(g0_form, nu), dg = dg0_dnu(g0_form, nu), k = 2.0 * (1.0 + restitution);
    const double Z = 1.0 + k * nu * g, nudZ = k * nu * (g + nu * dg);
    const double p = n * T * (1.0 + 2.0 * (1.0 + restitution) * nu * g);
    return {p, std::sqrt(std::max(T, 0.0) / mass * (Z + nudZ + (2.0 / 3.0) * Z * Z))};
  }
};

}  // namespace granshock::continuum
