// SPDX-License-Identifier: MIT
// The continuum solver core: homogeneous cooling (docs/validation-cases.md
// G2), the dilute inviscid shock tube against the exact Riemann solution, and exact conservation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "continuum/implicit.hpp"
#include "test_util.hpp"
#include "continuum/solver.hpp"
#include "fields/shock.hpp"
#include "md/prism.hpp"
#include "grains/kinetic_theory.hpp"

using namespace granshock::continuum;
using namespace granshock::grains;
using granshock::Vec3;
namespace th = granshock::grains;

namespace {
// A uniform flow `in` coming down onto the immersed wedge `w` (which must outlive the spec):
// grid of nx x ny cells of h sigma from (x0, y0), outflow on three sides, inflow on top.
SolverSpec wedge_flow(const granshock::md::Prism2D& w, double h, double x0, double y0, int nx,
                      int ny, const Primitive& in) {
  SolverSpec sp;
  sp.dx = sp.dy = h;
  sp.x0 = x0;
  sp.y0 = y0;
  sp.nx = nx;
  sp.ny = ny;
  sp.bc = {Boundary::outflow, Boundary::outflow, Boundary::outflow, Boundary::inflow};
  sp.inflow[3] = in;
  sp.solid_distance = [&w](double x, double y) { return w.signed_distance(x, y); };
  sp.solid_normal = [&w](double x, double y) {
    const Vec3 n = w.contact_normal({x, y, 0.0});
    return std::pair{n.x, n.y};
  };
  return sp;
}
// Every cell set to the same state.
void fill(Solver& s, const Primitive& p) {
  for (int j = 0; j < s.spec().ny; ++j)
    for (int i = 0; i < s.spec().nx; ++i) s.set(i, j, p);
}
// Mean downstream slip u_t of the fluid cells next to the wedge's faces 4-14 sigma below its tip.
double wall_layer_slip(const Solver& s, const granshock::md::Prism2D& w) {
  const auto& sp = s.spec();
  double sum = 0;
  int k = 0;
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      if (s.solid(i, j) || s.yc(j) > -4 || s.yc(j) < -14) continue;
      const bool next_to_wall = (i > 0 && s.solid(i - 1, j)) ||
                                (i + 1 < sp.nx && s.solid(i + 1, j)) ||
                                (j > 0 && s.solid(i, j - 1));
      if (!next_to_wall) continue;
      const Vec3 nrm = w.contact_normal({s.xc(i), s.yc(j), 0.0});
      double tx = nrm.y, ty = -nrm.x;
      if (ty > 0) tx = -tx, ty = -ty;
      const auto p = s.get(i, j);
      sum += p.u * tx + p.v * ty;
      ++k;
    }
  return sum / k;
}
}  // namespace

// G2: a uniform JR gas cools as T0/(1 + t/t0)^2 with the Haff t0 (no Sonine correction in set A),
// to 0.5 %; the state stays uniform and at rest.
TEST(Continuum, HomogeneousCoolingIsHaff) {
  SolverSpec sp;
  sp.nx = sp.ny = 4;
  sp.restitution = 0.9;
  Solver s(sp);
  const double phi = 0.05, n = 6 * phi / std::numbers::pi;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) s.set(i, j, {n, 0, 0, 1.0});
  const double t0 = th::haff_t0(0.9, th::enskog_rate(phi, th::g0_cs(phi), 1.0), false);
  s.run_until(t0);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(s.get(i, j).T / 0.25, 1.0, 0.005);
      EXPECT_NEAR(s.get(i, j).n / n, 1.0, 1e-12);
      EXPECT_EQ(s.get(i, j).u, 0.0);
    }
  s.run_until(3 * t0);
  EXPECT_NEAR(s.get(1, 2).T / (1.0 / 16.0), 1.0, 0.005);
  EXPECT_EQ(s.positivity_fixes(), 0u);
}

// Dilute elastic inviscid limit: an ideal gamma = 5/3 gas. Sod's problem at t = 0.2: the L1
// density error against the exact solution falls with resolution (first order at the shock and
// contact), and is small at 400 cells.
TEST(Continuum, DiluteShockTubeMatchesExactRiemann) {
  auto l1 = [](int nx, SolverSpec::Riemann riemann = SolverSpec::Riemann::hlle) {
    SolverSpec sp;
    sp.riemann = riemann;
    sp.nx = nx;
    sp.dx = 1.0 / nx;
    sp.diameter = 1e-3;  // nu ~ 5e-10: Z = 1 to 1e-9, the ideal gas
    sp.viscous = false;
    sp.cooling = false;
    sp.bc = {Boundary::outflow, Boundary::outflow, Boundary::periodic, Boundary::periodic};
    Solver s(sp);
    for (int i = 0; i < nx; ++i) {
      const bool left = (i + 0.5) * sp.dx < 0.5;
      const double n = left ? 1.0 : 0.125, p = left ? 1.0 : 0.1;
      s.set(i, 0, {n, 0, 0, p / n});
    }
    s.run_until(0.2);
    double err = 0;
    for (int i = 0; i < nx; ++i) {
      const double x = (i + 0.5) * sp.dx;
      const auto ex = exact_riemann(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, 5.0 / 3.0, (x - 0.5) / 0.2);
      err += std::abs(s.get(i, 0).n - ex[0]) * sp.dx;
    }
    return err;
  };
  const double e200 = l1(200), e400 = l1(400);
  EXPECT_LT(e400, 0.006) << e400;
  EXPECT_GT(e200 / e400, 1.3) << e200 << " " << e400;
  // HLLC: the same convergence, and the contact (a density jump at rest in pressure) no more
  // smeared than by HLLE
  const double c200 = l1(200, SolverSpec::Riemann::hllc), c400 = l1(400, SolverSpec::Riemann::hllc);
  std::printf("Sod L1(density): HLLE %.4g / %.4g, HLLC %.4g / %.4g (200 / 400 cells)\n", e200, e400,
              c200, c400);
  EXPECT_LT(c400, 0.006) << c400;
  EXPECT_GT(c200 / c400, 1.3) << c200 << " " << c400;
  EXPECT_LE(c400, e400) << "HLLC should not be more diffusive than HLLE";
  // the exact solver itself against tests/data/riemann_reference.json (scipy's root of the same
  // pressure function, make_riemann_reference.py): Sod's left star state for gamma = 1.4 (Toro's
  // 0.30313, 0.92745) and 5/3 (0.29395, 0.84119), sampled just left of the contact; both solvers
  // converge to round-off, so 1e-10. (This comment said p* = 0.2930, u* = 0.8864 for 5/3, and
  // the test took any p* in [0.28, 0.31]: gamma = 1.4's value passed too.)
  // the file held in a variable: a range-for over a member of the temporary dangled
  const nlohmann::json ref_sod = granshock::test::data("riemann_reference.json");
  for (const auto& r : ref_sod["sod"]) {
    const double g = r["gamma"], us = r["u_star"];
    const auto star = exact_riemann(1.0, 0.0, 1.0, 0.125, 0.0, 0.1, g, us - 1e-9);
    EXPECT_NEAR(star[2], r["p_star"].get<double>(), 1e-10) << g;
    EXPECT_NEAR(star[1], us, 1e-10) << g;
    EXPECT_NEAR(star[0], r["rho_star_left"].get<double>(), 1e-10) << g;
  }
}

// Periodic, elastic, viscous and heat-conducting: mass, momentum and total energy are conserved
// to round-off (finite-volume fluxes cancel pairwise).
TEST(Continuum, PeriodicConservation) {
  SolverSpec sp;
  sp.nx = 24;
  sp.ny = 20;
  sp.restitution = 1.0;
  Solver s(sp);
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      const double x = 2 * std::numbers::pi * (i + 0.5) / sp.nx,
                   y = 2 * std::numbers::pi * (j + 0.5) / sp.ny;
      s.set(i, j,
            {0.1 * (1 + 0.3 * std::sin(x) * std::cos(y)), 0.5 * std::sin(y), 0.3 * std::cos(x),
             1.0 + 0.2 * std::cos(x + y)});
    }
  const auto t0 = s.totals();
  for (int k = 0; k < 50; ++k) s.step(1.0);
  const auto t1 = s.totals();
  EXPECT_NEAR(t1[0] / t0[0], 1.0, 1e-13);
  EXPECT_NEAR(t1[1], t0[1], 1e-12 * std::abs(t0[3]));
  EXPECT_NEAR(t1[2], t0[2], 1e-12 * std::abs(t0[3]));
  EXPECT_NEAR(t1[3] / t0[3], 1.0, 1e-13);
  EXPECT_GT(s.time(), 0.0);
}

// A right-moving linear sound wave in the dilute inviscid limit, one period: the L1 error of the
// density converges at second order away from extrema (minmod clips them; the order asserted
// is 1.6; measured 1.79 between 64 and 128 cells).
TEST(Continuum, LinearSoundWaveConvergesAtSecondOrder) {
  auto error = [](int nx) {
    SolverSpec sp;
    sp.nx = nx;
    sp.dx = 1.0 / nx;
    sp.diameter = 1e-3;
    sp.viscous = false;
    sp.cooling = false;
    Solver s(sp);
    const double n0 = 1.0, T0 = 0.6, eps = 1e-4, c = std::sqrt(5.0 / 3.0 * T0);
    for (int i = 0; i < nx; ++i) {
      const double d = eps * std::sin(2 * std::numbers::pi * (i + 0.5) / nx);
      // right-moving acoustic mode of the ideal gas: dn/n = d, du = c d, dT/T = (2/3) d
      s.set(i, 0, {n0 * (1 + d), c * d, 0, T0 * (1 + 2.0 / 3.0 * d)});
    }
    s.run_until(1.0 / c);
    double err = 0;
    for (int i = 0; i < nx; ++i)
      err += std::abs(s.get(i, 0).n -
                      n0 * (1 + eps * std::sin(2 * std::numbers::pi * (i + 0.5) / nx))) /
             nx;
    return err / eps;
  };
  const double e32 = error(32), e64 = error(64), e128 = error(128);
  const double order = std::log2(e64 / e128);
  EXPECT_GT(order, 1.6) << e32 << " " << e64 << " " << e128;
  std::printf("sound wave L1 errors (relative to amplitude): %.3e %.3e %.3e, order %.2f\n", e32,
              e64, e128, order);
  EXPECT_GT(std::log2(e32 / e64), 1.4);
  EXPECT_LT(e128, 0.01);
}

// docs/validation-cases.md D2 in the continuum: uniform dilute elastic inviscid inflow at Mach 8
// onto a 15 degree wedge (an immersed solid on the Cartesian grid, free-slip walls). The attached
// oblique shock's angle, fitted 10-40 sigma below the tip, against theta-beta-M.
TEST(Continuum, ObliqueShockOnImmersedWedge) {
  const double theta = 15.0 * std::numbers::pi / 180.0, M = 8.0, T = 1.0;
  const double c = std::sqrt(5.0 / 3.0 * T), U = M * c;
  const granshock::md::Prism2D w = granshock::md::make_wedge({0.0, 0.0}, 60.0, theta, {});
  SolverSpec sp = wedge_flow(w, 0.5, -40, -50, 160, 120, {1.0, 0.0, -U, T});
  sp.diameter = 1e-3;
  sp.viscous = false;
  sp.cooling = false;
  Solver s(sp);
  fill(s, {1.0, 0.0, -U, T});
  s.run_until(3.0 * 60.0 / U);
  // fields for the shock locator
  granshock::fields::FieldSet fs;
  fs.grid = {sp.x0, sp.y0, sp.dx, sp.dy, sp.nx, sp.ny};
  fs.count.assign(fs.grid.size(), 1.0);
  granshock::fields::Field ux{"ux", "", {}, {}}, uy{"uy", "", {}, {}},
      nu{"volume_fraction", "", {}, {}}, Tf{"T", "", {}, {}}, mach{"mach_ideal", "", {}, {}};
  for (int j = 0; j < sp.ny; ++j)
    for (int i = 0; i < sp.nx; ++i) {
      const auto p = s.get(i, j);
      const bool solid = s.solid(i, j);
      const double nan = std::nan("");
      ux.value.push_back(solid ? nan : p.u);
      uy.value.push_back(solid ? nan : p.v);
      nu.value.push_back(solid ? nan : p.n);
      Tf.value.push_back(solid ? nan : p.T);
      mach.value.push_back(solid ? nan : std::hypot(p.u, p.v) / std::sqrt(5.0 / 3.0 * p.T));
      if (solid) fs.count[static_cast<std::size_t>(j) * sp.nx + i] = 0;
    }
  fs.fields = {ux, uy, nu, Tf, mach};
  const double beta =
      granshock::fields::oblique_shock_beta(M, theta, 5.0 / 3.0) * 180 / std::numbers::pi;
  const auto n_rh =
      granshock::fields::normal_shock(M * std::sin(beta * std::numbers::pi / 180), 5.0 / 3.0);
  for (int side : {1, -1}) {
    const auto f = granshock::fields::locate_shock(fs, "mach_ideal", 0.0, -40.0, -10.0, side);
    const double angle = f.angle * 180 / std::numbers::pi;
    std::printf(
        "side %d: shock angle %.3f deg (theory %.3f), density ratio %.3f (RH %.3f), rms %.2f\n",
        side, angle, beta, f.density_ratio, n_rh.density_ratio, f.rms);
    // Tolerance: the front is located to a cell on each row (an error uniform over a cell, sd
    // dx/sqrt(12)), so the fitted slope has sd dx / sqrt(12 S_yy) over the fitted rows and the
    // angle (x = |y| tan beta) cos^2(beta) times that; 4 sd (0.42 degrees here; measured 22.83 vs
    // 22.87).
    double syy = 0, ym = 0;
    int rows = 0;
    for (int j = 0; j < fs.grid.ny; ++j)
      if (fs.grid.yc(j) >= -40.0 && fs.grid.yc(j) <= -10.0) ym += fs.grid.yc(j), ++rows;
    ym /= rows;
    for (int j = 0; j < fs.grid.ny; ++j)
      if (fs.grid.yc(j) >= -40.0 && fs.grid.yc(j) <= -10.0)
        syy += (fs.grid.yc(j) - ym) * (fs.grid.yc(j) - ym);
    const double cb = std::cos(beta * std::numbers::pi / 180);
    const double tol = 4 * cb * cb * fs.grid.dx / std::sqrt(12 * syy) * 180 / std::numbers::pi;
    EXPECT_NEAR(angle, beta, tol) << "tolerance " << tol << " deg over " << rows << " rows";
    // The jump is sampled 1.5-3.5 sigma behind a front smeared over ~3 cells, in a layer only
    // ~8 cells wide next to the staircase wall: a 10 % band (measured -5.6 %). The exact jump is
    // tested in 1-D below.
    EXPECT_NEAR(f.density_ratio / n_rh.density_ratio, 1.0, 0.10);
  }
  EXPECT_EQ(s.positivity_fixes(), 0u);
}

// docs/validation-cases.md D1: a shock reflected from a wall brings gas arriving at u = (2
// c1/(gamma+1)) (M - 1/M) to rest; the shocked state obeys Rankine-Hugoniot at Mach M within 0.5 %.
TEST(Continuum, NormalShockJumpsMatchRankineHugoniot) {
  for (double M : {2.0, 3.0, 7.0}) {
    const double g = 5.0 / 3.0, T1 = 1.0, c1 = std::sqrt(g * T1),
                 u = 2 * c1 / (g + 1) * (M - 1 / M);
    SolverSpec sp;
    sp.nx = 400;
    sp.dx = 0.05;
    sp.diameter = 1e-3;
    sp.viscous = false;
    sp.cooling = false;
    sp.bc = {Boundary::inflow, Boundary::wall, Boundary::periodic, Boundary::periodic};
    sp.inflow[0] = {1.0, u, 0.0, T1};
    Solver s(sp);
    for (int i = 0; i < sp.nx; ++i) s.set(i, 0, {1.0, u, 0.0, T1});
    const auto rh = granshock::fields::normal_shock(M, g);
    const double w = c1 * M - u;  // shock speed (leftward) in the lab frame
    const double t = 0.6 * sp.nx * sp.dx / w;
    s.run_until(t);
    // average over the middle of the shocked region (away from the wall and the front)
    const double x_front = sp.nx * sp.dx - w * t;
    double rho = 0, T = 0;
    int n = 0;
    for (int i = 0; i < sp.nx; ++i) {
      const double x = (i + 0.5) * sp.dx;
      if (x < x_front + 0.25 * (sp.nx * sp.dx - x_front) ||
          x > sp.nx * sp.dx - 0.25 * (sp.nx * sp.dx - x_front))
        continue;
      rho += s.get(i, 0).n, T += s.get(i, 0).T, ++n;
    }
    rho /= n, T /= n;
    EXPECT_NEAR(rho / rh.density_ratio, 1.0, 0.005) << "M = " << M;
    EXPECT_NEAR(T / rh.temperature_ratio, 1.0, 0.005) << "M = " << M;
  }
}

// Steady plane Couette flow between no-slip isothermal walls moving at -U and +U (elastic gas,
// nu ~ 0.01, L = 10 sigma, U = 0.3 sqrt(T)). For the chosen coefficients (set A) the analytic
// steady state with coefficients frozen at the wall state is u = U (2y/L - 1) and
// T = T_w + tau^2 y (L - y) / (2 eta kappa) with tau = eta 2U/L; the coefficients vary by ~0.6 %
// across the channel (T rises by ~1.2 %), which bounds the deviations asserted: u within 2e-3 U
// of linear, T within 3 % of its analytic rise. Exact: the shear stress is uniform (steady
// momentum balance) and the heat leaving through the walls equals the walls' work 2 tau U.
// Both schemes: the paper's central differences with forward Euler are stable here (cell
// Reynolds number ~ 0.1) and, without HLLE's dissipation, give a shear stress uniform to 1e-6.
// The implicit steady-state path (pseudo-transient Newton-Krylov on the MUSCL-HLLE residual)
// must meet the same assertions: it solves for the steady state of the same discretisation.
TEST(Continuum, CouetteFlowMatchesAnalyticProfiles) {
  for (const int path : {0, 1, 2, 3}) {
    const auto scheme = path == 1 ? SolverSpec::Scheme::paper : SolverSpec::Scheme::muscl_hlle;
    const bool implicit = path == 2, hllc = path == 3;
    SolverSpec sp;
    sp.scheme = scheme;
    if (hllc) sp.riemann = SolverSpec::Riemann::hllc;
    sp.nx = 1;
    sp.ny = 20;
    sp.dx = sp.dy = 0.5;
    sp.restitution = 1.0;
    sp.cooling = false;
    sp.bc = {Boundary::periodic, Boundary::periodic, Boundary::thermal_wall,
             Boundary::thermal_wall};
    const double U = 0.3, Tw = 1.0, L = sp.ny * sp.dy, n0 = 6 * 0.01 / std::numbers::pi;
    sp.wall_state[2] = {0, -U, 0, Tw};
    sp.wall_state[3] = {0, +U, 0, Tw};
    Solver s(sp);
    for (int j = 0; j < sp.ny; ++j) s.set(0, j, {n0, U * (2 * s.yc(j) / L - 1), 0, Tw});
    if (implicit) {
      ImplicitOptions opt;
      opt.rtol = 1e-10;
      const ImplicitStatus st = solve_steady(s, opt);
      ASSERT_TRUE(st.converged) << st.stop_reason << " after " << st.iteration;
      std::printf("Couette (implicit): steady after %d pseudo steps\n", st.iteration);
    } else {
      s.run_until(200.0);  // ~20 viscous diffusion times L^2 eta / rho
    }
    const auto ta = [&](const Primitive& p) {
      const double nu = p.n * std::numbers::pi / 6;
      return transport_a(p.n, p.T, 1.0, g0(RadialDistribution::carnahan_starling, nu));
    };
    std::vector<double> tau;
    for (int j = 0; j + 1 < sp.ny; ++j) {
      const Primitive a = s.get(0, j), b = s.get(0, j + 1);
      const Primitive f{0.5 * (a.n + b.n), 0.5 * (a.u + b.u), 0, 0.5 * (a.T + b.T)};
      tau.push_back(ta(f).shear * (b.u - a.u) / sp.dy);
    }
    const double tau0 = tau[tau.size() / 2];
    // The physical shear stress is uniform to 1e-4: the total momentum flux is exactly uniform, and
    // HLLE's own dissipation of the shear wave (proportional to rho c) takes the rest (measured
    // 1.8e-5; HLLC and the central scheme 2e-13 and 2e-9).
    // HLLC keeps the shear wave: no numerical shear stress, uniform as the central scheme's
    const bool central = scheme == SolverSpec::Scheme::paper || hllc;
    double spread = 0;
    for (double t : tau) spread = std::max(spread, std::abs(t / tau0 - 1.0));
    for (double t : tau) EXPECT_NEAR(t / tau0, 1.0, central ? 1e-6 : 1e-4) << (hllc ? "hllc" : "");
    const Primitive wall{s.get(0, 0).n, 0, 0, Tw};
    const Transport tw = ta(wall);
    double worst_u = 0, worst_T = 0;
    const double tau_a = tw.shear * 2 * U / L,
                 rise = tau_a * tau_a * L * L / (8 * tw.shear * tw.conductivity);
    for (int j = 0; j < sp.ny; ++j) {
      const double y = s.yc(j);
      worst_u = std::max(worst_u, std::abs(s.get(0, j).u - U * (2 * y / L - 1)) / U);
      const double T_exact = Tw + tau_a * tau_a * y * (L - y) / (2 * tw.shear * tw.conductivity);
      worst_T = std::max(worst_T, std::abs(s.get(0, j).T - T_exact) / rise);
    }
    std::printf(
        "Couette (%s): u within %.2e U of linear, T within %.2e of the analytic rise %.4f, shear "
        "stress "
        "uniform to %.1e, tau / (eta 2U/L) = %.5f\n",
        implicit                              ? "implicit"
        : hllc                                ? "muscl_hllc"
        : scheme == SolverSpec::Scheme::paper ? "paper"
                                              : "muscl_hlle",
        worst_u, worst_T, rise, spread, tau0 / tau_a);
    EXPECT_LT(worst_u, 2e-3);
    EXPECT_LT(worst_T, 0.03);
    // heat out through both walls (Fourier at the faces, Dirichlet T_w there) = work of the walls
    const Primitive c0 = s.get(0, 0), c1 = s.get(0, sp.ny - 1);
    const double q_out =
        ta({c0.n, 0, 0, 0.5 * (c0.T + Tw)}).conductivity * (c0.T - Tw) / (0.5 * sp.dy) +
        ta({c1.n, 0, 0, 0.5 * (c1.T + Tw)}).conductivity * (c1.T - Tw) / (0.5 * sp.dy);
    EXPECT_NEAR(q_out / (2 * tau0 * U), 1.0, 0.02);
  }
}

// Steady Fourier conduction between walls at T = 1 and 2 (gas at rest, nu ~ 1e-3, L = 20 sigma):
// in the dilute limit kappa = kappa_0 sqrt(T), so the constant heat flux makes T^{3/2} linear in
// y, whatever the density profile (density corrections to kappa, 4.8 nu ~ 0.5 %, bound the
// tolerance: T within 0.5 %). In this closed box the mass is conserved to round-off. (The
// pressure, which relaxes at the dilute gas's slow rate p / eta ~ 0.01 per tau, is not yet
// uniform after these 12 diffusion times and is not asserted.)
// The implicit path reaches the steady state of the discretisation; a closed box's total
// mass is not fixed by the steady equations, and local pseudo-time steps with inexact linear
// solves let it drift: asserted to stay within 1e-6.
TEST(Continuum, FourierConductionMatchesAnalyticProfile) {
  for (const bool implicit : {false, true}) {
    SolverSpec sp;
    sp.nx = 1;
    sp.ny = 40;
    sp.dx = sp.dy = 0.5;
    sp.restitution = 1.0;
    sp.cooling = false;
    sp.bc = {Boundary::periodic, Boundary::periodic, Boundary::thermal_wall,
             Boundary::thermal_wall};
    const double T1 = 1.0, T2 = 2.0, L = sp.ny * sp.dy, n0 = 6 * 1e-3 / std::numbers::pi;
    sp.wall_state[2] = {0, 0, 0, T1};
    sp.wall_state[3] = {0, 0, 0, T2};
    Solver s(sp);
    for (int j = 0; j < sp.ny; ++j) s.set(0, j, {n0, 0, 0, T1 + (T2 - T1) * s.yc(j) / L});
    const double m0 = s.totals()[0];
    if (implicit) {
      ImplicitOptions opt;
      opt.rtol = 1e-10;
      const ImplicitStatus st = solve_steady(s, opt);
      ASSERT_TRUE(st.converged) << st.stop_reason << " after " << st.iteration;
      EXPECT_NEAR(s.totals()[0] / m0, 1.0, 1e-6);
      // (the pressure of this steady state is not uniform: HLLE's dissipation carries mass down a
      // density gradient even at rest, which a small steady velocity balances; at this Knudsen
      // number, mean free path ~ 100 sigma, the discrete steady state differs from p = const by ~10
      // %)
    } else {
      s.run_until(15.0);
      EXPECT_NEAR(s.totals()[0] / m0, 1.0, 1e-13);
    }
    double worst = 0;
    for (int j = 0; j < sp.ny; ++j) {
      const double y = s.yc(j);
      const double T_exact =
          std::pow(std::pow(T1, 1.5) + (std::pow(T2, 1.5) - std::pow(T1, 1.5)) * y / L, 2.0 / 3.0);
      worst = std::max(worst, std::abs(s.get(0, j).T / T_exact - 1));
    }
    std::printf("Fourier (%s): T within %.2e of the T^{3/2}-linear profile\n",
                implicit ? "implicit" : "explicit", worst);
    EXPECT_LT(worst, 5e-3);
  }
}

// docs/validation-cases.md D1 with the dense equation of state (e = 1, nu = 0.2, Z = 1 + 4 nu g0
// = 2.4): a shock reflected from a wall. The dense Hugoniot is solved here independently of the
// solver (bisection on the shocked density, with p = n T (1 + 4 nu g0_CS) and internal energy 3/2 n
// T per unit volume, as for hard spheres): the solver's shocked plateau matches it within 0.5 %.
TEST(Continuum, DenseNormalShockMatchesDenseHugoniot) {
  const double nu1 = 0.2, n1 = 6 * nu1 / std::numbers::pi, T1 = 1.0;
  auto p_of = [](double n, double T) {
    const double nu = n * std::numbers::pi / 6;
    return n * T * (1 + 4 * nu * (1 - nu / 2) / std::pow(1 - nu, 3));
  };
  SolverSpec sp;
  sp.nx = 400;
  sp.dx = 0.05;
  sp.viscous = false;
  sp.cooling = false;
  sp.restitution = 1.0;
  sp.bc = {Boundary::inflow, Boundary::wall, Boundary::periodic, Boundary::periodic};
  Solver probe(sp);
  const double c1 = probe.sound_speed(n1, T1);
  for (double mach_in : {1.5, 3.0}) {
    const double u = mach_in * c1;  // toward the wall
    // unknown shocked density n2 (gas at rest); shock speed s from mass, p2 from momentum, T2 from
    // the EOS; the energy balance per particle in the shock frame is the residual
    auto state = [&](double n2, double& s, double& T2) {
      s = n1 * u / (n2 - n1);
      const double p2 = n1 * (u + s) * (u + s) + p_of(n1, T1) - n2 * s * s;
      const double nu2 = n2 * std::numbers::pi / 6;
      T2 = p2 / (n2 * (1 + 4 * nu2 * (1 - nu2 / 2) / std::pow(1 - nu2, 3)));
      return (1.5 * T1 + p_of(n1, T1) / n1 + 0.5 * (u + s) * (u + s)) -
             (1.5 * T2 + p2 / n2 + 0.5 * s * s);
    };
    double lo = n1 * (1 + 1e-6), hi = 0.6 * 6 / std::numbers::pi, s_sh = 0, T2 = 0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (state(mid, s_sh, T2) > 0 ? hi : lo) = mid;  // the residual rises through the root
    }
    const double n2 = 0.5 * (lo + hi);
    state(n2, s_sh, T2);
    sp.inflow[0] = {n1, u, 0.0, T1};
    Solver s(sp);
    for (int i = 0; i < sp.nx; ++i) s.set(i, 0, {n1, u, 0.0, T1});
    const double L = sp.nx * sp.dx, t = 0.6 * L / s_sh;
    s.run_until(t);
    const double x_front = L - s_sh * t;
    double n = 0, T = 0;
    int k = 0;
    for (int i = 0; i < sp.nx; ++i) {
      const double x = (i + 0.5) * sp.dx;
      if (x < x_front + 0.25 * (L - x_front) || x > L - 0.25 * (L - x_front)) continue;
      n += s.get(i, 0).n, T += s.get(i, 0).T, ++k;
    }
    n /= k, T /= k;
    std::printf(
        "dense shock, inflow Mach %.1f: n2/n1 %.4f (Hugoniot %.4f), T2/T1 %.4f (Hugoniot %.4f)\n",
        mach_in, n / n1, n2 / n1, T / T1, T2 / T1);
    EXPECT_NEAR(n / n2, 1.0, 0.005);
    EXPECT_NEAR(T / T2, 1.0, 0.005);
  }
}

// docs/validation-cases.md D2 beyond detachment: at Mach 8 (gamma = 5/3) no attached shock exists
// on a wedge of half-angle 50 deg (detachment at 35.5 deg): a bow shock stands off ahead of the
// tip. The stand-off (where the density on the centreline first reaches 1.5x the free stream) is
// more than 2 sigma ahead of the tip; on the 15 deg wedge, with the same grid (1 sigma cells), it
// is within a cell.
TEST(Continuum, DetachedBowShockBeyondDetachmentAngle) {
  const double M = 8.0, T = 1.0, U = M * std::sqrt(5.0 / 3.0 * T);
  // the detachment angle against tests/data/riemann_reference.json (35.544 deg, scipy's maximum of
  // theta-beta-M); 1e-6 deg (it accepted anything in (15, 50))
  const double det = granshock::fields::detachment_angle(M, 5.0 / 3.0) * 180 / std::numbers::pi;
  int matched = 0;
  // the file held in a variable: a range-for over a member of the temporary dangled
  const nlohmann::json ref_detachment = granshock::test::data("riemann_reference.json");
  for (const auto& r : ref_detachment["detachment"]) {
    if (r["mach"].get<double>() != M) continue;
    EXPECT_NEAR(det, r["theta_deg"].get<double>(), 1e-6);
    ++matched;
  }
  EXPECT_EQ(matched, 1);
  EXPECT_LT(det, 50.0);  // so the 50 deg wedge below is beyond detachment and the 15 deg one not
  EXPECT_GT(det, 15.0);
  double standoff[2];
  int k = 0;
  for (double half_angle : {50.0, 15.0}) {
    const granshock::md::Prism2D w =
        granshock::md::make_wedge({0.0, 0.0}, 20.0, half_angle * std::numbers::pi / 180.0, {});
    SolverSpec sp = wedge_flow(w, 1.0, -40, -25, 80, 40, {1.0, 0.0, -U, T});
    sp.diameter = 1e-3;
    sp.viscous = false;
    sp.cooling = false;
    Solver s(sp);
    fill(s, {1.0, 0.0, -U, T});
    s.run_until(4.0 * 40.0 / U);
    // centreline (x = 0 lies on a face between columns 39 and 40: their mean), from the top down
    standoff[k] = 0;
    for (int j = sp.ny - 1; j >= 0; --j) {
      if (s.solid(39, j) || s.solid(40, j)) break;
      if (0.5 * (s.get(39, j).n + s.get(40, j).n) > 1.5) {
        standoff[k] = s.yc(j);
        break;
      }
    }
    std::printf("half-angle %.0f deg (detachment %.1f): density 1.5x at %.2f sigma above the tip\n",
                half_angle, det, standoff[k]);
    ++k;
  }
  EXPECT_GT(standoff[0], 2.0);
  EXPECT_LT(standoff[1], 1.0);
}

// The wedge slip readings (docs/theory.md 5.2) act with the right sign and strength on a viscous
// Mach-2 flow onto a 20 deg wedge (elastic, nu ~ 0.01, 2 sigma cells). Mean downstream slip
// speed u_t of the fluid cells next to the faces, 4-14 sigma below the tip:
// - C (Navier slip) with a slip length of 0.3 sigma drags the layer: u_t below half of free slip;
// - B (Coulomb stress ratio r = 0.5) opposes the slip: u_t below free slip;
// - A (d u_t/dn = d u_n/dn) on an impinging flow (d u_n/dn < 0) pushes the layer downstream:
//   u_t above free slip. (Nothing in reading A feeds back on u_t: in this dilute, viscous flow the
//   layer runs away to many times the inflow speed — measured 19x at 1 sigma cells. A finding
//   about the literal reading, recorded in docs/paper.md; the sign is what is asserted.)
TEST(Continuum, WedgeSlipReadingsActWithTheRightSign) {
  const double M = 2.0, T = 1.0, U = M * std::sqrt(5.0 / 3.0 * T), n0 = 6 * 0.01 / std::numbers::pi;
  const granshock::md::Prism2D w =
      granshock::md::make_wedge({0.0, 0.0}, 20.0, 20.0 * std::numbers::pi / 180.0, {});
  auto run = [&](SolverSpec::Slip slip, double ratio, double length) {
    SolverSpec sp = wedge_flow(w, 2.0, -20, -26, 20, 18, {n0, 0.0, -U, T});
    sp.restitution = 1.0;
    sp.cooling = false;
    sp.slip = slip;
    sp.slip_ratio = ratio;
    sp.slip_length = length;
    sp.vacuum_density =
        0.2 * n0;  // as granshock continuum does: the lee's near-vacuum would stall the step
    Solver s(sp);
    fill(s, {n0, 0.0, -U, T});
    s.run_until(2.0 * 35.0 / U);
    return wall_layer_slip(s, w);
  };
  const double free = run(SolverSpec::Slip::free, 1.0, 0.0);
  const double a = run(SolverSpec::Slip::A, 1.0, 0.0);
  const double b = run(SolverSpec::Slip::B, 0.5, 0.0);
  const double c = run(SolverSpec::Slip::C, 1.0, 0.3);
  std::printf("wall-layer slip speed: free %.3f, A %.3f, B %.3f, C %.3f (inflow speed %.3f)\n",
              free, a, b, c, U);
  EXPECT_GT(free, 0.3 * U);
  EXPECT_GT(a, free);
  EXPECT_LT(b, free);
  EXPECT_LT(c, 0.5 * free);
}

// The kinetic wall (docs/theory.md 5.4; wedge.slip = "kinetic") on the Mach-2 wedge where reading
// A runs away: the wedge's own Walton coefficients (e 0.97, mu 0.15, beta0 0.35), steady states by
// the implicit path on 2, 1 and 0.5 sigma cells. Mean downstream slip u_t of the fluid cells next
// to the faces 4-14 sigma below the tip:
// - bounded: below the free-slip value on every grid (the wall's stress always opposes the slip,
//   and is at most mu (1 + e) p/2), where reading A gives many times the inflow speed;
// - grid-convergent: the change 1 -> 0.5 sigma is smaller than the change 2 -> 1 sigma.
TEST(Continuum, KineticWallSlipIsBoundedAndConvergesWithTheGrid) {
  const double M = 2.0, T = 1.0, U = M * std::sqrt(5.0 / 3.0 * T), n0 = 6 * 0.01 / std::numbers::pi;
  const granshock::md::Prism2D w =
      granshock::md::make_wedge({0.0, 0.0}, 20.0, 20.0 * std::numbers::pi / 180.0, {});
  auto run = [&](SolverSpec::Slip slip, double h) {
    SolverSpec sp = wedge_flow(w, h, -20, -26, static_cast<int>(40 / h), static_cast<int>(36 / h),
                               {n0, 0.0, -U, T});
    sp.restitution = 1.0;
    sp.cooling = false;
    sp.slip = slip;
    sp.wall = {0.97, 0.15, 0.35, 0.4};
    sp.vacuum_density = 0.2 * n0;
    Solver s(sp);
    fill(s, {n0, 0.0, -U, T});
    ImplicitOptions opt;
    opt.check_time = 35.0 / U;
    const ImplicitStatus st = solve_steady(s, opt);
    EXPECT_TRUE(st.converged) << st.stop_reason << " after " << st.iteration << " at h = " << h;
    const double slip_speed = wall_layer_slip(s, w);
    std::printf("h = %.1f sigma, %s: %d pseudo steps, wall-layer slip %.4f (inflow speed %.3f)\n",
                h, slip == SolverSpec::Slip::kinetic ? "kinetic" : "free", st.iteration, slip_speed,
                U);
    return slip_speed;
  };
  const double free = run(SolverSpec::Slip::free, 1.0);
  const double k2 = run(SolverSpec::Slip::kinetic, 2.0), k1 = run(SolverSpec::Slip::kinetic, 1.0),
               k05 = run(SolverSpec::Slip::kinetic, 0.5);
  for (double k : {k2, k1, k05}) {
    EXPECT_GT(k, 0.0);
    EXPECT_LT(k, free);
  }
  EXPECT_LT(std::abs(k05 - k1), std::abs(k1 - k2));
}

// The plates' energy bookkeeping: on a uniform periodic state (fluxes cancel) one forward-Euler
// step changes the total energy and momentum by exactly what Solver::plate_totals reports, to
// round-off (docs/theory.md 3.5).
TEST(Continuum, PlateSourcesAreBookedExactly) {
  SolverSpec sp;
  sp.scheme = SolverSpec::Scheme::paper;
  sp.nx = sp.ny = 8;
  sp.dx = sp.dy = 1.0;
  sp.cooling = false;
  sp.plates.on = true;
  sp.plates.law = {0.97, 0.15, 0.35, 0.4};
  Solver s(sp);
  fill(s, {0.03, 0.2, -3.0, 0.4, 0.3});
  const auto before = s.totals();
  const PlateRates rate = s.plate_totals();
  const double dt = s.step(1e-3);
  const auto after = s.totals();
  EXPECT_LT(rate.energy, 0.0);
  EXPECT_NEAR((after[3] - before[3]) / (rate.energy * dt), 1.0, 1e-10);
  EXPECT_NEAR((after[2] - before[2]) / (rate.fy * dt), 1.0, 1e-10);
  EXPECT_NEAR((after[1] - before[1]) / (rate.fx * dt), 1.0, 1e-10);
  EXPECT_NEAR(after[0], before[0], 1e-15 * before[0]);
}

// T_zz relaxes toward T by the pair collisions at the Maxwell rate p / eta (docs/theory.md 3.5,
// the 3-D model, plates.slab_collisions = false): a uniform gas at rest between elastic smooth
// plates (no plate loss, no drag), T_zz = 0.4 T at first: (T_zz - T)(t) = (T_zz - T)(0) exp(-p t /
// eta), with T unchanged (the relaxation moves energy between components only). SSP-RK2 steps of
// r dt ~ 1e-3: error ~ (r dt)^2 r t ~ 1e-6.
TEST(Continuum, OutOfPlaneTemperatureRelaxesAtTheMaxwellRate) {
  SolverSpec sp;
  sp.nx = sp.ny = 4;
  sp.dx = sp.dy = 1.0;
  sp.cooling = false;
  sp.restitution = 1.0;
  sp.plates.on = true;
  sp.plates.slab_collisions = false;
  sp.plates.law = {1.0, 0.0, -1.0, 0.4};
  Solver s(sp);
  const double n = 6 * 0.05 / std::numbers::pi, T = 1.0;
  fill(s, {n, 0.0, 0.0, T, 0.4 * T});
  const double nu = 0.05;
  const auto t = transport_a(n, T, 1.0, g0(RadialDistribution::carnahan_starling, nu));
  const double rate = t.pressure / t.shear, t_end = 2.0 / rate;
  while (s.time() < t_end) s.step(std::min(1e-3 / rate, t_end - s.time()));
  const Primitive p = s.get(1, 2);
  EXPECT_NEAR(p.T, T, 1e-12);
  EXPECT_NEAR((p.Tz - T) / ((0.4 - 1.0) * T * std::exp(-rate * s.time())), 1.0, 1e-5);
}

// Between the paper's plates (1.6 sigma, slab_collisions on, docs/theory.md 3.6) the pair
// collisions exchange energy with T_zz at the slab's rate: the same uniform gas, inelastic pairs
// (e = 0.9) with the cooling on, against dT_zz/dt = 2 z / n and (3/2) n dT/dt = energy of
// slab_pair_rates integrated here by RK4 (1e4 steps). The solver's SSP-RK2 steps of r dt ~ 1e-3
// with its cooling split off (Lie splitting, first order): error ~ r dt ~ 1e-3 of the change. The
// slab exchanges 4x slower than the 3-D gas's Maxwell rate, and its pairs cool mostly the plane:
// T_zz ends above T (1.09 T), where the 3-D model keeps T_zz / T -> 1.
TEST(Continuum, OutOfPlaneTemperatureExchangesAtTheSlabRate) {
  SolverSpec sp;
  sp.nx = sp.ny = 4;
  sp.dx = sp.dy = 1.0;
  sp.restitution = 0.9;
  sp.plates.on = true;
  sp.plates.law = {1.0, 0.0, -1.0, 0.4};
  Solver s(sp);
  const double n = 6 * 0.05 / std::numbers::pi, T0 = 1.0, Tz0 = 0.4;
  fill(s, {n, 0.0, 0.0, T0, Tz0});
  const double g = g0(RadialDistribution::carnahan_starling, 0.05);
  const SlabGeometry geo{sp.plates.gap, 1.0};
  auto deriv = [&](double T, double Tz) {
    const SlabPairRates r = slab_pair_rates(geo, n, 0.5 * (3 * T - Tz), Tz, 0.9, g, 1.0);
    return std::pair{r.energy / (1.5 * n), 2 * r.z / n};
  };
  const double rate = slab_pair_rates(geo, n, 0.8, 1.4, 1.0, g, 1.0).relax, t_end = 2.0 / rate;
  double T = T0, Tz = Tz0;
  const int M = 10000;
  const double h = t_end / M;
  for (int k = 0; k < M; ++k) {
    const auto [a1, b1] = deriv(T, Tz);
    const auto [a2, b2] = deriv(T + 0.5 * h * a1, Tz + 0.5 * h * b1);
    const auto [a3, b3] = deriv(T + 0.5 * h * a2, Tz + 0.5 * h * b2);
    const auto [a4, b4] = deriv(T + h * a3, Tz + h * b3);
    T += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    Tz += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
  }
  while (s.time() < t_end) s.step(std::min(1e-3 / rate, t_end - s.time()));
  const Primitive p = s.get(1, 2);
  EXPECT_NEAR((p.T - T0) / (T - T0), 1.0, 2e-3);
  EXPECT_NEAR((p.Tz - Tz0) / (Tz - Tz0), 1.0, 2e-3);
  const double maxwell = transport_a(n, T0, 1.0, g).pressure / transport_a(n, T0, 1.0, g).shear;
  EXPECT_GT(maxwell / rate, 3.0);
  std::printf(
      "slab exchange: rate %.4g (Maxwell p/eta %.4g), T %.5f (ODE %.5f), T_zz %.5f (ODE "
      "%.5f)\n",
      rate, maxwell, p.T, T, p.Tz, Tz);
}
