// SPDX-License-Identifier: MIT
/// @file Event-time prediction under uniform gravity: one robust quadratic root routine serves
/// pair contacts (gravity cancels in the relative motion), plane walls and cell faces.
#pragma once
#include <cmath>
#include <limits>

#include "core/vec3.hpp"

namespace granshock::md {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// Earliest tau >= 0 at which f(tau) = c + b tau + a tau^2 / 2 crosses zero going down (f' < 0),
/// where f > 0 means "inside" (separated, inside the cell, in front of the wall). If f <= 0
/// already and f is decreasing (or flat and accelerating down), the answer is 0: an overlap from
/// round-off is resolved at once. If f <= 0 and f is increasing, the contact is now and the next
/// one is when f comes back down to where it is (c taken as 0: tau = -2b/a). Solving for f = 0
/// instead fails when the rise b^2/(2|a|) is smaller than the overlap |c|: no root, and a grain
/// bouncing off a wall or the wedge with a small speed against gravity sinks into it unseen
/// (the soak run's 0.016 sigma overlap with the wedge face after 1e9 events; the same holds for
/// a cell face, where the grain would leave its cell without a crossing). Returns +inf when
/// there is no such crossing.
///
/// The downward root of a quadratic is unique, tau = (-b - sqrt(D))/a with D = b^2 - 2ac; it is
/// evaluated in the cancellation-free form 2c/(-b + sqrt(D)) when b <= 0.
inline double downward_crossing(double c, double b, double a);

inline double downward_root(double c, double b, double a) {
  if (c <= 0.0) {
    if (b < 0.0 || (b == 0.0 && a < 0.0)) return 0.0;
    c = 0.0;  // separating from a (round-off) overlap: measured from here, see above
  }
  return downward_crossing(c, b, a);
}

/// The unique downward zero crossing of f at tau >= 0, with no shortcut for f(0) <= 0: used
/// where f(0) < 0 means "on the far side" rather than "overlapping" (a prism face seen from
/// behind its line).
inline double downward_crossing(double c, double b, double a) {
  if (a == 0.0) {
    if (b >= 0.0) return kNever;
    const double t = -c / b;
    return t >= 0.0 ? t : kNever;
  }
  const double disc = b * b - 2.0 * a * c;
  if (disc < 0.0) return kNever;
  const double sq = std::sqrt(disc);
  double t;
  if (b <= 0.0) {
    const double den = -b + sq;
    if (den == 0.0) return kNever;  // b = 0 and a c = 0: touching at the vertex, no crossing
    t = 2.0 * c / den;
  } else {
    t = (-b - sq) / a;
  }
  return t >= 0.0 ? t : kNever;
}

/// Time until two spheres at relative position dr, relative velocity dv touch at distance
/// `sigma` (sum of radii), or +inf. Gravity cancels in relative motion.
inline double pair_time(const Vec3& dr, const Vec3& dv, double sigma) {
  const double b = dot(dr, dv);
  if (b >= 0.0) return kNever;  // receding: fast exit, the common case
  return downward_root(norm2(dr) - sigma * sigma, 2.0 * b, 2.0 * norm2(dv));
}

}  // namespace granshock::md
