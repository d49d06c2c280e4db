// SPDX-License-Identifier: MIT
/// @file The granular equation of state of smooth inelastic spheres and its sound speed
/// (docs/theory.md 4): p = n T Z with Z = 1 + 2 (1 + e) nu g0(nu), nu = n pi sigma^3 / 6, and the
/// adiabatic sound speed c^2 = (T/m) [Z + nu dZ/dnu + (2/3) Z^2] of a gas with three
/// translational degrees of freedom. The one place the volume fraction is computed from n.
/// Between the thin cell's plates (`slab` set, docs/theory.md 3.6) the pressure that acts in the
/// plane is the in-plane one of thin_cell.hpp, n T_in plus the slab's collisional transfer, and
/// the sound speed that of in-plane compressions with T_zz carried with the flow.
///
/// REFERENCES
/// - J. T. Jenkins & M. W. Richman, Phys. Fluids 28, 3485 (1985): the equation of state.
/// - N. F. Carnahan & K. E. Starling, J. Chem. Phys. 51, 635 (1969): g0.
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "grains/kinetic_theory.hpp"
#include "continuum/state.hpp"
#include "continuum/thin_cell.hpp"
#include "core/spheres.hpp"

namespace granshock::continuum {

struct Eos {
  double mass = 1, diameter = 1, restitution = 1;
  grains::RadialDistribution g0_form = grains::RadialDistribution::carnahan_starling;
  bool slab = false;      ///< the in-plane pressure of grains between plates (thin_cell.hpp)
  SlabGeometry geometry;  ///< the plates' gap (with `slab`)

  /// nu = n pi sigma^3 / 6
  double volume_fraction(double n) const { return granshock::volume_fraction(n, diameter); }
  double pressure(double n, double T) const {
    const double nu = volume_fraction(n);
    return n * T * (1.0 + 2.0 * (1.0 + restitution) * nu * grains::g0(g0_form, nu));
  }
  double sound_speed(double n, double T) const { return pressure_and_sound_speed(n, T).second; }
  /// Both at once, from one evaluation of g0 and its derivative (a Riemann flux needs both on
  /// each side of every face); the same values as pressure() and sound_speed() bit for bit.
  std::pair<double, double> pressure_and_sound_speed(double n, double T) const {
    const double nu = volume_fraction(n);
    const double g = grains::g0(g0_form, nu), dg = grains::dg0_dnu(g0_form, nu),
                 k = 2.0 * (1.0 + restitution);
    const double Z = 1.0 + k * nu * g, nudZ = k * nu * (g + nu * dg);
    const double p = n * T * (1.0 + 2.0 * (1.0 + restitution) * nu * g);
    return {p, std::sqrt(std::max(T, 0.0) / mass * (Z + nudZ + (2.0 / 3.0) * Z * Z))};
  }
  /// The pressure acting in the plane and the sound speed of a state: the 3-D ones above, or
  /// between plates (`slab`) p = n T_in K + n T_zz L with K = 1 + a_in G, L = a_z G, G = 2 (1 + e)
  /// nu g0, and for an in-plane compression at constant E_z / rho (two degrees of freedom, T_zz
  /// frozen: dT_in / dn = p / n^2) c^2 = [T_in (K + nu dK/dnu) + K p / n + T_zz nu dL/dnu + T_zz L]
  /// / m.
  std::pair<double, double> pressure_and_sound_speed(const Primitive& q) const {
    if (!slab) return pressure_and_sound_speed(q.n, q.T);
    const double nu = volume_fraction(q.n);
    const double g = grains::g0(g0_form, nu), dg = grains::dg0_dnu(g0_form, nu),
                 k = 2.0 * (1.0 + restitution);
    const double G = k * nu * g, nudG = k * nu * (g + nu * dg);
    const double Tz = std::max(q.Tz, 0.0), Tin = std::max(0.5 * (3.0 * q.T - Tz), 0.0);
    const double ai = geometry.pressure_weight_in(), az = geometry.pressure_weight_z();
    const double K = 1.0 + ai * G, L = az * G;
    const double p = q.n * (Tin * K + Tz * L);
    const double c2 =
        (Tin * (K + ai * nudG) + K * (Tin * K + Tz * L) + Tz * (L + az * nudG)) / mass;
    return {p, std::sqrt(std::max(c2, 0.0))};
  }
};

}  // namespace granshock::continuum
