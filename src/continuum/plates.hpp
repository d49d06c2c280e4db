// SPDX-License-Identifier: MIT
/// @file The glass plates of the thin cell in the depth-averaged continuum (docs/theory.md 3.5):
/// the friction drag on the in-plane momentum and what the plate collisions do to the energy.
///
/// METHOD. Grains between plates a gap h apart move with their centres in a slab w = h - sigma
/// wide and hit a plate f = <|v_z|> / w = sqrt(2 theta_z / pi) / w times per unit time (free
/// flight across the slab; theta_z = T_zz / m), with normal speeds distributed as the flux-weighted
/// Maxwellian of T_zz. Each collision is Walton's with the plates' e, mu, beta0 and contact
/// velocity the grain's own in-plane velocity v_t (a Maxwellian of T_inplane about u; spin
/// neglected): per unit volume, with the moments m1(c), m2(c) of the tangential impulse per unit
/// mass at contact speed c from walton_wall.hpp, averaged over v_t by Gauss-Hermite quadrature,
///   drag on the momentum      -rho f <m1(|v_t|) v_t/|v_t|>   (sliding, |u| >> thermal:
///                                                            rho mu (1 + e) theta_z / w along -u),
///   energy                    -rho f [<m1 |v_t| - m2/2> + (1 - e^2) theta_z]:
/// friction always takes translational energy (m1 <= K c, K < 2); at rest it cools the in-plane
/// motion without a net force. T_zz is the state's own
/// (the fifth variable E_z = n T_zz / 2, state.hpp): the solver adds the normal loss to E_z, and
/// what the pair collisions give it: the slab's exchange (thin_cell.hpp, the default) or a
/// relaxation toward T at the 3-D rate p / eta (`slab_collisions` false); `alpha` = T_zz /
/// T_inplane only sets the inlet's T_zz.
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
  double gap = 1.6;      ///< plate separation h [sigma]: the centres' slab is h - diameter wide
  WallCoefficients law;  ///< the plates' e, mu, beta0
  double alpha = 0.8;    ///< T_zz / T_inplane of the inlet (the imposed states)
  /// the pair collisions of the slab (thin_cell.hpp, docs/theory.md 3.6): the in-plane pressure,
  /// the cooling and T_zz's exchange of grains between the plates; false: the 3-D pressure of
  /// the mean T, 3-D cooling and T_zz relaxing at the Maxwell rate p / eta (the earlier model)
  bool slab_collisions = true;
};

/// The plates' sources per unit volume at a cell state (reduced units).
struct PlateRates {
  double fx = 0, fy = 0;      ///< force on the momentum
  double energy = 0;          ///< rate of change of the total energy E
  double drag_work = 0;       ///< -(f . u) >= 0: the part of -energy that is the drag's work
  double z_energy = 0;        ///< the out-of-plane energy E_z's part: the normal loss
  double collision_rate = 0;  ///< plate collisions per grain and unit time
  double stick_rate = 0;      ///< the sticking regime's relaxation rate of |u| (explicit limit)
};

/// T_zz of a state with T_zz = alpha T_inplane: T = (2 T_inplane + T_zz)/3 gives 3 alpha T / (2 +
/// alpha).
inline double closure_Tz(double alpha, double T) {
  return 3.0 * alpha * std::max(T, 0.0) / (2.0 + alpha);
}

/// Gauss-Hermite rule for a standard normal variable (8 nodes, exact for polynomials to degree 15;
/// numpy.polynomial.hermite_e.hermegauss(8), weights over sqrt(2 pi)).
inline constexpr double kHermiteNode[8] = {
    -4.1445471861258945, -2.8024858612875416, -1.636519042435108, -0.5390798113513751,
    0.5390798113513751,  1.636519042435108,   2.8024858612875416, 4.1445471861258945};
inline constexpr double kHermiteWeight[8] = {
    1.1261453837536777e-04, 9.6352201207882662e-03, 1.1723990766175905e-01, 3.7301225767907736e-01,
    3.7301225767907736e-01, 1.1723990766175905e-01, 9.6352201207882662e-03, 1.1261453837536777e-04};

inline PlateRates plate_rates(const PlateSpec& p, const Primitive& q, double mass,
                              double diameter) {
  PlateRates r;
  if (!p.on || !(q.n > 0) || !(q.T > 0)) return r;
  const double theta_z = std::max(q.Tz, 0.0) / mass, w = p.gap - diameter;
  const double theta_p = std::max(0.5 * (3.0 * q.T - q.Tz), 0.0) / mass;  // in-plane, per component
  const double f = std::sqrt(2.0 * theta_z / std::numbers::pi) / w;
  const double rho = mass * q.n;
  // Each grain's own contact velocity is its in-plane velocity v_t = u + sqrt(theta_p) xi (a 2-D
  // Maxwellian, independent of the flux-weighted v_z): average the impulse -m min(a v_z, K|v_t|)
  // along v_t/|v_t| and the energy it takes, m [min |v_t| - min^2/2], over both (8 x 8 nodes).
  const double st = std::sqrt(theta_p);
  double jx = 0, jy = 0, loss = 0;
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      const double vx = q.u + st * kHermiteNode[a], vy = q.v + st * kHermiteNode[b];
      const double c =
          std::sqrt(vx * vx + vy * vy);  // not hypot: 15 % of the run, and no overflow here
      if (!(c > 0)) continue;
      const double wgt = kHermiteWeight[a] * kHermiteWeight[b];
      const TangentialMoments m = tangential_moments(p.law, theta_z, c);
      jx -= wgt * m.mean * vx / c;
      jy -= wgt * m.mean * vy / c;
      loss += wgt * (m.mean * c - 0.5 * m.square);
    }
  r.fx = rho * f * jx;
  r.fy = rho * f * jy;
  r.drag_work = -(r.fx * q.u + r.fy * q.v);
  r.z_energy = -rho * f * (1.0 - p.law.e * p.law.e) * theta_z;
  r.energy = r.z_energy - rho * f * loss;
  r.collision_rate = f;
  r.stick_rate = p.law.sliding() > 0 ? f * p.law.sticking() : 0.0;
  return r;
}

}  // namespace granshock::continuum
