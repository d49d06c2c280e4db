// SPDX-License-Identifier: MIT
/// @file The continuum's state of one cell, in the two forms the method uses: primitive
/// (n, u, v, T) for reconstruction and the closures, conservative (rho, rho u, rho v, E) for the
/// update. Reduced units; T in energy units (k_B = 1); E = rho |u|^2 / 2 + (3/2) n T, the
/// translational energy of smooth spheres (docs/theory.md 3.1). A fifth variable E_z = n T_zz / 2
/// carries the out-of-plane part of the thermal energy for the thin cell's plates (plates.hpp,
/// docs/theory.md 3.5); it is advected with the flow and does not act on the other four unless
/// the plates are on (without them it stays 0).
#pragma once
#include <array>

namespace granshock::continuum {

struct Primitive {
  double n = 1, u = 0, v = 0, T = 1;  ///< number density, velocity, temperature (energy units)
  double Tz = 0;                      ///< out-of-plane temperature T_zz (plates only; else 0)
};

constexpr int kVars = 5;  ///< rho, rho u, rho v, E, E_z
using Cons =
    std::array<double, kVars>;  ///< rho, rho u, rho v, E, E_z (per unit area, reduced units)

inline Cons to_cons(const Primitive& p, double mass) {
  const double rho = mass * p.n;
  return {rho, rho * p.u, rho * p.v, 0.5 * rho * (p.u * p.u + p.v * p.v) + 1.5 * p.n * p.T,
          0.5 * p.n * p.Tz};
}

inline Primitive to_prim(const Cons& c, double mass) {
  Primitive p;
  p.n = c[0] / mass;
  p.u = c[1] / c[0];
  p.v = c[2] / c[0];
  p.T = (c[3] - 0.5 * (c[1] * c[1] + c[2] * c[2]) / c[0]) / (1.5 * p.n);
  p.Tz = c[4] / (0.5 * p.n);
  return p;
}

}  // namespace granshock::continuum
