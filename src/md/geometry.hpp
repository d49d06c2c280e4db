// SPDX-License-Identifier: MIT
/// @file Fixed and moving geometry that spheres collide with. The set is closed: a
/// `std::variant` of primitives, each with `time_to_contact`, `contact_normal` and `gap`: plane
/// walls (optionally moving, like a piston) and convex polygonal prisms spanning the gap (the
/// wedge, with its faces and edges; md/prism.hpp).
#pragma once
#include <string>
#include <variant>
#include <vector>

#include "grains/contact_law.hpp"
#include "md/predict.hpp"
#include "md/prism.hpp"

namespace granshock::md {

/// An infinite plane n.x = offset + (n.V) t; the gas is on the side n points to.
struct PlaneWall {
  std::string name;
  Vec3 normal{0, 0, 1};  ///< unit normal pointing into the gas
  double offset = 0.0;   ///< n.x of the plane at t = 0 [sigma]
  Vec3 velocity{};       ///< wall velocity [sigma/tau]
  grains::ContactLaw law;

  double position(double t) const { return offset + dot(normal, velocity) * t; }
  /// Time from `t` until a sphere of radius R at r with velocity v (acceleration g) touches.
  double time_to_contact(const Vec3& r, const Vec3& v, const Vec3& g, double R, double t) const {
    const double c = dot(normal, r) - position(t) - R;
    return downward_root(c, dot(normal, v - velocity), dot(normal, g));
  }
  Vec3 contact_normal(const Vec3& /*r*/) const { return normal; }
  /// Signed gap between the sphere surface and the wall (negative = overlap).
  double gap(const Vec3& r, double R, double t) const { return dot(normal, r) - position(t) - R; }
};

using Obstacle = std::variant<PlaneWall, Prism2D>;

/// Obstacles of finite extent are only tested by particles in cells near them.
inline bool is_local(const Obstacle& o) { return std::holds_alternative<Prism2D>(o); }

inline const grains::ContactLaw& law_of(const Obstacle& o) {
  return std::visit([](const auto& w) -> const grains::ContactLaw& { return w.law; }, o);
}
inline const std::string& name_of(const Obstacle& o) {
  return std::visit([](const auto& w) -> const std::string& { return w.name; }, o);
}

}  // namespace granshock::md
