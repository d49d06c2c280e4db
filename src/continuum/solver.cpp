// SPDX-License-Identifier: MIT
#include "continuum/solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <limits>
#include <numbers>

#include "continuum/reconstruction.hpp"
#include "continuum/riemann.hpp"
#include "continuum/sources.hpp"
#include "continuum/viscous.hpp"
#include "core/error.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granshock::continuum {

namespace {
// T_inplane of a state with the plates: T = (2 T_inplane + T_zz) / 3
double in_plane(const Primitive& q) {
  return std::max(0.5 * (3.0 * q.T - std::max(q.Tz, 0.0)), 0.0);
}
}  // namespace

Solver::Solver(SolverSpec spec)
    : spec_(spec),
      eos_{spec.mass,
           spec.diameter,
           spec.restitution,
           spec.g0,
           spec.plates.on && spec.plates.slab_collisions,
           {spec.plates.gap, spec.diameter}} {
  if (spec_.nx < 1 || spec_.ny < 1 || !(spec_.dx > 0) || !(spec_.dy > 0))
    throw ConfigError(fmt::format("continuum grid: {} x {} cells of {} x {} sigma is not a grid",
                                  spec_.nx, spec_.ny, spec_.dx, spec_.dy));
  if (spec_.bc[0] == Boundary::exchange || spec_.bc[1] == Boundary::exchange)
    throw ConfigError("continuum: exchange boundaries are for the y sides only (slabs in y)");
  for (int side = 0; side < 4; ++side) {
    const auto& prof = spec_.inflow_profile[side];
    const std::size_t want = static_cast<std::size_t>(side < 2 ? spec_.ny : spec_.nx);
    if (!prof.empty() && prof.size() != want)
      throw ConfigError(
          fmt::format("continuum: the inflow profile of side {} has {} states, the grid needs {}",
                      side, prof.size(), want));
  }
  const std::size_t n = static_cast<std::size_t>(spec_.nx + 4) * (spec_.ny + 4);
  U_.assign(n, to_cons(Primitive{}));
  U1_ = R_ = U_;
  solid_.assign(n, 0);
  if (spec_.solid_distance) {
    if (!spec_.solid_normal) throw ConfigError("continuum: a solid needs its surface normal too");
    for (int j = -2; j < spec_.ny + 2; ++j)
      for (int i = -2; i < spec_.nx + 2; ++i)
        solid_[idx(i, j)] = spec_.solid_distance(xc(i), yc(j)) < 0 ? 1 : 0;
  }
  // ghost cells of thermal-wall sides, marked once (side + 1) so that the flux kernel tests a byte
  thermal_.assign(n, 0);
  for (int j = -2; j < spec_.ny + 2; ++j)
    for (int i = -2; i < spec_.nx + 2; ++i) {
      const bool ghost = i < 0 || j < 0 || i >= spec_.nx || j >= spec_.ny;
      if (!ghost) continue;
      const int side = i < 0 ? 0 : i >= spec_.nx ? 1 : j < 0 ? 2 : 3;
      if (spec_.bc[side] == Boundary::thermal_wall)
        thermal_[idx(i, j)] = static_cast<std::uint8_t>(side + 1);
    }
}

double Solver::pressure(double n, double T) const { return eos_.pressure(n, T); }
double Solver::sound_speed(double n, double T) const { return eos_.sound_speed(n, T); }
double Solver::sound_speed(const Primitive& p) const {
  return eos_.pressure_and_sound_speed(p).second;
}
Solver::Cons Solver::to_cons(const Primitive& p) const { return continuum::to_cons(p, spec_.mass); }
Primitive Solver::to_prim(const Cons& c) const { return continuum::to_prim(c, spec_.mass); }

void Solver::set(int i, int j, const Primitive& p) { U_[idx(i, j)] = to_cons(p); }
Primitive Solver::get(int i, int j) const { return to_prim(U_[idx(i, j)]); }

void Solver::fill_ghosts(std::vector<Cons>& U) const {
  const int nx = spec_.nx, ny = spec_.ny;
  auto apply = [&](int side, int gi, int gj, int ii, int jj, int mi, int mj) {
    // (gi, gj) ghost; (ii, jj) periodic partner; (mi, mj) mirror/nearest interior cell
    Cons& g = U[idx(gi, gj)];
    switch (spec_.bc[side]) {
      case Boundary::periodic:
        g = U[idx(ii, jj)];
        break;
      case Boundary::outflow:
        g = U[idx(mi, mj)];
        break;
      case Boundary::wall:
        g = U[idx(mi, mj)];
        g[side < 2 ? 1 : 2] = -g[side < 2 ? 1 : 2];
        break;
      case Boundary::inflow: {
        const auto& prof = spec_.inflow_profile[side];
        if (prof.empty()) {
          g = to_cons(spec_.inflow[side]);
        } else {  // per column (y sides) or per row (x sides)
          const int along = side < 2 ? gj : gi, last = static_cast<int>(prof.size()) - 1;
          g = to_cons(prof[static_cast<std::size_t>(std::clamp(along, 0, last))]);
        }
        break;
      }
      case Boundary::exchange:
        break;  // filled from the neighbouring subdomain
      case Boundary::thermal_wall: {
        // mirror density; velocity and temperature reflected about the wall values, so that the
        // face (midway between cell and ghost) has exactly the wall velocity and temperature
        const Primitive c = to_prim(U[idx(mi, mj)]);
        const Primitive& w = spec_.wall_state[side];
        Primitive q = c;
        q.u = 2 * w.u - c.u;
        q.v = 2 * w.v - c.v;
        q.T = std::max(2 * w.T - c.T, 0.05 * w.T);
        g = to_cons(q);
        break;
      }
    }
  };
  // exchange rows are interior rows of a neighbour: their x ghosts (the corners) follow the x rule
  const int j_lo = spec_.bc[2] == Boundary::exchange ? -2 : 0;
  const int j_hi = spec_.bc[3] == Boundary::exchange ? ny + 2 : ny;
  for (int j = j_lo; j < j_hi; ++j)
    for (int k = 1; k <= 2; ++k) {
      apply(0, -k, j, nx - k, j, k - 1, j);
      apply(1, nx - 1 + k, j, k - 1, j, nx - k, j);
    }
  for (int i = -2; i < nx + 2; ++i)
    for (int k = 1; k <= 2; ++k) {
      if (spec_.bc[2] != Boundary::exchange) apply(2, i, -k, i, ny - k, i, k - 1);
      if (spec_.bc[3] != Boundary::exchange) apply(3, i, ny - 1 + k, i, k - 1, i, ny - k);
    }
}

Solver::Cons Solver::face_flux(const std::vector<Primitive>& P, std::size_t aa, std::size_t a,
                               std::size_t b, std::size_t bb, int dir, std::size_t a_lo,
                               std::size_t a_hi, std::size_t b_lo, std::size_t b_hi, double h_t,
                               bool first_order, double& max_speed, double& max_diff) const {
  const bool sa = solid_[a] != 0, sb = solid_[b] != 0;
  const bool wall = sa || sb;
  // 1. the two face states: against the immersed wall's mirror, a thermal wall's free-slip
  //    mirror, the cell values (first order) or the MUSCL reconstruction
  Primitive L, R;
  bool cell_values = false;  // L, R are the cells' own states (their p, c may be cached)
  std::pair<double, double> wn{0.0, 0.0};  // the immersed wall's normal at the fluid cell
  std::pair<double, double> fc{0.0, 0.0};  // and the fluid cell's centre
  const std::size_t f = sa ? b : a;        // the fluid cell of a wall face
  if (wall) {
    fc = centre_of(f);
    wn = spec_.solid_normal(fc.first, fc.second);
    const Primitive mq = mirror_state(P[f], wn.first, wn.second);
    L = sa ? mq : P[f];
    R = sa ? P[f] : mq;
  } else if (thermal_[a] || thermal_[b]) {
    // a thermal wall of the domain: exactly impermeable; the wall's velocity and temperature
    // act through the viscous and heat fluxes below (ghost values)
    const bool ghost_b = thermal_[b] != 0;
    const Primitive& q = ghost_b ? P[a] : P[b];
    Primitive mq = q;
    if (dir == 0)
      mq.u = -q.u;
    else
      mq.v = -q.v;
    L = ghost_b ? q : mq;
    R = ghost_b ? mq : q;
  } else if (first_order || solid_[aa] || solid_[bb] || spec_.scheme == SolverSpec::Scheme::paper) {
    L = P[a];  // first order next to a wall; the paper's central scheme uses the cell values
    R = P[b];
    cell_values = true;
  } else {
    L = muscl_face(P[aa], P[a], P[b], +1.0);
    R = muscl_face(P[a], P[b], P[bb], -1.0);
  }
  // 2. the inviscid flux (riemann.hpp)
  const FluxKind kind = spec_.scheme == SolverSpec::Scheme::paper    ? FluxKind::central
                        : spec_.riemann == SolverSpec::Riemann::hllc ? FluxKind::hllc
                                                                     : FluxKind::hlle;
  Cons F =
      cell_values && cell_eos_valid_
          ? riemann_flux(kind, face_side(eos_, L, dir, cell_eos_[a]),
                         face_side(eos_, R, dir, cell_eos_[b]), dir, max_speed)
          : riemann_flux(kind, face_side(eos_, L, dir), face_side(eos_, R, dir), dir, max_speed);
  if (wall) {
    // 3. the immersed wall's heat sink and slip traction (immersed_wall.hpp); positive toward b:
    //    heat into a solid b is +q, into a solid a is -q
    const auto [nxs, nys] = wn;
    const double surface = std::abs(dir == 0 ? nxs : nys);
    const Primitive& q = P[f];
    double tx = nys, ty = -nxs;  // the surface tangent, pointing downstream
    if (ty > 0) tx = -tx, ty = -ty;
    const double ut = q.u * tx + q.v * ty;
    if (spec_.slip == SolverSpec::Slip::kinetic) {
      // the kinetic wall: its stress and heat flux from one derivation, on every wall face
      const KineticWall kw = kinetic_wall(spec_.wall, eos_, q, ut);
      const double s = (sa ? 1.0 : -1.0) * surface;
      F[1] += s * (-kw.stress * tx);
      F[2] += s * (-kw.stress * ty);
      F[3] += s * (-kw.stress * ut) - s * kw.heat;  // the stress's power and the heat into the wall
      // the sticking regime relaxes u_t at rate drag / (rho h): an explicit limit like a
      // diffusivity
      const double h = std::min(spec_.dx, spec_.dy);
      max_diff = std::max(max_diff, kw.drag * h * surface / (spec_.mass * q.n));
      return F;
    }
    F[3] += (sa ? -1.0 : 1.0) * wall_heat_flux(spec_.wall_heat_coefficient, q, spec_.mass, surface);
    if (spec_.viscous && spec_.slip != SolverSpec::Slip::free && std::abs(nxs) > 0.1) {
      const double un = q.u * nxs + q.v * nys;
      grains::Transport t = transport_at(q);
      damp_in_vacuum(t, q.n, spec_.vacuum_density);
      const double tau = slip_stress(spec_.slip, spec_.slip_ratio, spec_.slip_length, eos_, q,
                                     t.shear, un, ut, spec_.solid_distance(fc.first, fc.second),
                                     std::min(spec_.dx, spec_.dy), max_diff);
      // traction -tau t on the fluid; a fluid b gains +F, a fluid a -F
      const double s = (sa ? 1.0 : -1.0) * surface;
      F[1] += s * (-tau * tx);
      F[2] += s * (-tau * ty);
      F[3] += s * (-tau * ut);  // its power on the slipping fluid
    }
  } else if (spec_.viscous) {
    // 4. viscous and heat fluxes (viscous.hpp) at the mean state of the two cells
    const Primitive& pa = P[a];
    const Primitive& pb = P[b];
    const Primitive fs{0.5 * (pa.n + pb.n), 0.5 * (pa.u + pb.u), 0.5 * (pa.v + pb.v),
                       0.5 * (pa.T + pb.T)};
    grains::Transport t = transport_at(fs);
    damp_in_vacuum(t, fs.n, spec_.vacuum_density);
    const double hn = dir == 0 ? spec_.dx : spec_.dy;
    auto tang = [&](double Primitive::*m) {
      return 0.25 * ((P[a_hi].*m - P[a_lo].*m) + (P[b_hi].*m - P[b_lo].*m)) / h_t;
    };
    const double dn_u = (pb.u - pa.u) / hn, dn_v = (pb.v - pa.v) / hn;
    FaceGradient g;
    g.dn_T = (pb.T - pa.T) / hn;
    g.dn_n = (pb.n - pa.n) / hn;
    if (dir == 0) {
      g.ux = dn_u;
      g.vx = dn_v;
      g.uy = tang(&Primitive::u);
      g.vy = tang(&Primitive::v);
    } else {
      g.uy = dn_u;
      g.vy = dn_v;
      g.ux = tang(&Primitive::u);
      g.vx = tang(&Primitive::v);
    }
    max_diff = std::max(max_diff, add_viscous_flux(F, dir, fs, t, g, spec_.mass));
  }
  return F;
}

void Solver::rhs(const std::vector<Cons>& U, std::vector<Cons>& R, double& max_speed_out,
                 double& max_diff_out, bool first_order) const {
  const int nx = spec_.nx, ny = spec_.ny;
  std::vector<Primitive>& P = prim_;
  P.resize(U.size());
  // Threads only pay on grids of some size: a parallel region costs microseconds, and with more
  // threads than free cores (ctest -j, MPI ranks) spinning threads cost far more.
  const bool par = static_cast<long>(nx) * ny >= 1024;
#ifdef _OPENMP
  const int nt = spec_.threads > 0 ? spec_.threads : omp_get_max_threads();
#endif
  // 1. primitive states of every cell, ghosts included
#pragma omp parallel for schedule(static) if (par) num_threads(nt)
  for (std::size_t k = 0; k < U.size(); ++k) {
    P[k] = to_prim(U[k]);
    // the explicit steps hand over positive states (positivity fallback); the implicit solver's
    // finite-difference probes of a near-vacuum cell (T/KE ~ 1e-9) may not: floor T as the
    // fallback does, so that a probe gives a finite rate
    if (!(P[k].T >= 1e-12)) P[k].T = std::isnan(P[k].T) ? P[k].T : 1e-12;
  }
  // a first-order residual (the implicit solver's Jacobian) or the paper's scheme uses the cells'
  // own states on every face: their pressure and sound speed once per cell, not once per face side
  cell_eos_valid_ = first_order || spec_.scheme == SolverSpec::Scheme::paper;
  if (cell_eos_valid_) {
    cell_eos_.resize(U.size());
#pragma omp parallel for schedule(static) if (par) num_threads(nt)
    for (std::size_t k = 0; k < U.size(); ++k) cell_eos_[k] = eos_.pressure_and_sound_speed(P[k]);
  }
  for (auto& r : R) r = Cons{};
  // 2. face fluxes: x faces added at once, y faces stored (face row r lies below cell row r) and
  //    added in a fixed order; each thread keeps its own maxima of the wave speed and the
  //    diffusivity (combined afterwards: the result does not depend on the number of threads)
  std::vector<Cons>& G = yflux_;
  G.assign(static_cast<std::size_t>(nx) * (ny + 1), Cons{});
  double ms = 0, md = 0;
#pragma omp parallel reduction(max : ms, md) if (par) num_threads(nt)
  {
    double ms_t = 0, md_t = 0;
#pragma omp for schedule(static)
    for (int j = 0; j < ny; ++j)
      for (int i = -1; i < nx; ++i) {
        if (solid_[idx(i, j)] && solid_[idx(i + 1, j)]) continue;
        const Cons F = face_flux(P, idx(i - 1, j), idx(i, j), idx(i + 1, j), idx(i + 2, j), 0,
                                 idx(i, j - 1), idx(i, j + 1), idx(i + 1, j - 1), idx(i + 1, j + 1),
                                 spec_.dy, first_order, ms_t, md_t);
        for (int k = 0; k < kVars; ++k) {
          if (i >= 0) R[idx(i, j)][k] -= F[k] / spec_.dx;
          if (i + 1 < nx) R[idx(i + 1, j)][k] += F[k] / spec_.dx;
        }
      }
    if (ny > 1) {
#pragma omp for schedule(static)
      for (int j = -1; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          if (solid_[idx(i, j)] && solid_[idx(i, j + 1)]) continue;
          G[static_cast<std::size_t>(j + 1) * nx + i] =
              face_flux(P, idx(i, j - 1), idx(i, j), idx(i, j + 1), idx(i, j + 2), 1, idx(i - 1, j),
                        idx(i + 1, j), idx(i - 1, j + 1), idx(i + 1, j + 1), spec_.dx, first_order,
                        ms_t, md_t);
        }
#pragma omp for schedule(static)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const Cons& below = G[static_cast<std::size_t>(j) * nx + i];
          const Cons& above = G[static_cast<std::size_t>(j + 1) * nx + i];
          for (int k = 0; k < kVars; ++k) {
            R[idx(i, j)][k] += below[k] / spec_.dy;
            R[idx(i, j)][k] -= above[k] / spec_.dy;
          }
        }
    }
    ms = std::max(ms, ms_t);
    md = std::max(md, md_t);
  }
  // 3. gravity (sources.hpp); cooling is added by the callers (split exactly, or as a source)
  if (spec_.gx != 0 || spec_.gy != 0)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) add_gravity(R[idx(i, j)], U[idx(i, j)], spec_.gx, spec_.gy);
  // 4. the thin cell's plates (plates.hpp): drag and plate collisions' energy, in fluid cells
  if (spec_.plates.on) {
    const double h = std::min(spec_.dx, spec_.ny > 1 ? spec_.dy : spec_.dx);
    // the plate terms depend on the cell's own state alone (64 quadrature nodes each): a cell
    // whose primitive state is bit for bit the one of the previous evaluation reuses its terms
    // (the implicit solver's coloured Jacobian perturbs one cell in nine per evaluation)
    plate_cache_.resize(U.size());
#pragma omp parallel for schedule(static) if (par) num_threads(nt)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t k = idx(i, j);
        if (solid_[k]) continue;
        const Primitive& q = P[k];
        PlateCache& c = plate_cache_[k];
        if (!c.valid || std::memcmp(&c.key, &q, sizeof q) != 0) {
          const PlateRates pr = plate_rates(spec_.plates, q, spec_.mass, spec_.diameter);
          // E_z: the plates' normal loss, and what the pair collisions give it
          const auto [z_pairs, relax] = pair_z_rate(q);
          c.key = q;
          c.valid = true;
          c.rate = {0.0, pr.fx, pr.fy, pr.energy, pr.z_energy + z_pairs};
          if (eos_.slab) c.cooling_factor = slab_cooling_factor(eos_.geometry, in_plane(q), q.Tz);
          // relaxation rates, as diffusivities over h^2
          c.diffusivity = std::max(relax * h * h, pr.stick_rate * h * h);
        }
        for (int v = 1; v < kVars; ++v) R[k][v] += c.rate[v];
      }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (!solid_[idx(i, j)]) md = std::max(md, plate_cache_[idx(i, j)].diffusivity);
  }
  max_speed_out = ms;
  max_diff_out = md;
}

PlateRates Solver::plate_totals() const {
  PlateRates t;
  if (!spec_.plates.on) return t;
  const double area = spec_.dx * spec_.dy;
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) continue;
      const PlateRates pr = plate_rates(spec_.plates, to_prim(U_[k]), spec_.mass, spec_.diameter);
      t.fx += pr.fx * area;
      t.fy += pr.fy * area;
      t.energy += pr.energy * area;
      t.drag_work += pr.drag_work * area;
    }
  return t;
}

double Solver::step(double dt_max) {
  fill_ghosts(U_);
  double smax, dmax;
  rhs(U_, R_, smax, dmax);
  check_finite_rates();
  const double h = std::min(spec_.dx, spec_.ny > 1 ? spec_.dy : spec_.dx);
  double dt = dt_max;
  if (smax > 0) dt = std::min(dt, spec_.cfl * h / smax);
  if (dmax > 0) dt = std::min(dt, 0.2 * h * h / dmax);
  if (!(dt > 0) || !std::isfinite(dt)) {
    // name the first cell whose state is not finite and positive
    const std::string bad = find_nonfinite(false);
    if (!bad.empty())
      throw SimulationError(fmt::format("continuum diverged at t = {:.6g} tau: {}", time_, bad));
    throw SimulationError(
        fmt::format("continuum: non-finite time step at t = {} (max wave speed {})", time_, smax));
  }
  const int nx = spec_.nx, ny = spec_.ny;
  const bool euler = spec_.scheme == SolverSpec::Scheme::paper;
  auto positive = [&](Cons& c, std::size_t k) {  // c is cell k of U_ or U1_
    Primitive p = to_prim(c);
    if (p.n > 0 && p.T > 0 && std::isfinite(p.T)) return;
    if (spec_.scheme == SolverSpec::Scheme::paper) {
      // the paper's scheme has no positivity safeguard: a non-physical state is its divergence
      const int i = static_cast<int>(k % (nx + 4)) - 2, j = static_cast<int>(k / (nx + 4)) - 2;
      throw SimulationError(fmt::format(
          "continuum (scheme = \"paper\") diverged at t = {:.6g} tau: {} = (n {}, u {}, "
          "v {}, T {}) in cell ({}, {}) at x = {:.3g}, y = {:.3g} sigma; the central "
          "scheme is unstable at this resolution (use scheme = \"muscl_hlle\")",
          time_, !(p.n > 0) ? "density" : "temperature", p.n, p.u, p.v, p.T, i, j, xc(i), yc(j)));
    }
    ++fixes_;  // positivity fallback: keep mass and momentum, floor the temperature
    if (fix_cell_.empty()) fix_cell_.assign(U_.size(), 0);
    ++fix_cell_[k];
    p.n = std::max(p.n, 1e-12);
    p.T = std::max(std::isfinite(p.T) ? p.T : 0.0, 1e-12);
    p.Tz = std::clamp(std::isfinite(p.Tz) ? p.Tz : 0.0, 0.0, 3.0 * p.T);
    c = to_cons(p);
  };
  if (!euler) {
    U1_ = U_;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t k = idx(i, j);
        if (solid_[k]) continue;
        for (int q = 0; q < kVars; ++q) U1_[k][q] = U_[k][q] + dt * R_[k][q];
        positive(U1_[k], k);
      }
    fill_ghosts(U1_);
    rhs(U1_, R_, smax, dmax);
    check_finite_rates(&U1_);
  }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) continue;
      if (euler)  // forward Euler (the paper's time stepping)
        for (int q = 0; q < kVars; ++q) U_[k][q] += dt * R_[k][q];
      else  // SSP-RK2 (Heun)
        for (int q = 0; q < kVars; ++q)
          U_[k][q] = 0.5 * U_[k][q] + 0.5 * (U1_[k][q] + dt * R_[k][q]);
      positive(U_[k], k);
      if (spec_.cooling && spec_.restitution < 1.0) {
        // (3/2) n dT/dt = -C T^{3/2} with C = gamma / T^{3/2} independent of T: integrated exactly.
        Primitive p = to_prim(U_[k]);
        const double T0 = p.T;
        p.T = cooled_temperature(p.n, p.T, pair_cooling(p, k), dt);
        // each component loses the same fraction (the 3-D model; else Tz = 0); in the slab
        // T_zz's share is in E_z's rate (pair_z_rate), and the in-plane motion takes the rest
        if (!eos_.slab) p.Tz *= p.T / T0;
        U_[k] = to_cons(p);
      }
    }
  time_ += dt;
  return dt;
}

void Solver::check_finite_rates(const std::vector<Cons>* stage) const {
  // std::max drops NaN, so a NaN wave speed never reaches the time step: sum the rates instead
  // (one NaN or a pair of opposite infinities makes the sum NaN) and name the cell if it is not
  // finite
  double sum = 0;
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const Cons& r = R_[idx(i, j)];
      sum += std::abs(r[0]) + std::abs(r[1]) + std::abs(r[2]) + std::abs(r[3]) + std::abs(r[4]);
    }
  if (std::isfinite(sum)) return;
  std::string where = find_nonfinite(true, stage);
  throw SimulationError(fmt::format("continuum diverged at t = {:.6g} tau: {}", time_,
                                    where.empty() ? std::string("a non-finite rate") : where));
}

std::string Solver::find_nonfinite(bool check_rates, const std::vector<Cons>* stage) const {
  const std::vector<Cons>& U = stage ? *stage : U_;
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      if (solid_[idx(i, j)]) continue;
      const Primitive p = to_prim(U[idx(i, j)]);
      const char* bad = !(std::isfinite(p.n) && p.n > 0) ? "density not finite and positive"
                        : !(std::isfinite(p.u) && std::isfinite(p.v)) ? "velocity not finite"
                        : !(std::isfinite(p.T) && p.T > 0) ? "temperature not finite and positive"
                                                           : nullptr;
      if (!bad && check_rates) {
        const Cons& r = R_[idx(i, j)];
        const char* names[] = {"mass rate not finite", "x-momentum rate not finite",
                               "y-momentum rate not finite", "energy rate not finite"};
        for (int q = 0; q < 4 && !bad; ++q)
          if (!std::isfinite(r[q])) bad = names[q];
      }
      if (bad)
        return fmt::format(
            "{}: (n {}, u {}, v {}, T {}) in cell ({}, {}) at x = {:.3g}, y = {:.3g} sigma", bad,
            p.n, p.u, p.v, p.T, i, j, xc(i), yc(j));
    }
  return {};
}

std::string Solver::find_runaway() const {
  if (!(spec_.energy_limit > 0)) return {};
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      if (solid_[idx(i, j)]) continue;
      const Cons& c = U_[idx(i, j)];
      const Primitive p = to_prim(c);
      if (p.n >= spec_.energy_check_density && c[3] > spec_.energy_limit * c[0])
        return fmt::format(
            "ran away: specific energy E/rho = {:.4g} (sigma/tau)^2, above the limit {:.4g} (1000 "
            "x the "
            "inflow's total enthalpy plus gravity's work across the grid; docs/theory.md 5.5), (n "
            "{}, u {}, "
            "v {}, T {}) in cell ({}, {}) at x = {:.3g}, y = {:.3g} sigma",
            c[3] / c[0], spec_.energy_limit, p.n, p.u, p.v, p.T, i, j, xc(i), yc(j));
    }
  return {};
}

void Solver::evaluate_rates(bool first_order) {
  fill_ghosts(U_);
  double smax, dmax;
  rhs(U_, R_, smax, dmax, first_order);
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) {
        R_[k] = Cons{};
        continue;
      }
      if (spec_.cooling && spec_.restitution < 1.0) {
        const Primitive p = to_prim(U_[k]);
        const double gamma = pair_cooling(p, k);
        R_[k][3] -= gamma;
        // the pair collisions' loss shared by the three components: T_zz's part is T_zz / (3 T)
        // (the 3-D model; in the slab it is in E_z's rate, pair_z_rate)
        if (spec_.plates.on && !eos_.slab) R_[k][4] -= gamma * p.Tz / (3.0 * p.T);
      }
    }
}

double Solver::pair_cooling(const Primitive& p, std::size_t k) const {
  const double gamma = transport_at(p).cooling;
  if (!eos_.slab) return gamma;
  // the residual's plate cache holds the factor of this very state (the implicit solver's
  // finite-difference Jacobian evaluates the residual many times over)
  if (k < plate_cache_.size() && plate_cache_[k].valid &&
      std::memcmp(&plate_cache_[k].key, &p, sizeof p) == 0)
    return gamma * plate_cache_[k].cooling_factor;
  return gamma * slab_cooling_factor(eos_.geometry, in_plane(p), p.Tz);
}

std::pair<double, double> Solver::pair_z_rate(const Primitive& q) const {
  if (!eos_.slab) {
    // relaxation toward isotropy at the Maxwell rate p / eta (the traceless pressure tensor's
    // relaxation time eta / p); the inelastic share is booked with the cooling
    const double relax = eos_.pressure(q.n, q.T) / std::max(transport_at(q).shear, 1e-300);
    return {-0.5 * q.n * (q.Tz - q.T) * relax, relax};
  }
  // the slab's Gaussian exchange (thin_cell.hpp) with the loss's out-of-plane share; no loss
  // where the cooling is off
  const double e = spec_.cooling ? spec_.restitution : 1.0;
  const SlabPairRates r =
      slab_pair_rates(eos_.geometry, q.n, in_plane(q), q.Tz, e,
                      grains::g0(spec_.g0, eos_.volume_fraction(q.n)), spec_.mass);
  return {r.z, r.relax};
}

grains::Transport Solver::transport_at(const Primitive& p) const {
  const double nu = eos_.volume_fraction(p.n);
  return spec_.transport_b
             ? grains::transport_b(p.n, p.T, spec_.restitution, grains::g0(spec_.g0, nu),
                                   grains::dg0_dnu(spec_.g0, nu), spec_.mass, spec_.diameter)
             : grains::transport_a(p.n, p.T, spec_.restitution, grains::g0(spec_.g0, nu),
                                   spec_.mass, spec_.diameter);
}

double Solver::stiffness(int i, int j) const {
  const Primitive p = to_prim(U_[idx(i, j)]);
  const double c = sound_speed(p);
  double rate = (std::abs(p.u) + c) / spec_.dx + (std::abs(p.v) + c) / spec_.dy;
  if (spec_.viscous) {
    grains::Transport t = transport_at(p);
    damp_in_vacuum(t, p.n, spec_.vacuum_density);
    const double D = std::max(((4.0 / 3.0) * t.shear + t.bulk) / (spec_.mass * p.n),
                              t.conductivity / (1.5 * p.n));
    rate += 2 * D * (1 / (spec_.dx * spec_.dx) + 1 / (spec_.dy * spec_.dy));
  }
  return rate;
}

void Solver::run_until(double t) {
  while (time_ < t * (1 - 1e-14)) step(t - time_);
}

std::vector<double> Solver::row_mass_flux() const {
  std::vector<double> f(spec_.ny, 0.0);
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i)
      if (!solid_[idx(i, j)]) f[j] += U_[idx(i, j)][2] * spec_.dx;
  return f;
}

std::array<double, 4> Solver::totals() const {
  std::array<double, 4> s{0, 0, 0, 0};
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i)
      for (int q = 0; q < 4; ++q) s[q] += U_[idx(i, j)][q] * spec_.dx * spec_.dy;
  return s;
}

int Solver::threads() const {
#ifdef _OPENMP
  return spec_.threads > 0 ? spec_.threads : omp_get_max_threads();
#else
  return 1;
#endif
}

void interpolate_state(const Solver& from, Solver& to) {
  const SolverSpec& a = from.spec();
  const SolverSpec& b = to.spec();
  for (int j = 0; j < b.ny; ++j)
    for (int i = 0; i < b.nx; ++i) {
      if (to.solid(i, j)) continue;
      // cell-centre coordinates of `from` around the point
      const double fx = (to.xc(i) - a.x0) / a.dx - 0.5, fy = (to.yc(j) - a.y0) / a.dy - 0.5;
      const int i0 = static_cast<int>(std::floor(fx)), j0 = static_cast<int>(std::floor(fy));
      const double tx = fx - i0, ty = fy - j0;
      Primitive q{0, 0, 0, 0, 0};
      double wsum = 0;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const int ii = std::clamp(i0 + di, 0, a.nx - 1), jj = std::clamp(j0 + dj, 0, a.ny - 1);
          if (from.solid(ii, jj)) continue;
          const double w = (di ? tx : 1 - tx) * (dj ? ty : 1 - ty);
          if (!(w > 0)) continue;
          const Primitive p = from.get(ii, jj);
          q.n += w * p.n;
          q.u += w * p.u;
          q.v += w * p.v;
          q.T += w * p.T;
          q.Tz += w * p.Tz;
          wsum += w;
        }
      if (!(wsum > 0)) continue;
      to.set(i, j, {q.n / wsum, q.u / wsum, q.v / wsum, q.T / wsum, q.Tz / wsum});
    }
}

std::array<double, 3> exact_riemann(double rl, double ul, double pl, double rr, double ur,
                                    double pr, double g, double s) {
  // Toro (2009) chapter 4: pressure function, Newton iteration for p*, then sampling.
  const double cl = std::sqrt(g * pl / rl), cr = std::sqrt(g * pr / rr);
  auto fk = [&](double p, double rk, double pk, double ck, double& df) {
    if (p > pk) {
      const double A = 2 / ((g + 1) * rk), B = (g - 1) / (g + 1) * pk, q = std::sqrt(A / (p + B));
      df = q * (1 - (p - pk) / (2 * (B + p)));
      return (p - pk) * q;
    }
    const double r = std::pow(p / pk, (g - 1) / (2 * g));
    df = 1 / (rk * ck) * std::pow(p / pk, -(g + 1) / (2 * g));
    return 2 * ck / (g - 1) * (r - 1);
  };
  double p = std::max(1e-12, 0.5 * (pl + pr));
  for (int it = 0; it < 100; ++it) {
    double dl, dr;
    const double f = fk(p, rl, pl, cl, dl) + fk(p, rr, pr, cr, dr) + (ur - ul);
    const double pn = std::max(1e-12, p - f / (dl + dr));
    if (std::abs(pn - p) < 1e-14 * p) {
      p = pn;
      break;
    }
    p = pn;
  }
  double dl, dr;
  const double us = 0.5 * (ul + ur) + 0.5 * (fk(p, rr, pr, cr, dr) - fk(p, rl, pl, cl, dl));
  const double gm = (g - 1) / (g + 1);
  if (s <= us) {  // left of the contact
    if (p > pl) {
      const double sl = ul - cl * std::sqrt((g + 1) / (2 * g) * p / pl + (g - 1) / (2 * g));
      if (s <= sl) return {rl, ul, pl};
      return {rl * (p / pl + gm) / (gm * p / pl + 1), us, p};
    }
    const double csl = cl * std::pow(p / pl, (g - 1) / (2 * g));
    if (s <= ul - cl) return {rl, ul, pl};
    if (s >= us - csl) return {rl * std::pow(p / pl, 1 / g), us, p};
    const double r = rl * std::pow(2 / (g + 1) + gm / cl * (ul - s), 2 / (g - 1));
    return {r, 2 / (g + 1) * (cl + (g - 1) / 2 * ul + s),
            pl * std::pow(2 / (g + 1) + gm / cl * (ul - s), 2 * g / (g - 1))};
  }
  if (p > pr) {
    const double sr = ur + cr * std::sqrt((g + 1) / (2 * g) * p / pr + (g - 1) / (2 * g));
    if (s >= sr) return {rr, ur, pr};
    return {rr * (p / pr + gm) / (gm * p / pr + 1), us, p};
  }
  const double csr = cr * std::pow(p / pr, (g - 1) / (2 * g));
  if (s >= ur + cr) return {rr, ur, pr};
  if (s <= us + csr) return {rr * std::pow(p / pr, 1 / g), us, p};
  const double r = rr * std::pow(2 / (g + 1) - gm / cr * (ur - s), 2 / (g - 1));
  return {r, 2 / (g + 1) * (-cr + (g - 1) / 2 * ur + s),
          pr * std::pow(2 / (g + 1) - gm / cr * (ur - s), 2 * g / (g - 1))};
}

}  // namespace granshock::continuum
