// SPDX-License-Identifier: MIT
/// @file The Navier-Stokes stress and the heat flux through one face (docs/theory.md 3):
///   tau = eta (grad u + grad u^T - (2/3) div u I) + lambda div u I,
///   q = -kappa grad T - mu_n grad n   (mu_n: Garzo-Dufty's density-gradient term, set B; 0 in A),
/// with the transport coefficients at the mean of the two cells' states, the normal derivatives
/// across the face and the tangential ones averaged from both cells (second-order central
/// differences on the uniform grid). The flux of momentum is -tau . n, of energy -(tau . u) . n + q
/// . n.
///
/// Where the gas is so dilute that its mean free path exceeds the grid (the near-vacuum wake),
/// the coefficients are scaled by (n / n_vacuum)^2 (`damp_in_vacuum`): the continuum fluxes are
/// meaningless there, and their explicit step limit (diffusivity ~ 1/n) would stall the run.
///
/// REFERENCES
/// - J. T. Jenkins & M. W. Richman, Phys. Fluids 28, 3485 (1985): the constitutive relations.
/// - V. Garzo & J. W. Dufty, PRE 59, 5895 (1999): mu_n.
#pragma once
#include <algorithm>

#include "grains/kinetic_theory.hpp"
#include "continuum/state.hpp"

namespace granshock::continuum {

inline void damp_in_vacuum(grains::Transport& t, double n, double n_vacuum) {
  if (!(n < n_vacuum)) return;
  const double r = n / n_vacuum, r2 = r * r;
  t.shear *= r2;
  t.bulk *= r2;
  t.conductivity *= r2;
  t.mu_n *= r2;
}

/// Velocity gradient at the face and the normal derivatives of T and n across it.
struct FaceGradient {
  double ux, uy, vx, vy, dn_T, dn_n;
};

/// Adds the viscous and heat flux of a face with normal dir (0: x, 1: y) to F, at face state f;
/// returns the largest diffusivity there (momentum or heat), for the explicit step limit.
inline double add_viscous_flux(Cons& F, int dir, const Primitive& f, const grains::Transport& t,
                               const FaceGradient& g, double mass) {
  const double div = g.ux + g.vy;
  const double txx = t.shear * (2 * g.ux - (2.0 / 3.0) * div) + t.bulk * div;
  const double tyy = t.shear * (2 * g.vy - (2.0 / 3.0) * div) + t.bulk * div;
  const double txy = t.shear * (g.uy + g.vx);
  const double qn = -t.conductivity * g.dn_T - t.mu_n * g.dn_n;
  if (dir == 0) {
    F[1] -= txx;
    F[2] -= txy;
    F[3] += -(txx * f.u + txy * f.v) + qn;
  } else {
    F[1] -= txy;
    F[2] -= tyy;
    F[3] += -(txy * f.u + tyy * f.v) + qn;
  }
  const double rho = mass * f.n;
  return std::max(((4.0 / 3.0) * t.shear + t.bulk) / rho, t.conductivity / (1.5 * f.n));
}

}  // namespace granshock::continuum
