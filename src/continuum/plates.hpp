// SPDX-License-Identifier: MIT
/// @file The glass plates of the thin cell in the depth-averaged continuum (docs/theory.md 3.5):
/// the friction drag on the in-plane momentum and what the plate collisions do to the energy.
///
/// METHOD. Grains between plates a gap h apart move with their centres in a slab w = h - sigma
/// wide and hit a plate f = <|v_z|> / w = sqrt(2 theta_z / pi) / w times per unit time (free
/// flight across the slab; theta_z = T_zz / m), with normal speeds distributed as the flux-weighted
/// Maxwellian of T_zz. Each collision is Walton's with the plates' e, mu, beta0 and contact
/// velocity u (the mean in-plane flow; the plates are at rest): per unit volume, with the moments
/// <J_t> and <J_t^2> of the tangential impulse per unit mass from walton_wall.hpp,
///   drag on the momentum      -rho f <J_t> u/|u|     (sliding: rho mu (1 + e) theta_z / w),
///   energy                    -rho f [<J_t> |u| + (1 - e^2) theta_z - <J_t^2>/2]:
/// the drag's work on the mean flow, the normal restitution's loss of out-of-plane energy, and the
/// fluctuation energy the random tangential kicks give back (in-plane). T_zz is the state's own
/// (the fifth variable E_z = n T_zz / 2, state.hpp): the solver adds the normal loss to E_z and
/// relaxes T_zz toward T at the rate p / eta of the pair collisions; `alpha` = T_zz / T_inplane
/// only sets the inlet's T_zz.
///
/// REFERENCES
/// - docs/theory.md 3.5: the derivation, the closure, and the tests.
/// - Rericha et al., PRL 88, 014302 (2002): "a two-dimensional model for frictional drag does not
///   exist"; their MD with plate friction mu = 0.15 (the experiment's stand-in).
#pragma once
#include <cmath>
#include <numbers>

#include "continuum/state.hpp"
#include "continuum/walton_wall.hpp"

namespace granshock::continuum {

struct PlateSpec {
  bool on = false;
  double gap = 1.6;        ///< plate separation h [sigma]
  double diameter = 1.0;   ///< grain diameter [sigma]: the centres' slab is h - diameter wide
  WallCoefficients law;    ///< the plates' e, mu, beta0
  double alpha = 0.8;      ///< T_zz / T_inplane of the inlet (the imposed states)
};

/// The plates' sources per unit volume at a cell state (reduced units).
struct PlateRates {
  double fx = 0, fy = 0;       ///< force on the momentum
  double energy = 0;           ///< rate of change of the total energy E
  double drag_work = 0;        ///< -(f . u) >= 0: the part of -energy that is the drag's work
  double z_energy = 0;         ///< the out-of-plane energy E_z's part: the normal loss
  double collision_rate = 0;   ///< plate collisions per grain and unit time
  double stick_rate = 0;       ///< the sticking regime's relaxation rate of |u| (explicit limit)
};

/// T_zz of a state with T_zz = alpha T_inplane: T = (2 T_inplane + T_zz)/3 gives 3 alpha T / (2 + alpha).
inline double closure_Tz(double alpha, double T) { return 3.0 * alpha * std::max(T, 0.0) / (2.0 + alpha); }

inline PlateRates plate_rates(const PlateSpec& p, const Primitive& q, double mass) {
  PlateRates r;
  if (!p.on || !(q.n > 0) || !(q.T > 0)) return r;
  const double theta_z = std::max(q.Tz, 0.0) / mass, w = p.gap - p.diameter;
  const double f = std::sqrt(2.0 * theta_z / std::numbers::pi) / w;
  const double speed = std::hypot(q.u, q.v), rho = mass * q.n;
  const TangentialMoments m = tangential_moments(p.law, theta_z, speed);
  if (speed > 0) {
    r.fx = -rho * f * m.mean * q.u / speed;
    r.fy = -rho * f * m.mean * q.v / speed;
  }
  r.drag_work = rho * f * m.mean * speed;
  r.z_energy = -rho * f * (1.0 - p.law.e * p.law.e) * theta_z;
  r.energy = -r.drag_work + r.z_energy + rho * f * 0.5 * m.square;
  r.collision_rate = f;
  r.stick_rate = p.law.sliding() > 0 ? f * p.law.sticking() : 0.0;
  return r;
}

}  // namespace granshock::continuum
