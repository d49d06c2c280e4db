// SPDX-License-Identifier: MIT
#include "grains/effective_restitution.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace granshock::grains {

EffectiveRestitution effective_restitution(const ContactLaw& law, int samples, std::uint64_t seed) {
  if (samples < 1000) throw ConfigError("effective_restitution: at least 1000 samples");
  // every coefficient where it enters (a NaN friction gave e_eff = 0, restitution 2 gave 1.92)
  auto need = [](const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw ConfigError(fmt::format("effective_restitution: {} = {}: expected a number in [{}, {}]",
                                    name, v, lo, hi));
  };
  need("restitution", law.e, 0.0, 1.0);
  need("friction", law.mu, 0.0, 1e6);
  need("tangential_restitution", law.beta0, -1.0, 1.0);
  EffectiveRestitution out;
  out.samples = samples;
  if (law.smooth()) {  // no tangential impulse: the operator is the smooth one
    out.e_eff = law.e;
    return out;
  }
  // unit draws, reused for every trial rotational temperature (common random numbers: the
  // balance is a smooth function of r and the bisection converges)
  struct Draw {
    Vec3 n, vi, vj, wi, wj;
  };
  std::vector<Draw> d(static_cast<std::size_t>(samples));
  Rng rng(RngPurpose::effective_restitution, seed);
  auto gauss = [&] { return Vec3{rng.normal(), rng.normal(), rng.normal()}; };
  for (auto& x : d) {
    Vec3 n = gauss();
    n = n / std::sqrt(dot(n, n));
    x = {n, gauss(), gauss(), gauss(), gauss()};
    if (dot(x.vi - x.vj, n) > 0) x.n = -1.0 * n;  // approaching: (v_i - v_j).n < 0
  }
  const double m = 1.0, R = 0.5, I = 0.4 * m * R * R;  // T_trans = 1: velocities ~ N(0, 1)
  struct Moments {
    double rot = 0, trans = 0, gn2 = 0;
  };
  auto moments = [&](double r, std::size_t k0, std::size_t k1) {
    const double ws = std::sqrt(r / I);  // angular velocity scale at T_rot = r
    Moments mo;
    for (std::size_t k = k0; k < k1; ++k) {
      Vec3 vi = d[k].vi, vj = d[k].vj, wi = ws * d[k].wi, wj = ws * d[k].wj;
      const double gn = dot(vi - vj, d[k].n), w = std::abs(gn);  // collision-rate weight
      const double et = 0.5 * m * (dot(vi, vi) + dot(vj, vj)),
                   er = 0.5 * I * (dot(wi, wi) + dot(wj, wj));
      collide_pair(law, law.e, d[k].n, vi, wi, vj, wj, m, m, R, R, I, I);
      mo.trans += w * (0.5 * m * (dot(vi, vi) + dot(vj, vj)) - et);
      mo.rot += w * (0.5 * I * (dot(wi, wi) + dot(wj, wj)) - er);
      mo.gn2 += w * gn * gn;
    }
    return mo;
  };
  const std::size_t N = d.size();
  double lo = 1e-6, hi = 20.0;  // rotation gains energy at lo, loses at hi
  if (moments(lo, 0, N).rot <= 0 || moments(hi, 0, N).rot >= 0)
    throw SimulationError(
        "effective_restitution: no rotational balance between T_rot/T = 1e-6 and 20");
  for (int it = 0; it < 60 && hi - lo > 1e-10 * hi; ++it) {
    const double mid = std::sqrt(lo * hi);
    (moments(mid, 0, N).rot > 0 ? lo : hi) = mid;
  }
  const double r = std::sqrt(lo * hi);
  out.rotational_ratio = r;
  auto e_of = [&](const Moments& mo) {
    return std::sqrt(std::max(0.0, 1.0 + mo.trans / (0.25 * m * mo.gn2)));
  };
  out.e_eff = e_of(moments(r, 0, N));
  // standard error from 20 batches at the balance point
  const int B = 20;
  double s1 = 0, s2 = 0;
  for (int b = 0; b < B; ++b) {
    const double e = e_of(moments(r, N * b / B, N * (b + 1) / B));
    s1 += e;
    s2 += e * e;
  }
  out.stderr_ = std::sqrt(std::max(0.0, (s2 / B - (s1 / B) * (s1 / B)) / (B - 1)));
  return out;
}

}  // namespace granshock::grains
