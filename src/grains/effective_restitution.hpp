// SPDX-License-Identifier: MIT
/// @file The effective restitution of rough frictional spheres: the coefficient e_eff that smooth
/// spheres would need to lose translational fluctuation energy at the same rate per collision
/// as Walton's operator (e, mu, beta0) does when the rotational temperature is in balance
/// (collisions feed rotation as much as they take from it). This is the definition of Jenkins &
/// Zhang (2002), who expanded it for small mu; here it is evaluated on granshock's own
/// collision operator (md::collide_pair) by Monte Carlo over Maxwellian pairs, without the
/// small-mu expansion, so it holds at the paper's mu = 0.15 (docs/theory.md 10).
///
/// 1 - e_eff^2 = -<dE_trans>_c / ((m/4) <g_n^2>_c) at T_rot/T_trans = r*, where <.>_c weights
/// each pair by its collision rate |g_n| and r* solves <dE_rot>_c = 0. For mu = 0 (or beta0 =
/// -1) the operator is smooth and e_eff = e exactly.
///
/// REFERENCES
/// - J. T. Jenkins & C. Zhang, Phys. Fluids 14, 1228 (2002): the definition through the
///   balance of rotational energy, and its small-friction expansion.
/// - O. R. Walton, in Particulate Two-Phase Flow (ed. Roco, 1993): the collision operator.
/// - K. Chialvo & S. Sundaresan, Phys. Fluids 25, 070603 (2013): the empirical fit
///   e_eff = e - (3/2) mu exp(-3 mu) from simulations of sheared frictional spheres, compared in
///   docs/theory.md 10.
#pragma once
#include <cstdint>

#include "grains/contact_law.hpp"

namespace granshock::grains {

struct EffectiveRestitution {
  double e_eff = 1.0;           ///< effective normal restitution for a smooth-sphere theory
  double rotational_ratio = 0;  ///< T_rot / T_trans at the rotational balance
  double stderr_ = 0;           ///< Monte Carlo standard error of e_eff (batch means)
  int samples = 0;
};

/// e_eff of `law` (constant restitution; solid spheres, I = m sigma^2 / 10) from `samples`
/// Maxwellian pairs drawn with `seed` (deterministic).
EffectiveRestitution effective_restitution(const ContactLaw& law, int samples = 200000,
                                           std::uint64_t seed = 2002);

}  // namespace granshock::grains
