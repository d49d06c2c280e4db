// SPDX-License-Identifier: MIT
// The pair collisions of grains between the plates (src/continuum/thin_cell.hpp, docs/theory.md
// 3.6): the weight's moments in closed form, the wide-gap limits (the 3-D Enskog pressure, Haff's
// cooling, the Maxwell rate of the dilute gas), and the energy rates against the MD's own pair
// collision operator applied to pairs drawn in the slab.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grains/kinetic_theory.hpp"
#include "continuum/eos.hpp"
#include "continuum/thin_cell.hpp"
#include "core/rng.hpp"
#include "grains/contact_law.hpp"

using namespace granshock;
using namespace granshock::continuum;
using namespace granshock::grains;

namespace {
const double kPi = std::numbers::pi;
}

// M_k against the integral of the weight by 2000-point midpoint sums, close and wide plates; the
// rate factor of an isotropic gas between close plates is h / (2 sigma).
TEST(ThinCell, WeightMomentsInClosedForm) {
  for (double gap : {1.3, 1.6, 1.95, 2.5, 6.0}) {
    const SlabGeometry s{gap, 1.0};
    for (int k : {0, 2, 4}) {
      double sum = 0;
      const int M = 2000;
      for (int i = 0; i < M; ++i) {
        const double mu = (i + 0.5) / M;
        sum += s.weight(mu) * std::pow(mu, k) / M;
      }
      EXPECT_NEAR(s.moment(k), sum, 2e-6 * s.moment(0)) << "gap " << gap << " k " << k;
      EXPECT_NEAR(s.integral([&](double mu) { return std::pow(mu, k); }), s.moment(k), 1e-12)
          << "gap " << gap << " k " << k;
    }
    if (gap < 2.0) {
      EXPECT_NEAR(s.moment(0), 0.5 * gap, 1e-15);
    }
  }
}

// A gap of 10^5 sigma is the 3-D gas: the in-plane pressure of an isotropic state is the Enskog
// p = n T (1 + 2 (1 + e) nu g0), its collisional weights those of Jenkins & Richman's anisotropic
// transfer (4/5, 1/5), the slab's cooling Haff's (closure set A) and the elastic exchange the
// dilute Maxwell rate p / eta0 = 16 sqrt(pi) n sigma^2 g0 sqrt(T/m) / 5 (relative error of the
// wide gap: sigma / w ~ 1e-5).
TEST(ThinCell, WideGapIsTheThreeDimensionalGas) {
  const SlabGeometry s{1e5, 1.0};
  EXPECT_NEAR(s.pressure_weight_in(), 0.8, 1e-5);
  EXPECT_NEAR(s.pressure_weight_z(), 0.2, 1e-5);
  Eos bulk;
  bulk.restitution = 0.9;
  Eos slab = bulk;
  slab.slab = true;
  slab.geometry = s;
  const double n = 0.3, T = 0.7, m = 1.0;
  const Primitive q{n, 0.0, 0.0, T, T};
  EXPECT_NEAR(slab.pressure_and_sound_speed(q).first / bulk.pressure(n, T), 1.0, 2e-5);
  const double nu = bulk.volume_fraction(n), g = g0(RadialDistribution::carnahan_starling, nu);
  const SlabPairRates r = slab_pair_rates(s, n, T, T, 0.9, g, m);
  const Transport t = transport_a(n, T, 0.9, g, m, 1.0);
  EXPECT_NEAR(-r.energy / t.cooling, 1.0, 2e-5);
  EXPECT_NEAR(slab_cooling_factor(s, T, T), 1.0, 2e-5);
  // between the paper's plates: h / (2 sigma) for an isotropic gas
  EXPECT_NEAR(slab_cooling_factor(SlabGeometry{1.6, 1.0}, T, T), 0.8, 1e-12);
  EXPECT_NEAR(r.collision_rate / (4 * n * g * std::sqrt(kPi * T / m)), 1.0, 2e-5);
  // the elastic exchange, linearised about isotropy: T_in = T + eps, T_zz = T - 2 eps (T fixed)
  const double eps = 1e-6;
  const SlabPairRates x = slab_pair_rates(s, n, T + eps, T - 2 * eps, 1.0, g, m);
  const double rate = x.z / (0.5 * n * 2 * eps);  // d(T_zz - T)/dt / -(T_zz - T)
  EXPECT_NEAR(rate / (16.0 * std::sqrt(kPi) * n * g * std::sqrt(T / m) / 5.0), 1.0, 1e-4);
  // the explicit step's limit takes d(rate)/dE_z at fixed T_in, an upper bound on the exchange
  // rate: for the isotropic 3-D gas at e = 1, relax / rate = 8 <mu^2> / (12 <mu^2 - mu^4>)
  // = (8/3) / (12 x 2/15) = 5/3 exactly (<.> over the unit sphere); 1e-4 as for the rate above
  // (the O(eps/T) linearisation and the quadrature; it accepted [1, 2] before)
  EXPECT_NEAR(x.relax / rate, 5.0 / 3.0, 1e-4);
}

// The energy rates against Monte Carlo of the MD's pair operator: heights z1 uniform over the
// slab, contact normals k uniform on the sphere (a partner whose centre z1 - sigma k_z leaves the
// slab does not exist), velocities from the two-temperature Gaussian, each approaching pair
// weighted by its approach speed; then dE/dt = (1/2) n^2 sigma^2 g0 (h / w) 4 pi <weight dE>.
// Tolerance: 4 standard errors of the Monte Carlo mean.
TEST(ThinCell, PairRatesMatchTheMdCollisionOperator) {
  const grains::ContactLaw law{0.8, 0.0, -1.0, grains::RestitutionLaw::constant, 1.0};
  const double n = 0.2, m = 1.0, g = 1.1;
  for (double gap : {1.6, 3.0}) {
    for (auto [Tin, Tz] : {std::pair{1.0, 0.3}, std::pair{0.5, 0.9}}) {
      const SlabGeometry s{gap, 1.0};
      const double w = s.depth();
      Rng rng(RngPurpose::bootstrap, 9);
      const int M = 400000;
      double sz = 0, sz2 = 0, se = 0, se2 = 0;
      for (int k = 0; k < M; ++k) {
        const double z1 = w * rng.uniform();
        const double kz = 2 * rng.uniform() - 1, ph = 2 * kPi * rng.uniform(),
                     kr = std::sqrt(1 - kz * kz);
        const Vec3 nk{kr * std::cos(ph), kr * std::sin(ph), kz};  // from partner j to grain i
        Vec3 vi{std::sqrt(Tin / m) * rng.normal(), std::sqrt(Tin / m) * rng.normal(),
                std::sqrt(Tz / m) * rng.normal()};
        Vec3 vj{std::sqrt(Tin / m) * rng.normal(), std::sqrt(Tin / m) * rng.normal(),
                std::sqrt(Tz / m) * rng.normal()};
        const double zj = z1 - kz;
        const double gn = dot(vi - vj, nk);
        if (zj < 0 || zj > w || !(gn < 0)) continue;
        const double ez0 = 0.5 * m * (vi.z * vi.z + vj.z * vj.z);
        const double e0 = 0.5 * m * (dot(vi, vi) + dot(vj, vj));
        Vec3 wi{}, wj{};
        grains::collide_pair(law, law.e, nk, vi, wi, vj, wj, m, m, 0.5, 0.5, 0.1, 0.1);
        const double dz = -gn * (0.5 * m * (vi.z * vi.z + vj.z * vj.z) - ez0);
        const double de = -gn * (0.5 * m * (dot(vi, vi) + dot(vj, vj)) - e0);
        sz += dz, sz2 += dz * dz, se += de, se2 += de * de;
      }
      const double c = 0.5 * n * n * g * (gap / w) * 4 * kPi;
      const double mz = sz / M, sdz = std::sqrt((sz2 / M - mz * mz) / M);
      const double me = se / M, sde = std::sqrt((se2 / M - me * me) / M);
      const SlabPairRates r = slab_pair_rates(s, n, Tin, Tz, law.e, g, m);
      EXPECT_NEAR(r.z, c * mz, 4 * c * sdz) << "gap " << gap << " T_in " << Tin;
      EXPECT_NEAR(r.energy, c * me, 4 * c * sde) << "gap " << gap << " T_in " << Tin;
    }
  }
}

// The in-plane sound speed is that of the pressure along the adiabat of in-plane compressions
// with T_zz carried: dT_in/dn = p / n^2 at fixed T_zz, c^2 = (dp/dn) / m, by central differences.
TEST(ThinCell, SoundSpeedIsThatOfTheInPlaneAdiabat) {
  Eos slab;
  slab.mass = 1.3;
  slab.restitution = 0.9;
  slab.slab = true;
  slab.geometry = {1.6, 1.0};
  for (double n : {0.02, 0.3, 0.9}) {
    const double Tin = 0.8, Tz = 0.5, h = 1e-5 * n;
    auto p_of = [&](double dn) {
      const double nn = n + dn;
      const double p0 = slab.pressure_and_sound_speed({n, 0, 0, (2 * Tin + Tz) / 3, Tz}).first;
      const double Tn = Tin + p0 / (n * n) * dn;  // the adiabat to first order ...
      return slab.pressure_and_sound_speed({nn, 0, 0, (2 * Tn + Tz) / 3, Tz}).first;
    };
    // ... and to second order: T_in(n + dn) - T_in(n - dn) is odd in dn, the second-order terms
    // cancel in the central difference
    const double dpdn = (p_of(h) - p_of(-h)) / (2 * h);
    const double c = slab.pressure_and_sound_speed({n, 0, 0, (2 * Tin + Tz) / 3, Tz}).second;
    EXPECT_NEAR(c * c * slab.mass / dpdn, 1.0, 1e-6) << "n " << n;
  }
  // dilute: the two-dimensional gas, c^2 = 2 T_in / m
  const Primitive dilute{1e-9, 0, 0, 0.7, 0.4};
  const double Tin = 0.5 * (3 * 0.7 - 0.4);
  EXPECT_NEAR(slab.pressure_and_sound_speed(dilute).second, std::sqrt(2 * Tin / slab.mass), 1e-8);
}
