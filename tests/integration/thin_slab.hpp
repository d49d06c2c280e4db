// SPDX-License-Identifier: MIT
/// @file The thin cell without a wedge, for the tests that check the slab's collision geometry
/// (dsmc_test.cpp, thin_cell_md_test.cpp): hard spheres between two smooth elastic plates.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/rng.hpp"
#include "md/engine.hpp"

namespace granshock::test {

struct ThinSlab {
  md::SystemSpec spec;
  std::vector<md::ParticleState> particles;
};

/// N spheres (sigma = 1) between plates `gap` apart, periodic L x L in the plane with L set by
/// the volume fraction nu over the gap, placed by random sequential addition (the MD needs no
/// overlaps); velocities Gaussian with T_in per in-plane component and T_z out of plane (m = 1).
inline ThinSlab thin_slab(int N, double nu, double gap, std::uint64_t seed, double T_in = 1.0,
                          double T_z = 1.0) {
  const double L = std::sqrt(N * std::numbers::pi / 6.0 / nu / gap);
  ThinSlab s;
  s.spec.box_lo = {0, 0, 0};
  s.spec.box_hi = {L, L, gap};
  s.spec.periodic = {true, true, false};
  md::PlaneWall lo, hi;
  lo.normal = {0, 0, 1};
  hi.normal = {0, 0, -1};
  hi.offset = -gap;
  s.spec.obstacles = {lo, hi};
  Rng rng(RngPurpose::initial_positions, seed, 0);
  const double sin = std::sqrt(T_in), sz = std::sqrt(T_z);
  while (static_cast<int>(s.particles.size()) < N) {
    md::ParticleState p;
    p.r = {rng.uniform() * L, rng.uniform() * L, 0.5 + rng.uniform() * (gap - 1.0)};
    bool ok = true;
    for (const auto& q : s.particles) {
      Vec3 d = p.r - q.r;
      d.x -= L * std::round(d.x / L), d.y -= L * std::round(d.y / L);
      if (norm2(d) < 1.0) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    p.v = {sin * rng.normal(), sin * rng.normal(), sz * rng.normal()};
    p.id = s.particles.size();
    s.particles.push_back(p);
  }
  return s;
}

}  // namespace granshock::test
