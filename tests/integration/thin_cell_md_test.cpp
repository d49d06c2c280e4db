// SPDX-License-Identifier: MIT
// The slab's pair collisions of the continuum (src/continuum/thin_cell.hpp, docs/theory.md 3.6)
// against the MD engine, which the derivation was not fitted to: elastic smooth spheres between
// elastic smooth plates 1.6 sigma apart (the paper's cell), periodic in the plane, started with
// T_in = 1.3 and T_zz = 0.4. The plates then change no energy, so T_zz moves by the pair
// collisions alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "grains/kinetic_theory.hpp"
#include "continuum/thin_cell.hpp"
#include "md/engine.hpp"
#include "thin_slab.hpp"

using namespace granshock;
namespace cs = granshock::continuum;

namespace {

struct SlabRun {
  std::vector<double> collisions;  // pair collisions per grain since the start
  std::vector<double> T_in, T_z;   // per in-plane component, out of plane
  std::vector<double> t;
};

SlabRun run_slab(double nu, int N, std::uint64_t seed, double t_end, int samples) {
  const test::ThinSlab slab = test::thin_slab(N, nu, 1.6, seed, 1.3, 0.4);
  md::Engine e(slab.spec, slab.particles);
  e.resync();
  SlabRun r;
  for (int k = 0; k <= samples; ++k) {
    e.run_until(t_end * k / samples);
    double sxy = 0, sz = 0;
    for (std::int32_t s = 0; s < static_cast<std::int32_t>(e.capacity()); ++s) {
      if (!e.active(s)) continue;
      const Vec3 v = e.velocity_at(s, e.time());
      sxy += v.x * v.x + v.y * v.y, sz += v.z * v.z;
    }
    r.t.push_back(e.time());
    r.collisions.push_back(2.0 * static_cast<double>(e.stats().pair_collisions) / N);
    r.T_in.push_back(0.5 * sxy / N);
    r.T_z.push_back(sz / N);
  }
  return r;
}

}  // namespace

// 1. The collision rate over the first two collisions per grain against 4 n sigma^2 g0 (pi/m)^1/2
//    I[(k.T.k)^1/2] at the run's own mean temperatures, with the 3-D Carnahan-Starling g0: the
//    derivation takes the centres uniform over the slab and the 3-D contact value, so its
//    tolerance is g0 - 1 (5 % at nu = 0.02: the slab's contact value is not known better than the
//    excluded-volume correction itself) plus 3 Poisson standard errors.
// 2. T_zz against the number of collisions per grain: the model's dT_zz/dC = 2 (dE_z/dt) / (n
//    rate) integrated by RK4 from the run's own initial temperatures (g0 cancels), at C = 1, 2,
//    4. Tolerance: 3 standard errors of the four seeds' mean, plus 8 % of the change for the
//    model's assumptions (a two-temperature Gaussian, centres uniform across the slab): measured,
//    the MD's change is 2-6 % smaller. The 3-D model (T_zz relaxing at the Maxwell rate, 0.8 per
//    collision) is more than 50 % off at every C, and is asserted to be outside the band.
TEST(ThinCellMd, PairCollisionRateAndOutOfPlaneExchangeMatchTheSlabModel) {
  const double nu = 0.02, gap = 1.6;
  const int N = 8000;  // 4 seeds: 2.3 s
  const double n = 6.0 * nu / std::numbers::pi;
  const cs::SlabGeometry geo{gap, 1.0};
  const double g = granshock::grains::g0_cs(nu);
  const int samples = 40;
  std::vector<SlabRun> runs;
  for (std::uint64_t seed : {3, 4, 5, 6}) runs.push_back(run_slab(nu, N, seed, 30.0, samples));
  // 1. rate over the samples up to C ~ 2
  for (const SlabRun& r : runs) {
    int k = 1;
    while (k < samples && r.collisions[k] < 2.0) ++k;
    double pred = 0;  // the model's rate, averaged over the samples' temperatures
    for (int i = 0; i < k; ++i)
      pred += cs::slab_pair_rates(geo, n, 0.5 * (r.T_in[i] + r.T_in[i + 1]),
                                  0.5 * (r.T_z[i] + r.T_z[i + 1]), 1.0, g, 1.0)
                  .collision_rate *
              (r.t[i + 1] - r.t[i]);
    const double measured = r.collisions[k];
    const double tol = (g - 1.0) + 3.0 / std::sqrt(0.5 * measured * N);
    std::printf("slab MD: %.3f collisions per grain, model %.3f (ratio %.4f, tolerance %.3f)\n",
                measured, pred, measured / pred, tol);
    EXPECT_NEAR(measured / pred, 1.0, tol);
  }
  // 2. T_zz along the collisions
  for (double C : {1.0, 2.0, 4.0}) {
    std::vector<double> md, model;
    for (const SlabRun& r : runs) {
      int k = 1;
      while (k < samples && r.collisions[k] < C) ++k;
      // linear interpolation of the MD's T_zz to C
      const double f = (C - r.collisions[k - 1]) / (r.collisions[k] - r.collisions[k - 1]);
      md.push_back(r.T_z[k - 1] + f * (r.T_z[k] - r.T_z[k - 1]));
      const double T = (2 * r.T_in[0] + r.T_z[0]) / 3;  // conserved (elastic)
      auto d = [&](double Tz) {
        const cs::SlabPairRates s =
            cs::slab_pair_rates(geo, n, 0.5 * (3 * T - Tz), Tz, 1.0, g, 1.0);
        return 2 * s.z / (n * s.collision_rate);
      };
      double Tz = r.T_z[0];
      const int M = 400;
      const double h = C / M;
      for (int i = 0; i < M; ++i) {
        const double a = d(Tz), b = d(Tz + 0.5 * h * a), c = d(Tz + 0.5 * h * b), e = d(Tz + h * c);
        Tz += h / 6 * (a + 2 * b + 2 * c + e);
      }
      model.push_back(Tz - r.T_z[0]);
      md.back() -= r.T_z[0];
    }
    double mm = 0, mo = 0;
    for (std::size_t i = 0; i < md.size(); ++i) mm += md[i] / md.size(), mo += model[i] / md.size();
    double var = 0;
    for (double x : md) var += (x - mm) * (x - mm) / (md.size() - 1);
    const double tol = 3.0 * std::sqrt(var / md.size()) + 0.08 * std::abs(mo);
    const double T0 = (2 * runs[0].T_in[0] + runs[0].T_z[0]) / 3;
    const double maxwell = (T0 - runs[0].T_z[0]) * (1 - std::exp(-0.8 * C));
    std::printf(
        "slab MD: T_zz change by C = %.0f: MD %.4f, model %.4f (tolerance %.4f); the 3-D "
        "model's Maxwell rate would give %.4f\n",
        C, mm, mo, tol, maxwell);
    EXPECT_NEAR(mm, mo, tol);
    EXPECT_GT(std::abs(maxwell - mm), 2 * tol);
  }
}
