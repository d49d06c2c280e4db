// SPDX-License-Identifier: MIT
/// @file What grains of a Maxwellian gas receive from a flat wall of Walton coefficients, per
/// collision, averaged over the flux-weighted normal speeds (docs/theory.md 5.4). Used by the
/// kinetic wedge wall (immersed_wall.hpp) and by the glass plates of the thin cell (plates.hpp).
///
/// A grain of normal speed v (toward the wall) and contact velocity c receives the normal impulse
/// (1 + e) m v and the tangential impulse m min(a v, b) against c, a = mu (1 + e) (sliding),
/// b = K |c|, K = (1 + beta0) q / (1 + q) (sticking; I = q m R^2). Over the flux-weighted speeds
/// p(v) = (v / theta) exp(-v^2 / 2 theta), theta = T / m, with S = b / (a sqrt theta):
///   <min(a v, b)>   = a sqrt(theta) [sqrt(pi/2) erf(S / sqrt 2) - S e^{-S^2/2}] + b e^{-S^2/2},
///   <min(a v, b)^2> = a^2 theta [2 - (S^2 + 2) e^{-S^2/2}] + b^2 e^{-S^2/2}.
/// The contact velocity is taken as the gas's slip (thermal fluctuations of c and spin neglected).
///
/// REFERENCES
/// - O. R. Walton, in Particulate Two-Phase Flow (1993): the sliding/sticking collision rule.
/// - docs/theory.md 5.4: the derivation and its tests.
#pragma once
#include <cmath>
#include <numbers>

namespace granshock::continuum {

/// The wall's own Walton coefficients and the grains' inertia factor q (I = q m R^2).
struct WallCoefficients {
  double e = 1.0, mu = 0.0, beta0 = -1.0, inertia = 0.4;
  double sliding() const { return mu * (1.0 + e); }
  double sticking() const { return beta0 > -1.0 ? (1.0 + beta0) * inertia / (1.0 + inertia) : 0.0; }
};

/// Per collision, per unit mass: the mean tangential impulse <min(a v, b)> and its mean square.
struct TangentialMoments {
  double mean = 0, square = 0;
};

inline TangentialMoments tangential_moments(const WallCoefficients& w, double theta, double slip) {
  const double a = w.sliding(), b = w.sticking() * std::abs(slip);
  if (!(a > 0) || !(b > 0) || !(theta > 0)) return {};
  const double st = std::sqrt(theta), S = b / (a * st);
  // beyond S = 9 every contact slides to round-off: e^{-S^2/2} < 3e-18 and erf(S/sqrt 2) = 1 in
  // double precision (the fast stream between the plates: S ~ 10-20), so skip exp and erf
  if (S > 9.0) return {a * st * std::sqrt(0.5 * std::numbers::pi), 2.0 * a * a * theta};
  const double E = std::exp(-0.5 * S * S);
  return {
      a * st * (std::sqrt(0.5 * std::numbers::pi) * std::erf(S / std::sqrt(2.0)) - S * E) + b * E,
      a * a * theta * (2.0 - (S * S + 2.0) * E) + b * b * E};
}

}  // namespace granshock::continuum
