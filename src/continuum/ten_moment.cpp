// SPDX-License-Identifier: MIT
/// @file The 10-moment granular continuum (see ten_moment.hpp, docs/theory.md 12).
#include "continuum/ten_moment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "grains/kinetic_theory.hpp"
#include "core/error.hpp"

namespace granshock::continuum::ten_moment {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr int kMaxCuts = 12;

double minmod(double a, double b) {
  if (a * b <= 0) return 0.0;
  return std::abs(a) < std::abs(b) ? a : b;
}

// a + w (a - b) in every primitive variable: the line through b and a continued past a
Prim beyond(const Prim& a, const Prim& b, double w) {
  auto at = [&](double Prim::*f) { return a.*f + w * (a.*f - b.*f); };
  return {at(&Prim::rho), at(&Prim::u),   at(&Prim::v),  at(&Prim::pxx),
          at(&Prim::pxy), at(&Prim::pyy), at(&Prim::pzz)};
}

// the x-direction flux of a state with collisional pressure pc
Cons flux_x(const Prim& q, double pc) {
  const double r = q.rho, u = q.u, v = q.v;
  return {r * u,
          r * u * u + q.pxx + pc,
          r * u * v + q.pxy,
          r * u * u * u + 3 * u * q.pxx + 2 * u * pc,
          r * u * u * v + 2 * u * q.pxy + v * q.pxx + v * pc,
          r * u * v * v + 2 * v * q.pxy + u * q.pyy,
          u * q.pzz};
}

// x <-> y: the y-direction is the x-direction of the swapped state
Prim swap_xy(const Prim& q) { return {q.rho, q.v, q.u, q.pyy, q.pxy, q.pxx, q.pzz}; }
Cons swap_xy(const Cons& c) { return {c[0], c[2], c[1], c[5], c[4], c[3], c[6]}; }

// The state a wall of normal (nx, ny) and restitution e reflects: u_n -> -e u_n, P_nn -> e^2
// P_nn, P_nt -> -e P_nt (the reflected half-range of an incoming Gaussian, scaled).
Prim mirror(const Prim& q, double nx, double ny, double e) {
  const double tx = -ny, ty = nx;
  const double un = q.u * nx + q.v * ny, ut = q.u * tx + q.v * ty;
  const double pnn = nx * nx * q.pxx + 2 * nx * ny * q.pxy + ny * ny * q.pyy;
  const double ptt = tx * tx * q.pxx + 2 * tx * ty * q.pxy + ty * ty * q.pyy;
  const double pnt = nx * tx * q.pxx + (nx * ty + ny * tx) * q.pxy + ny * ty * q.pyy;
  const double un2 = -e * un, pnn2 = e * e * pnn, pnt2 = -e * pnt;
  Prim m = q;
  m.u = un2 * nx + ut * tx;
  m.v = un2 * ny + ut * ty;
  m.pxx = nx * nx * pnn2 + 2 * nx * tx * pnt2 + tx * tx * ptt;
  m.pyy = ny * ny * pnn2 + 2 * ny * ty * pnt2 + ty * ty * ptt;
  m.pxy = nx * ny * pnn2 + (nx * ty + ny * tx) * pnt2 + tx * ty * ptt;
  return m;
}
}  // namespace

Cons to_cons(const Prim& p) {
  return {p.rho,
          p.rho * p.u,
          p.rho * p.v,
          p.rho * p.u * p.u + p.pxx,
          p.rho * p.u * p.v + p.pxy,
          p.rho * p.v * p.v + p.pyy,
          p.pzz};
}

Prim to_prim(const Cons& c) {
  Prim p;
  p.rho = c[0];
  p.u = c[1] / c[0];
  p.v = c[2] / c[0];
  p.pxx = c[3] - c[1] * p.u;
  p.pxy = c[4] - c[1] * p.v;
  p.pyy = c[5] - c[2] * p.v;
  p.pzz = c[6];
  return p;
}

bool realizable(const Prim& p) {
  return std::isfinite(p.rho) && std::isfinite(p.u) && std::isfinite(p.v) && std::isfinite(p.pxx) &&
         std::isfinite(p.pxy) && std::isfinite(p.pyy) && std::isfinite(p.pzz) && p.rho > 0 &&
         p.pxx > 0 && p.pyy > 0 && p.pzz > 0 && p.pxx * p.pyy - p.pxy * p.pxy > 0;
}

Solver::Solver(Spec spec) : spec_(std::move(spec)) {
  if (spec_.nx < 1 || spec_.ny < 1 || !(spec_.dx > 0) || !(spec_.dy > 0))
    throw ConfigError(fmt::format("ten-moment continuum: a grid of {} x {} cells of {} x {} sigma",
                                  spec_.nx, spec_.ny, spec_.dx, spec_.dy));
  const std::size_t n = static_cast<std::size_t>(spec_.nx + 4) * (spec_.ny + 4);
  U_.assign(n, to_cons(Prim{}));
  U1_ = R_ = U_;
  A_.assign(n, Tensor{});
  A1_ = RA_ = A_;
  solid_.assign(n, 0);
  first_order_.assign(n, 0);
  cut_cell_.assign(n, 0);
  if (spec_.solid_distance) {
    if (!spec_.solid_normal)
      throw ConfigError("ten-moment continuum: a solid needs its surface normal too");
    for (int j = -2; j < spec_.ny + 2; ++j)
      for (int i = -2; i < spec_.nx + 2; ++i)
        solid_[idx(i, j)] = spec_.solid_distance(xc(i), yc(j)) < 0 ? 1 : 0;
  }
}

void Solver::set(int i, int j, const Prim& p) {
  U_[idx(i, j)] = to_cons(p);
  A_[idx(i, j)] = {p.pxx, p.pxy, p.pyy, p.pzz};
}
Prim Solver::get(int i, int j) const {
  Prim q = to_prim(U_[idx(i, j)]);
  const Tensor& a = A_[idx(i, j)];
  q.pxx = a[0], q.pxy = a[1], q.pyy = a[2], q.pzz = a[3];
  return q;
}

double Solver::collisional_pressure(const Prim& p) const {
  if (!spec_.dense) return 0.0;
  const double n = p.rho / spec_.mass, T = p.tr() / (3 * n);
  const double s = spec_.diameter, nu = std::min(kPi / 6 * n * s * s * s, 0.6);
  return 2 * (1 + spec_.restitution) * nu * grains::g0_cs(nu) * n * T;
}

double Solver::collision_rate(const Prim& p) const {
  const double n = p.rho / spec_.mass, T = std::max(p.tr() / (3 * n), 0.0);
  const double s = spec_.diameter, nu = std::min(kPi / 6 * n * s * s * s, 0.6);
  const double chi = spec_.dense ? grains::g0_cs(nu) : 1.0;
  return spec_.rate_factor * 4 * std::sqrt(kPi) * n * s * s * chi * std::sqrt(T / spec_.mass);
}

Prim Solver::collide(const Prim& p0, double dt) const {
  Prim p = p0;
  const double n = p.rho / spec_.mass, m = spec_.mass;
  if (spec_.collisions && spec_.restitution < 1) {
    // Haff: dT/dt = -a T^{3/2}, T(t) = T0 / (1 + a sqrt(T0) t / 2)^2; every component alike
    // zeta = (1 - e^2) omega / 3 = a sqrt(T): a sqrt(T) is that rate at the current T
    const double zeta = (1 - spec_.restitution * spec_.restitution) / 3.0 * collision_rate(p);
    const double f = 1.0 / (1.0 + 0.5 * zeta * dt);
    const double s = f * f;
    p.pxx *= s, p.pxy *= s, p.pyy *= s, p.pzz *= s;
  }
  if (spec_.plate_gap > 0 && spec_.plate_restitution < 1) {
    const double ep = spec_.plate_restitution;
    const double c = (1 - ep * ep) * 2 * std::sqrt(2 / kPi) /
                     (std::sqrt(m) * (spec_.plate_gap - spec_.diameter));
    const double Tz = p.pzz / n, f = 1.0 / (1.0 + 0.5 * c * std::sqrt(Tz) * dt);
    p.pzz *= f * f;
  }
  if (spec_.collisions) {
    // the deviator decays at the BGK rate p / eta = (4/5) omega, at the cooled temperature
    const double r = 0.8 * collision_rate(p), k = std::exp(-r * dt), pm = p.tr() / 3;
    p.pxx = pm + (p.pxx - pm) * k;
    p.pyy = pm + (p.pyy - pm) * k;
    p.pzz = pm + (p.pzz - pm) * k;
    p.pxy *= k;
  }
  return p;
}

void Solver::fill_ghosts(std::vector<Prim>& P) const {
  const int nx = spec_.nx, ny = spec_.ny;
  // x sides, then y sides (the corners take the y sides' rule over the filled x ghosts)
  for (int side = 0; side < 4; ++side) {
    const bool xs = side < 2;
    const int count = xs ? ny : nx + 4;
    for (int k = 0; k < count; ++k)
      for (int g = 0; g < 2; ++g) {
        int gi, gj, pi, pj, mi, mj;  // ghost, periodic partner, mirror cell
        if (xs) {
          gj = pj = mj = k;
          gi = side == 0 ? -1 - g : nx + g;
          pi = side == 0 ? nx - 1 - g : g;
          mi = side == 0 ? g : nx - 1 - g;
        } else {
          gi = pi = mi = k - 2;
          gj = side == 2 ? -1 - g : ny + g;
          pj = side == 2 ? ny - 1 - g : g;
          mj = side == 2 ? g : ny - 1 - g;
        }
        Prim& G = P[idx(gi, gj)];
        switch (spec_.bc[side]) {
          case Bc::periodic:
            G = P[idx(pi, pj)];
            break;
          case Bc::outflow: {
            // the line through the last two cells continued (zero gradient where that line
            // leaves the realizable set)
            const int e0i = xs ? (side == 0 ? 0 : nx - 1) : mi,
                      e0j = xs ? mj : (side == 2 ? 0 : ny - 1);
            const int e1i = xs ? (side == 0 ? 1 : nx - 2) : mi,
                      e1j = xs ? mj : (side == 2 ? 1 : ny - 2);
            const bool two = xs ? nx > 1 : ny > 1;
            const Prim c0 = P[idx(e0i, e0j)], c1 = two ? P[idx(e1i, e1j)] : c0;
            const double w = g + 1.0;
            const Prim q = beyond(c0, c1, w);
            G = realizable(q) && realizable(c1) ? q : c0;
            break;
          }
          case Bc::inflow: {
            // the inflow state holds at the face: the ghosts continue the line through it and
            // the first interior cell (second order at the inlet; the fixed state where that
            // line leaves the realizable set)
            const Prim& in = spec_.inflow[side];
            const Prim c =
                P[idx(xs ? (side == 0 ? 0 : nx - 1) : mi, xs ? mj : (side == 2 ? 0 : ny - 1))];
            const double w = 2.0 * g + 1.0;  // the ghost's distance from the face over h/2
            const Prim q = beyond(in, c, w);
            G = realizable(q) && realizable(c) ? q : in;
            break;
          }
          case Bc::wall: {
            G = mirror(P[idx(mi, mj)], xs ? 1.0 : 0.0, xs ? 0.0 : 1.0, 1.0);
            break;
          }
        }
      }
  }
}

Cons Solver::face_flux(const std::vector<Prim>& P, std::size_t aa, std::size_t a, std::size_t b,
                       std::size_t bb, int dir, Prim* face_l, Prim* face_r) const {
  Prim L = P[a], R = P[b];
  if (solid_[a] || solid_[b]) {
    // the fluid state against its mirror about the surface's true normal
    const std::size_t f = solid_[a] ? b : a;
    const int fi = static_cast<int>(f % (spec_.nx + 4)) - 2,
              fj = static_cast<int>(f / (spec_.nx + 4)) - 2;
    const double hx = dir == 0 ? (solid_[a] ? -0.5 : 0.5) * spec_.dx : 0.0,
                 hy = dir == 1 ? (solid_[a] ? -0.5 : 0.5) * spec_.dy : 0.0;
    const auto nrm = spec_.solid_normal(xc(fi) + hx, yc(fj) + hy);
    const Prim m = mirror(P[f], nrm.first, nrm.second, spec_.wall_restitution);
    (solid_[a] ? L : R) = m;
  } else if (spec_.second_order && !solid_[aa] && !solid_[bb] && !first_order_[a] &&
             !first_order_[b]) {
    auto recon = [](const Prim& l, const Prim& c, const Prim& r, double sign) {
      Prim o;
      auto lim = [&](double Prim::*f) {
        o.*f = c.*f + sign * 0.5 * minmod(c.*f - l.*f, r.*f - c.*f);
      };
      lim(&Prim::rho), lim(&Prim::u), lim(&Prim::v), lim(&Prim::pxx), lim(&Prim::pxy),
          lim(&Prim::pyy), lim(&Prim::pzz);
      return o;
    };
    const Prim l2 = recon(P[aa], P[a], P[b], 1.0), r2 = recon(P[a], P[b], P[bb], -1.0);
    if (realizable(l2) && realizable(r2)) L = l2, R = r2;
  }
  if (face_l) *face_l = L, *face_r = R;
  if (dir == 1) L = swap_xy(L), R = swap_xy(R);
  const double pcl = collisional_pressure(L), pcr = collisional_pressure(R);
  const double cl = std::sqrt(3 * (L.pxx + 2 * pcl) / L.rho),
               cr = std::sqrt(3 * (R.pxx + 2 * pcr) / R.rho);
  const double sl = std::min({L.u - cl, R.u - cr, 0.0}), sr = std::max({L.u + cl, R.u + cr, 0.0});
  const Cons fl = flux_x(L, pcl), fr = flux_x(R, pcr), ul = to_cons(L), ur = to_cons(R);
  Cons F;
  for (int k = 0; k < kVars; ++k)
    F[k] = sr > sl ? (sr * fl[k] - sl * fr[k] + sl * sr * (ur[k] - ul[k])) / (sr - sl) : fl[k];
  if (spec_.heat_flux && !solid_[a] && !solid_[b]) {
    // the regularised heat flux: -kappa_t d(P_ij / n)/dx_k, kappa_t = (5/2) eta / m (dilute)
    const double h = dir == 0 ? spec_.dx : spec_.dy;
    const Prim A = dir == 1 ? swap_xy(P[a]) : P[a], B = dir == 1 ? swap_xy(P[b]) : P[b];
    const double m = spec_.mass, s = spec_.diameter;
    const double T = 0.5 * (A.tr() / A.rho + B.tr() / B.rho) * m / 3;
    const double eta = 5.0 / (16 * s * s) * std::sqrt(m * std::max(T, 0.0) / kPi);
    const double rf = 0.5 * (A.rho + B.rho), rv = spec_.transport_vacuum_density;
    const double damp = rv > 0 && rf < rv ? (rf / rv) * (rf / rv) : 1.0;
    const double kt = 2.5 * eta / m * damp;
    F[3] -= kt * m * (B.pxx / B.rho - A.pxx / A.rho) / h;
    F[4] -= kt * m * (B.pxy / B.rho - A.pxy / A.rho) / h;
    F[5] -= kt * m * (B.pyy / B.rho - A.pyy / A.rho) / h;
    F[6] -= kt * m * (B.pzz / B.rho - A.pzz / A.rho) / h;
  }
  return dir == 1 ? swap_xy(F) : F;
}

namespace {
Solver::Tensor tensor_of(const Prim& q) { return {q.pxx, q.pxy, q.pyy, q.pzz}; }
// density and velocity of the conservative state, the tensor carried beside it
Prim state_of(const Cons& c, const Solver::Tensor& a) {
  Prim q = to_prim(c);
  q.pxx = a[0], q.pxy = a[1], q.pyy = a[2], q.pzz = a[3];
  return q;
}
}  // namespace

std::vector<Prim> Solver::prims(const std::vector<Cons>& U, const std::vector<Tensor>& A) const {
  std::vector<Prim> P(U.size());
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (!solid_[k]) P[k] = state_of(U[k], A[k]);
    }
  fill_ghosts(P);
  for (std::size_t k = 0; k < P.size(); ++k)
    if (solid_[k]) P[k] = Prim{};
  return P;
}

double Solver::divergence(const std::vector<Prim>& P, int i, int j) const {
  const std::size_t k = idx(i, j);
  auto vel = [&](int ii, int jj, bool x) {
    const std::size_t m = idx(ii, jj);
    return solid_[m] ? (x ? P[k].u : P[k].v) : (x ? P[m].u : P[m].v);
  };
  return (vel(i + 1, j, true) - vel(i - 1, j, true)) / (2 * spec_.dx) +
         (vel(i, j + 1, false) - vel(i, j - 1, false)) / (2 * spec_.dy);
}

void Solver::rhs(const std::vector<Cons>& U, const std::vector<Tensor>& A, std::vector<Cons>& R,
                 std::vector<Tensor>& RA) const {
  const int nx = spec_.nx, ny = spec_.ny;
  const std::vector<Prim> P = prims(U, A);
  for (auto& r : R) r.fill(0.0);
  for (auto& r : RA) r.fill(0.0);
  // the face velocities (the mean of the two face states), whose differences are the velocity
  // gradients of the tensor's own equation: consistent with the fluxes, and exact at an inflow
  std::vector<std::pair<double, double>> xface(static_cast<std::size_t>(nx + 1) * ny),
      yface(static_cast<std::size_t>(nx) * (ny + 1));
  // the carried tensor's flux through a face: upwind at the mean normal velocity of the face
  // states (u_n P_ij; the mirror face of a wall carries nothing through)
  auto tensor_flux = [](const Prim& L, const Prim& Rr, double un) {
    const Prim& q = un > 0 ? L : Rr;
    return Tensor{un * q.pxx, un * q.pxy, un * q.pyy, un * q.pzz};
  };
  for (int j = 0; j < ny; ++j)
    for (int i = -1; i < nx; ++i) {
      const std::size_t a = idx(i, j), b = idx(i + 1, j);
      if (solid_[a] && solid_[b]) continue;
      Prim fl, fr;
      const Cons F = face_flux(P, idx(i - 1, j), a, b, idx(i + 2, j), 0, &fl, &fr);
      for (int k = 0; k < kVars; ++k) R[a][k] -= F[k] / spec_.dx, R[b][k] += F[k] / spec_.dx;
      xface[static_cast<std::size_t>(j) * (nx + 1) + (i + 1)] = {0.5 * (fl.u + fr.u),
                                                                 0.5 * (fl.v + fr.v)};
      if (solid_[a] || solid_[b]) continue;
      const Tensor G = tensor_flux(fl, fr, 0.5 * (fl.u + fr.u));
      for (int k = 0; k < 4; ++k) RA[a][k] -= G[k] / spec_.dx, RA[b][k] += G[k] / spec_.dx;
    }
  for (int j = -1; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t a = idx(i, j), b = idx(i, j + 1);
      if (solid_[a] && solid_[b]) continue;
      Prim fl, fr;
      const Cons F = face_flux(P, idx(i, j - 1), a, b, idx(i, j + 2), 1, &fl, &fr);
      for (int k = 0; k < kVars; ++k) R[a][k] -= F[k] / spec_.dy, R[b][k] += F[k] / spec_.dy;
      yface[static_cast<std::size_t>(j + 1) * nx + i] = {0.5 * (fl.u + fr.u), 0.5 * (fl.v + fr.v)};
      if (solid_[a] || solid_[b]) continue;
      const Tensor G = tensor_flux(fl, fr, 0.5 * (fl.v + fr.v));
      for (int k = 0; k < 4; ++k) RA[a][k] -= G[k] / spec_.dy, RA[b][k] += G[k] / spec_.dy;
    }
  const double gx = spec_.gx, gy = spec_.gy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) {
        R[k].fill(0.0);
        RA[k].fill(0.0);
        continue;
      }
      const Prim& q = P[k];
      R[k][1] += q.rho * gx;
      R[k][2] += q.rho * gy;
      R[k][3] += 2 * q.rho * gx * q.u;
      R[k][4] += q.rho * (gx * q.v + gy * q.u);
      R[k][5] += 2 * q.rho * gy * q.v;
      // the tensor's own equation: -(P_ik d_k u_j + P_jk d_k u_i) - p_c (d_i u_j + d_j u_i)
      const auto& w = xface[static_cast<std::size_t>(j) * (nx + 1) + i];
      const auto& e = xface[static_cast<std::size_t>(j) * (nx + 1) + i + 1];
      const auto& so = yface[static_cast<std::size_t>(j) * nx + i];
      const auto& no = yface[static_cast<std::size_t>(j + 1) * nx + i];
      const double ux = (e.first - w.first) / spec_.dx, vx = (e.second - w.second) / spec_.dx,
                   uy = (no.first - so.first) / spec_.dy, vy = (no.second - so.second) / spec_.dy;
      const double pc = collisional_pressure(q);
      RA[k][0] += -2 * (q.pxx * ux + q.pxy * uy) - 2 * pc * ux;
      RA[k][1] += -(q.pxx * vx + q.pxy * vy + q.pxy * ux + q.pyy * uy) - pc * (vx + uy);
      RA[k][2] += -2 * (q.pxy * vx + q.pyy * vy) - 2 * pc * vy;
    }
}

void Solver::select_tensor(std::vector<Cons>& U, std::vector<Tensor>& A) const {
  // the velocities (for div u) with the conservative tensors
  std::vector<Tensor> Ac(U.size());
  for (std::size_t k = 0; k < U.size(); ++k) Ac[k] = tensor_of(to_prim(U[k]));
  const std::vector<Prim> P = prims(U, Ac);
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) continue;
      const Prim& q = P[k];
      const double kin = q.rho * (q.u * q.u + q.v * q.v), th = q.tr();
      const Prim c = state_of(U[k], A[k]);
      const bool carried =
          th < spec_.dual_threshold * (kin + th) && divergence(P, i, j) >= 0 && realizable(c);
      if (carried && spec_.dual_threshold > 0)
        U[k] = to_cons(c);  // E consistent with the carried tensor, which stays the state's
      else
        A[k] = tensor_of(q);  // the conservative tensor decides
    }
}

double Solver::max_rate(const std::vector<Cons>& U, const std::vector<Tensor>& A) const {
  double rate = 0;
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) continue;
      const Prim q = state_of(U[k], A[k]);
      const double pc = collisional_pressure(q);
      const double cx = std::sqrt(3 * (q.pxx + 2 * pc) / q.rho),
                   cy = std::sqrt(3 * (q.pyy + 2 * pc) / q.rho);
      double r = (std::abs(q.u) + cx) / spec_.dx + (std::abs(q.v) + cy) / spec_.dy;
      if (spec_.heat_flux) {
        const double T = q.tr() / (3 * q.rho / spec_.mass), s = spec_.diameter;
        const double rv = spec_.transport_vacuum_density;
        const double damp = rv > 0 && q.rho < rv ? (q.rho / rv) * (q.rho / rv) : 1.0;
        const double D = 2.5 * 5.0 / (16 * s * s) * std::sqrt(spec_.mass * T / kPi) / q.rho * damp;
        r += 2 * D * (1 / (spec_.dx * spec_.dx) + 1 / (spec_.dy * spec_.dy));
      }
      rate = std::max(rate, r);
    }
  return rate;
}

std::uint64_t Solver::isotropise_vacuum(std::vector<Cons>& U, std::vector<Tensor>& A) const {
  if (!(spec_.vacuum_density > 0)) return 0;
  std::uint64_t n = 0;
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k] || !(U[k][0] < spec_.vacuum_density)) continue;
      Prim q = state_of(U[k], A[k]);
      const double p = q.tr() / 3;
      q.pxx = q.pyy = q.pzz = p, q.pxy = 0;
      U[k] = to_cons(q);
      A[k] = tensor_of(q);
      ++n;
    }
  return n;
}

long Solver::first_unrealizable(const std::vector<Cons>& U, const std::vector<Tensor>& A) const {
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (!solid_[k] && !realizable(state_of(U[k], A[k]))) return static_cast<long>(k);
    }
  return -1;
}

double Solver::step(double dt_max) {
  const double rate = max_rate(U_, A_);
  double dt = rate > 0 ? std::min(dt_max, spec_.cfl / rate) : dt_max;
  const std::vector<Tensor>& A0 = A_;
  for (int cut = 0;; ++cut) {
    // SSP-RK2 on the fluxes and gravity (the conservative state and the carried tensor side by
    // side, one chosen per cell after each stage), then the collisions exactly
    rhs(U_, A0, R_, RA_);
    for (std::size_t k = 0; k < U_.size(); ++k) {
      for (int v = 0; v < kVars; ++v) U1_[k][v] = U_[k][v] + dt * R_[k][v];
      for (int v = 0; v < 4; ++v) A1_[k][v] = A0[k][v] + dt * RA_[k][v];
    }
    select_tensor(U1_, A1_);
    std::uint64_t vac = isotropise_vacuum(U1_, A1_);
    long bad = first_unrealizable(U1_, A1_);
    if (bad < 0) {
      const std::vector<Tensor> A1s = A1_;
      rhs(U1_, A1s, R_, RA_);
      for (std::size_t k = 0; k < U_.size(); ++k) {
        for (int v = 0; v < kVars; ++v)
          U1_[k][v] = 0.5 * U_[k][v] + 0.5 * (U1_[k][v] + dt * R_[k][v]);
        for (int v = 0; v < 4; ++v) A1_[k][v] = 0.5 * A0[k][v] + 0.5 * (A1s[k][v] + dt * RA_[k][v]);
      }
      select_tensor(U1_, A1_);
      vac += isotropise_vacuum(U1_, A1_);
      bad = first_unrealizable(U1_, A1_);
    }
    if (bad < 0) {
      vacuum_fixes_ += vac;
      break;
    }
    ++cuts_;
    ++cut_cell_[static_cast<std::size_t>(bad)];
    // first the faces around the cell first order (realizable under the CFL condition), and
    // only when they already were, half the step
    const std::size_t kb = static_cast<std::size_t>(bad), row = spec_.nx + 4;
    const bool was_first = first_order_[kb] != 0;
    for (std::size_t m :
         {kb, kb - 1, kb + 1, kb - row, kb + row, kb - 2, kb + 2, kb - 2 * row, kb + 2 * row})
      first_order_[m] = 1;
    if (cut + 1 >= kMaxCuts) {
      const int bi = static_cast<int>(bad % (spec_.nx + 4)) - 2,
                bj = static_cast<int>(bad / (spec_.nx + 4)) - 2;
      const Prim was =
                     state_of(U_[static_cast<std::size_t>(bad)], A_[static_cast<std::size_t>(bad)]),
                 now = state_of(U1_[static_cast<std::size_t>(bad)],
                                A1_[static_cast<std::size_t>(bad)]);
      throw SimulationError(fmt::format(
          "ten-moment continuum: the pressure tensor of cell ({}, {}) at x = {:.4g}, y = {:.4g} "
          "sigma stays unrealizable after {} cuts of the time step (t = {:.6g} tau; rho {:.3g} "
          "-> {:.3g}, P_xx {:.3g} -> {:.3g}, P_yy {:.3g} -> {:.3g}, P_xy {:.3g} -> {:.3g}, P_zz "
          "{:.3g} -> {:.3g})",
          bi, bj, xc(bi), yc(bj), kMaxCuts, time_, was.rho, now.rho, was.pxx, now.pxx, was.pyy,
          now.pyy, was.pxy, now.pxy, was.pzz, now.pzz));
    }
    if (was_first) dt *= 0.5;
  }
  std::fill(first_order_.begin(), first_order_.end(), std::uint8_t{0});
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) continue;
      const Prim q = collide(state_of(U1_[k], A1_[k]), dt);
      U_[k] = to_cons(q);
      A_[k] = tensor_of(q);
    }
  time_ += dt;
  return dt;
}

void Solver::run_until(double t) {
  while (time_ < t) step(t - time_);
}

std::array<double, 4> Solver::totals() const {
  std::array<double, 4> s{0, 0, 0, 0};
  const double a = spec_.dx * spec_.dy;
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i) {
      const std::size_t k = idx(i, j);
      if (solid_[k]) continue;
      const Cons& c = U_[k];
      s[0] += c[0] * a, s[1] += c[1] * a, s[2] += c[2] * a;
      s[3] += 0.5 * (c[3] + c[5] + c[6]) * a;
    }
  return s;
}

std::vector<double> Solver::row_mass_flux() const {
  std::vector<double> f(spec_.ny, 0.0);
  for (int j = 0; j < spec_.ny; ++j)
    for (int i = 0; i < spec_.nx; ++i)
      if (!solid_[idx(i, j)]) f[j] += U_[idx(i, j)][2] * spec_.dx;
  return f;
}

}  // namespace granshock::continuum::ten_moment
