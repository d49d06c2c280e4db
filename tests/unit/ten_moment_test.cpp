// SPDX-License-Identifier: MIT
// The 10-moment (anisotropic-Gaussian) continuum (src/continuum/ten_moment.hpp, docs/theory.md
// 12) against its analytic limits: Haff's law, the BGK relaxation of an anisotropic homogeneous
// state, conservation to round-off, the collisionless free fall of a drifting Gaussian
// (T_yy u_y^2 constant) converging at second order, and a broken tensor stopped naming its cell.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "continuum/ten_moment.hpp"
#include "core/error.hpp"

using namespace granshock;
namespace tenm = granshock::continuum::ten_moment;

namespace {
tenm::Spec periodic_box(int n) {
  tenm::Spec s;
  s.nx = s.ny = n;
  s.dx = s.dy = 2.0;
  return s;
}
}  // namespace

// Homogeneous cooling: dT/dt = -(1 - e^2) omega T / 3 with omega ~ sqrt(T) gives Haff's
// T(t) = T0 / (1 + zeta0 t / 2)^2. The collision step integrates it exactly, so the solver must
// agree to round-off at any time step; the tensor's anisotropy ratio is untouched by the cooling.
TEST(TenMoment, HomogeneousCoolingFollowsHaffsLawExactly) {
  tenm::Spec s = periodic_box(4);
  s.restitution = 0.9;
  tenm::Solver sol(s);
  const tenm::Prim q0{0.05, 0.3, -0.2, 1.0, 0.0, 1.0, 1.0};
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) sol.set(i, j, q0);
  const double zeta0 = (1 - 0.81) / 3.0 * sol.collision_rate(q0);
  sol.run_until(40.0);
  const double t = sol.time(), haff = 1.0 / std::pow(1 + 0.5 * zeta0 * t, 2);
  const tenm::Prim q = sol.get(2, 1);
  EXPECT_GT(zeta0 * t, 0.5);  // the test spans a real decay
  EXPECT_NEAR(q.tr() / 3.0, haff, 1e-12 * haff);
  EXPECT_NEAR(q.u, 0.3, 1e-14);
  EXPECT_NEAR(q.v, -0.2, 1e-14);
}

// An anisotropic homogeneous elastic state: the deviator P - p I decays at the BGK rate
// p / eta = (4/5) omega exactly, P_xy with it, the trace kept.
TEST(TenMoment, AnisotropicStateRelaxesAtTheBgkRate) {
  tenm::Spec s = periodic_box(2);
  tenm::Solver sol(s);
  const tenm::Prim q0{0.2, 0.0, 0.0, 1.6, 0.3, 0.5, 0.9};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) sol.set(i, j, q0);
  const double r = 0.8 * sol.collision_rate(q0), p = q0.tr() / 3;
  sol.run_until(1.7 / r);
  const double k = std::exp(-r * sol.time());
  const tenm::Prim q = sol.get(1, 1);
  EXPECT_NEAR(q.pxx, p + (q0.pxx - p) * k, 1e-13);
  EXPECT_NEAR(q.pyy, p + (q0.pyy - p) * k, 1e-13);
  EXPECT_NEAR(q.pzz, p + (q0.pzz - p) * k, 1e-13);
  EXPECT_NEAR(q.pxy, q0.pxy * k, 1e-13);
  EXPECT_NEAR(q.tr(), q0.tr(), 1e-13);
}

// Elastic, periodic, a non-uniform start with shear and anisotropy: mass, momentum and the trace
// energy are conserved to round-off (fluxes in conservation form; the collision step keeps the
// trace), and every cell stays realizable.
TEST(TenMoment, ElasticPeriodicFlowConservesMassMomentumAndEnergy) {
  tenm::Spec s = periodic_box(24);
  s.dx = s.dy = 1.0;
  tenm::Solver sol(s);
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 24; ++i) {
      const double x = 2 * std::numbers::pi * (i + 0.5) / 24,
                   y = 2 * std::numbers::pi * (j + 0.5) / 24;
      sol.set(i, j,
              {0.1 + 0.05 * std::sin(x) * std::cos(y), 0.5 * std::sin(y), 0.3 * std::cos(x),
               0.02 + 0.01 * std::cos(x + y), 0.003 * std::sin(x), 0.015, 0.012});
    }
  const auto t0 = sol.totals();
  for (int k = 0; k < 200; ++k) sol.step(1e9);
  const auto t1 = sol.totals();
  EXPECT_NEAR(t1[0], t0[0], 1e-13 * t0[0]);
  EXPECT_NEAR(t1[1], t0[1], 1e-12 * std::abs(t0[0]));
  EXPECT_NEAR(t1[2], t0[2], 1e-12 * std::abs(t0[0]));
  EXPECT_NEAR(t1[3], t0[3], 1e-12 * t0[3]);
  EXPECT_GT(sol.time(), 10.0);
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 24; ++i) ASSERT_TRUE(tenm::realizable(sol.get(i, j)));
}

namespace {
// A collisionless stream falling under g = 1 through a column 10 sigma tall, entering at the top
// at 3 sigma/tau with T = 0.01 (Mach 17 on sqrt(3 T)); the largest departure of T_yy v^2 from its
// inlet value over the column at steady state.
double free_fall_invariant_error(int ny) {
  tenm::Spec s;
  s.nx = 1, s.ny = ny;
  s.dx = 1.0, s.dy = 10.0 / ny;
  s.gy = -1.0;
  s.collisions = false, s.dense = false;
  s.bc = {tenm::Bc::periodic, tenm::Bc::periodic, tenm::Bc::outflow, tenm::Bc::inflow};
  const tenm::Prim in{0.01, 0.0, -3.0, 0.01 * 0.01, 0.0, 0.01 * 0.01, 0.01 * 0.01};
  s.inflow[3] = in;
  tenm::Solver sol(s);
  for (int j = 0; j < ny; ++j) sol.set(0, j, in);
  sol.run_until(30.0);  // ten transits
  const double inv0 = (in.pyy / in.rho) * in.v * in.v;
  double err = 0;
  for (int j = 0; j < ny; ++j) {
    const tenm::Prim q = sol.get(0, j);
    err = std::max(err, std::abs((q.pyy / q.rho) * q.v * q.v / inv0 - 1));
    // no x gradients and no collisions: T_xx and T_zz keep their inlet values per unit mass
    // along the stream, exactly as a drifting Gaussian's
    EXPECT_NEAR(q.pxx / q.pzz, 1.0, 1e-12);
  }
  return err;
}
}  // namespace

// The 10-moment system holds T_yy v^2 constant along a steady collisionless stream (from its
// mass, momentum and yy-energy equations: P v^3 = const with rho v = const), the free-fall law of
// a drifting Gaussian. The discrete steady state departs from it by the truncation error: small
// and falling at second order (x4 per halving; asserted > 3 to allow the limiter's clipping).
// With the tensor taken from E - rho u u alone (dual_threshold = 0) this stream's error is 0.19
// at 100 cells: at Mach 17 the truncation error of rho v^2 is larger than P_yy.
TEST(TenMoment, CollisionlessFreeFallKeepsTyyTimesVSquaredAtSecondOrder) {
  const double e1 = free_fall_invariant_error(100), e2 = free_fall_invariant_error(200);
  std::printf("free fall: max |T_yy v^2 / inlet - 1| = %.3g (100 cells), %.3g (200 cells)\n", e1,
              e2);
  EXPECT_LT(e1, 2e-3);
  EXPECT_GT(e1 / e2, 3.0);
}

// A cell whose tensor is not positive definite cannot be advanced: the step is cut 12 times,
// counted at that cell, and the run stops with the cell named (never NaN fields).
TEST(TenMoment, AnUnrealizableTensorStopsTheRunNamingTheCell) {
  tenm::Spec s = periodic_box(6);
  tenm::Solver sol(s);
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i) sol.set(i, j, {0.1, 0.0, 0.0, 0.01, 0.0, 0.01, 0.01});
  sol.set(3, 2, {0.1, 0.0, 0.0, 0.01, 0.02, 0.01, 0.01});  // P_xy^2 > P_xx P_yy
  try {
    sol.step(1e9);
    FAIL() << "the step went on";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cell (3, 2)"), std::string::npos) << msg;
  }
  EXPECT_EQ(sol.cuts(), 12u);
  EXPECT_EQ(sol.cuts_at(3, 2), 12u);
}

namespace {
// A reflected normal shock of the dilute elastic hard-sphere gas (T1 = 1, m = sigma = 1, mean
// free path lambda1 = 1 / (sqrt(2) pi n1)): the stream at U = (3/4) c1 (M - 1/M) runs into a
// specular wall at x = L, and the shock leaves it at V = M c1 - U (Rankine-Hugoniot, gamma = 5/3:
// in the shock's frame the upstream Mach number is M). Measured at t1 and t2: the shock's
// position (where n = (n1 + n2)/2), the state between the shock and the wall's layer, the
// maximum-slope density thickness and the peak T_xx / T1.
struct TenMomentShock {
  double V = 0, n1 = 0, n2 = 0, T2 = 0, recip = 0, peak_txx = 0;
};
TenMomentShock ten_moment_shock(double M, double lambda, double dx, double L, double t2) {
  const double c1 = std::sqrt(5.0 / 3.0), U = 0.75 * c1 * (M - 1.0 / M);
  const double n1 = 1.0 / (std::sqrt(2.0) * std::numbers::pi * lambda);
  tenm::Spec s;
  s.nx = static_cast<int>(std::lround(L / dx));
  s.ny = 1;
  s.dx = s.dy = dx;
  s.dense = false;  // the Boltzmann limit: no collisional pressure, g0 = 1
  s.bc = {tenm::Bc::inflow, tenm::Bc::wall, tenm::Bc::periodic, tenm::Bc::periodic};
  const tenm::Prim in{n1, U, 0.0, n1, 0.0, n1, n1};
  s.inflow[0] = in;
  tenm::Solver sol(s);
  for (int i = 0; i < s.nx; ++i) sol.set(i, 0, in);
  const double r = 4 * M * M / (M * M + 3);
  auto front = [&]() {  // the last crossing of (n1 + n2)/2 from the wall backwards
    const double half = 0.5 * (1.0 + r) * n1;
    for (int i = s.nx - 1; i > 0; --i)
      if (sol.get(i - 1, 0).rho < half && sol.get(i, 0).rho >= half) {
        const double a = sol.get(i - 1, 0).rho, b = sol.get(i, 0).rho;
        return sol.xc(i - 1) + dx * (half - a) / (b - a);
      }
    return std::nan("");
  };
  sol.run_until(0.5 * t2);
  const double x1 = front(), t1 = sol.time();
  sol.run_until(t2);
  const double xs = front();
  TenMomentShock out;
  out.V = (x1 - xs) / (sol.time() - t1);
  out.n1 = n1;
  // downstream: from 10 lambda behind the front to 10 lambda before the wall
  double sn = 0, sT = 0;
  int k = 0;
  for (int i = 0; i < s.nx; ++i)
    if (sol.xc(i) > xs + 10 * lambda && sol.xc(i) < L - 10 * lambda) {
      const tenm::Prim p = sol.get(i, 0);
      sn += p.rho, sT += p.tr() / (3 * p.rho), ++k;
    }
  out.n2 = sn / k, out.T2 = sT / k;
  double slope = 0;
  for (int i = 1; i < s.nx; ++i)
    if (std::abs(sol.xc(i) - xs) < 5 * lambda) {
      slope = std::max(slope, (sol.get(i, 0).rho - sol.get(i - 1, 0).rho) / dx);
      out.peak_txx = std::max(out.peak_txx, sol.get(i, 0).pxx / sol.get(i, 0).rho);
    }
  out.recip = lambda * slope / (out.n2 - n1);
  return out;
}
}  // namespace

// The normal shock of elastic hard spheres at M = 3 and 8 (issue 33). What the model must get
// right: the shock speed, the density ratio and the downstream temperature of Rankine-Hugoniot
// (gamma = 5/3), which follow from its conservation laws and its relaxation to an isotropic
// tensor downstream (tolerance 1 %: the discretisation, measured 0.01-0.3 %). What it is compared
// with and does not reach: the reciprocal thickness lambda1/delta of the Boltzmann equation
// (Mott-Smith's u^2 value, tests/data/mott_smith_reference.json: 0.346 at M = 3, 0.448 at M = 8,
// within the 0.345-0.354 and 0.42-0.44 of the Boltzmann table) and the Boltzmann peak
// T_xx / T1 (4.25 at M = 3, 27.1 at M = 8; Dodulad & Tcheremissine 2013 as the issue quotes them).
// The Gaussian closure is hyperbolic with the frozen sound speed sqrt(3 T): upstream of a shock
// faster than M = sqrt(9/5) = 1.34 the frozen flow is supersonic, and the model's profile holds a
// sub-shock, a discontinuity the grid resolves in a few cells. Its maximum slope then grows as
// the cells shrink: asserted (lambda1/delta at least 1.5x larger on cells of lambda1/20 than on
// lambda1/10), and printed beside the Boltzmann values.
TEST(TenMoment, NormalShockKeepsRankineHugoniotAndHoldsASubShock) {
  const auto ms = [] {
    std::ifstream f(std::string(GRANSHOCK_TEST_DATA) + "/mott_smith_reference.json");
    return nlohmann::json::parse(f)["lambda1_over_delta"];
  }();
  for (double M : {3.0, 8.0}) {
    const double c1 = std::sqrt(5.0 / 3.0), U = 0.75 * c1 * (M - 1.0 / M), V = M * c1 - U;
    const double r = 4 * M * M / (M * M + 3), T2 = (5 * M * M - 1) * (M * M + 3) / (16 * M * M);
    // the front travels 32 lambda1 by t2 (half of it after t2/2): room for the downstream state
    const double t2 = 320.0 / V, L = 1.25 * V * t2 + 50.0;
    const TenMomentShock a = ten_moment_shock(M, 10.0, 1.0, L, t2);
    const TenMomentShock b = ten_moment_shock(M, 10.0, 0.5, L, t2);
    const double boltz = ms[M < 5 ? "3" : "8"];
    std::printf(
        "10-moment normal shock M %.0f: speed / RH %.4f, n2/n1 / RH %.4f, T2/T1 / RH %.4f; "
        "lambda1/delta %.3f (cells lambda1/10), %.3f (lambda1/20), Boltzmann (Mott-Smith) %.3f; "
        "peak T_xx/T1 %.2f / %.2f (Boltzmann %.2f)\n",
        M, a.V / V, a.n2 / a.n1 / r, a.T2 / T2, a.recip, b.recip, boltz, a.peak_txx, b.peak_txx,
        M < 5 ? 4.25 : 27.1);
    for (const TenMomentShock* s : {&a, &b}) {
      EXPECT_NEAR(s->V / V, 1.0, 0.01) << M;
      EXPECT_NEAR(s->n2 / s->n1 / r, 1.0, 0.01) << M;
      EXPECT_NEAR(s->T2 / T2, 1.0, 0.01) << M;
    }
    EXPECT_GT(b.recip / a.recip, 1.5) << M;  // the sub-shock: a slope set by the grid
    // the peak longitudinal temperature is the Boltzmann value (the table's 3 digits and the
    // 0.2 % the grid change moves it: 2 %)
    EXPECT_NEAR(b.peak_txx / (M < 5 ? 4.25 : 27.1), 1.0, 0.02) << M;
  }
}
