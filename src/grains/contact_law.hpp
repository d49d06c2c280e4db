// SPDX-License-Identifier: MIT
/// @file Walton's collision operator for rough inelastic spheres (sphere-sphere and
/// sphere-wall), with constant or velocity-dependent normal restitution.
///
/// This file carries the contract every contact law follows: it is a pure function of the
/// pre-collision state, returns the impulse J on particle i (-J on j), and updates the velocities
/// and angular velocities in place. The engine never computes impulses itself.
///
/// REFERENCES
/// - O. R. Walton, in Particulate Two-Phase Flow (ed. Roco, 1993): e, mu, beta0 model.
/// - S. Luding et al., PRE 58, 3416 (1998): the same beta rule.
/// - C. Bizon et al., PRL 80, 57 (1998): e(v_n) = 1 - B |v_n|^{3/4} below v0.
/// - docs/theory.md section 2 for the impulse algebra (re-derived there).
#pragma once
#include "core/vec3.hpp"

namespace granshock::grains {

enum class RestitutionLaw { constant, bizon };

/// Coefficients of one contact type (particle-particle, or one wall).
struct ContactLaw {
  double e = 1.0;       ///< normal restitution [-]; for `bizon`, the high-speed value epsilon
  double mu = 0.0;      ///< Coulomb friction coefficient [-]
  double beta0 = -1.0;  ///< tangential restitution of sticking contacts [-]: -1 smooth, +1 rough
  RestitutionLaw law = RestitutionLaw::constant;
  double v0 = 1.0;  ///< Bizon crossover speed [sigma/tau]; docs/theory.md 2.3 uses sqrt(g sigma)

  /// True when no tangential impulse can arise (beta0 = -1 or mu = 0).
  bool smooth() const { return beta0 == -1.0 || mu == 0.0; }
  /// Normal restitution at normal impact speed |v_n|.
  double restitution(double vn_abs) const;
};

/// What a collision did, for observers and bookkeeping.
struct ContactResult {
  Vec3 impulse;           ///< impulse on particle i (on the sphere, for walls) [m sigma/tau]
  double e_used = 1.0;    ///< normal restitution applied
  double beta_used = -1;  ///< effective tangential restitution applied
  bool sliding = false;   ///< Coulomb limit reached
};

/// Sphere-sphere collision. n points from j to i; g_n = (v_i - v_j).n must be < 0 (approaching).
/// `e` is the restitution to apply (the caller evaluates the law and any TC-model override).
/// Masses m, radii R, moments of inertia I = q m R^2.
ContactResult collide_pair(const ContactLaw& law, double e, const Vec3& n, Vec3& vi, Vec3& wi,
                           Vec3& vj, Vec3& wj, double mi, double mj, double Ri, double Rj,
                           double Ii, double Ij);

/// Sphere-wall collision against an infinite-mass wall moving with velocity `vw`, n pointing
/// from the wall toward the sphere centre.
ContactResult collide_wall(const ContactLaw& law, double e, const Vec3& n, const Vec3& vw, Vec3& v,
                           Vec3& w, double m, double R, double I);

}  // namespace granshock::grains
