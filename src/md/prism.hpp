// SPDX-License-Identifier: MIT
/// @file A convex polygonal prism spanning the whole gap (along z): the paper's wedge. A sphere
/// touches it when the in-plane (x, y) distance from its centre to the polygon equals its radius.
/// Faces give a quadratic in time (the distance to a line is linear in position); edges of the
/// prism (polygon vertices in the plane) give a quartic under in-plane gravity, solved by robust
/// bracketing: the quartic's monotone pieces are found from the roots of its derivatives, and the
/// first downward crossing is bisected to full precision.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "grains/contact_law.hpp"
#include "md/predict.hpp"

namespace granshock::md {

struct Vec2 {
  double x = 0, y = 0;
};

/// Earliest t >= 0 at which p(t) = c[0] + c[1] t + ... + c[4] t^4 crosses zero going down, with
/// p > 0 meaning "apart". p(0) <= 0 with p'(0) < 0 gives 0 (an overlap is resolved at once).
double first_downward_root(const std::array<double, 5>& c);

struct Prism2D {
  std::string name;
  std::vector<Vec2> vertices;  ///< counter-clockwise, convex, in the (x, y) plane [sigma]
  grains::ContactLaw law;
  Vec3 velocity{};  ///< static

  /// Time from `t` until a sphere of radius R at r with velocity v (acceleration g) touches.
  /// With a finite `horizon` the caller needs no contact later than it: an edge the centre cannot
  /// come within R of by then is not solved for (its quartic is most of the cost), and a centre
  /// that far from the whole polygon (beyond one face's line) returns at once, so a contact
  /// later than `horizon` may be missed; any earlier one is found exactly as without it.
  double time_to_contact(const Vec3& r, const Vec3& v, const Vec3& g, double R, double t,
                         double horizon = kNever) const;
  /// Unit normal from the nearest boundary point toward the sphere centre (z component 0).
  Vec3 contact_normal(const Vec3& r) const;
  /// Signed gap between sphere surface and prism (negative = overlap).
  double gap(const Vec3& r, double R, double t) const;
  /// Signed in-plane distance from (x, y) to the polygon (negative inside).
  double signed_distance(double x, double y) const;
  /// In-plane bounding box, lower-left and upper-right corners.
  std::pair<Vec2, Vec2> bounds() const;
};

/// The wedge of the paper: apex up at `tip`, total height H, half-angle theta (radians).
Prism2D make_wedge(Vec2 tip, double height, double half_angle, const grains::ContactLaw& law,
                   std::string name = "wedge");

}  // namespace granshock::md
