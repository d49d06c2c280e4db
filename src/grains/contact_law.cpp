// SPDX-License-Identifier: MIT
#include "grains/contact_law.hpp"

#include <algorithm>
#include <cmath>

namespace granshock::grains {

double ContactLaw::restitution(double vn_abs) const {
  if (law == RestitutionLaw::constant || vn_abs >= v0) return e;
  // Bizon et al. 1998: e = 1 - B |v_n|^{3/4}, B = (1 - eps) v0^{-3/4}; continuous at v0.
  return 1.0 - (1.0 - e) * std::pow(vn_abs / v0, 0.75);
}

namespace {
// Shared tangential step (docs/theory.md 2.1 steps 5-6): J_t,stick = -(1+beta0) g_t / k_t and the
// Coulomb cap mu |J_n|.
inline Vec3 tangential_impulse(const ContactLaw& law, const Vec3& gt, double k_t, double jn_abs,
                               ContactResult& res) {
  const double gt_abs = norm(gt);
  if (gt_abs == 0.0) {
    res.beta_used = law.beta0;
    return {};
  }
  const double jt_stick = (1.0 + law.beta0) * gt_abs / k_t;  // magnitude
  if (jt_stick <= law.mu * jn_abs) {
    res.beta_used = law.beta0;
    return (-(1.0 + law.beta0) / k_t) * gt;
  }
  res.sliding = true;
  const double jt = law.mu * jn_abs;
  res.beta_used = -1.0 + jt * k_t / gt_abs;
  return (-jt / gt_abs) * gt;
}
}  // namespace

ContactResult collide_pair(const ContactLaw& law, double e, const Vec3& n, Vec3& vi, Vec3& wi,
                           Vec3& vj, Vec3& wj, double mi, double mj, double Ri, double Rj,
                           double Ii, double Ij) {
  ContactResult res;
  res.e_used = e;
  const double inv_m = 1.0 / mi + 1.0 / mj;
  const double gn = dot(vi - vj, n);  // rotation does not enter the normal component
  const double jn = -(1.0 + e) * gn / inv_m;
  Vec3 J = jn * n;
  if (!law.smooth()) {
    const Vec3 g = (vi - vj) - cross(Ri * wi + Rj * wj, n);
    const Vec3 gt = g - dot(g, n) * n;
    const double k_t = inv_m + Ri * Ri / Ii + Rj * Rj / Ij;
    const Vec3 Jt = tangential_impulse(law, gt, k_t, std::abs(jn), res);
    J += Jt;
    const Vec3 torque = cross(J, n);  // R (J x n) on both spheres: same sign (docs/theory.md 2.1.7)
    wi += (Ri / Ii) * torque;
    wj += (Rj / Ij) * torque;
  }
  vi += J / mi;
  vj -= J / mj;
  res.impulse = J;
  return res;
}

ContactResult collide_wall(const ContactLaw& law, double e, const Vec3& n, const Vec3& vw, Vec3& v,
                           Vec3& w, double m, double R, double I) {
  ContactResult res;
  res.e_used = e;
  const double gn = dot(v - vw, n);
  const double jn = -(1.0 + e) * gn * m;
  Vec3 J = jn * n;
  if (!law.smooth()) {
    const Vec3 g = (v - vw) - R * cross(w, n);
    const Vec3 gt = g - dot(g, n) * n;
    const double k_t = 1.0 / m + R * R / I;
    J += tangential_impulse(law, gt, k_t, std::abs(jn), res);
    w += (R / I) * cross(J, n);
  }
  v += J / m;
  res.impulse = J;
  return res;
}

}  // namespace granshock::grains
