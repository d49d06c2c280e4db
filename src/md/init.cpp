// SPDX-License-Identifier: MIT
#include "md/init.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace granshock::md {

namespace {
void remove_mean_and_rescale(std::vector<Vec3>& v, double target_mean_square_per_dof) {
  const std::size_t n = v.size();
  if (n < 2) return;
  Vec3 mean;
  for (const auto& x : v) mean += x;
  mean = mean / static_cast<double>(n);
  double s2 = 0;
  for (auto& x : v) {
    x -= mean;
    s2 += norm2(x);
  }
  const double current = s2 / (3.0 * static_cast<double>(n));
  const double f = current > 0 ? std::sqrt(target_mean_square_per_dof / current) : 0.0;
  for (auto& x : v) x *= f;
}

// Random sequential addition: uniform positions, rejecting overlaps (checked on a hash grid of
// cells at least one diameter wide). At low packing its pair structure is close to the
// equilibrium fluid's, unlike a lattice, so collision rates are right from t = 0.
std::vector<ParticleState> random_positions(const MdConfig& cfg) {
  const SystemSpec& sp = cfg.spec;
  const double d = sp.diameter;
  Rng rng(RngPurpose::initial_positions, cfg.run.seed);
  Vec3 lo, len, L = sp.box_hi - sp.box_lo;
  int nc[3];
  for (int k = 0; k < 3; ++k) {
    const double margin = sp.periodic[k] ? 0.0 : 0.5 * d * (1.0 + 1e-9);
    lo[k] = sp.box_lo[k] + margin;
    len[k] = L[k] - 2 * margin;
    if (!(len[k] > 0))
      throw ConfigError(fmt::format("box: no room for a sphere along {}", "xyz"[k]));
    nc[k] = std::max(1, static_cast<int>(L[k] / d));
    nc[k] = std::min(nc[k], 512);
  }
  std::vector<std::vector<std::int32_t>> grid(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
  auto cell = [&](const Vec3& r, int* c) {
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>((r[k] - sp.box_lo[k]) / L[k] * nc[k]), 0, nc[k] - 1);
  };
  std::vector<ParticleState> ps;
  const std::int64_t N = cfg.count;
  const std::int64_t max_attempts = 2000 * N + 100000;
  std::int64_t attempts = 0;
  while (static_cast<std::int64_t>(ps.size()) < N) {
    if (++attempts > max_attempts)
      throw ConfigError(fmt::format(
          "initial.lattice = \"random\": placed only {} of {} particles without overlap (packing "
          "fraction {:.3f}); random insertion jams near 0.38, use lattice = \"fcc\" for dense "
          "states",
          ps.size(), N, cfg.packing_fraction));
    Vec3 r;
    for (int k = 0; k < 3; ++k) r[k] = lo[k] + rng.uniform() * len[k];
    int c[3];
    cell(r, c);
    bool ok = true;
    for (int dz = -1; dz <= 1 && ok; ++dz)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          int q[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          bool in = true;
          for (int k = 0; k < 3; ++k)
            if (q[k] < 0 || q[k] >= nc[k]) {
              if (sp.periodic[k])
                q[k] = (q[k] + nc[k]) % nc[k];
              else
                in = false;
            }
          if (!in) continue;
          for (std::int32_t j :
               grid[(static_cast<std::size_t>(q[2]) * nc[1] + q[1]) * nc[0] + q[0]]) {
            Vec3 dr = r - ps[j].r;
            for (int k = 0; k < 3; ++k)
              if (sp.periodic[k]) {
                if (dr[k] > 0.5 * L[k])
                  dr[k] -= L[k];
                else if (dr[k] < -0.5 * L[k])
                  dr[k] += L[k];
              }
            if (norm2(dr) < d * d * (1.0 + 1e-9)) {
              ok = false;
              break;
            }
          }
        }
    if (!ok) continue;
    grid[(static_cast<std::size_t>(c[2]) * nc[1] + c[1]) * nc[0] + c[0]].push_back(
        static_cast<std::int32_t>(ps.size()));
    ParticleState p;
    p.r = r;
    p.id = ps.size();
    ps.push_back(p);
  }
  return ps;
}

}  // namespace

std::vector<ParticleState> fcc_lattice(int k, double L) {
  std::vector<ParticleState> ps;
  const double a = L / k;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int x = 0; x < k; ++x)
    for (int y = 0; y < k; ++y)
      for (int z = 0; z < k; ++z)
        for (const auto& b : basis) {
          ParticleState p;
          p.r = {(x + b[0] + 0.25) * a, (y + b[1] + 0.25) * a, (z + b[2] + 0.25) * a};
          p.id = ps.size();
          ps.push_back(p);
        }
  return ps;
}

void maxwellian(std::vector<ParticleState>& ps, double T, double T_rot, double mass, double inertia,
                std::uint64_t seed) {
  Rng rv(RngPurpose::initial_velocities, seed);
  Rng rw(RngPurpose::initial_angular_velocities, seed);
  std::vector<Vec3> v(ps.size()), w(ps.size());
  for (auto& x : v) x = {rv.normal(), rv.normal(), rv.normal()};
  for (auto& x : w) x = {rw.normal(), rw.normal(), rw.normal()};
  remove_mean_and_rescale(v, T / mass);
  if (T_rot > 0) remove_mean_and_rescale(w, T_rot / inertia);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps[i].v = ps.size() < 2 ? std::sqrt(T / mass) * v[i] : v[i];
    ps[i].w = T_rot > 0 ? (ps.size() < 2 ? std::sqrt(T_rot / inertia) * w[i] : w[i]) : Vec3{};
  }
}

std::vector<ParticleState> initial_particles(const MdConfig& cfg) {
  const SystemSpec& sp = cfg.spec;
  std::vector<ParticleState> ps;
  if (cfg.initial.lattice == InitialParams::Lattice::listed) {
    for (std::size_t i = 0; i < cfg.initial.positions.size(); ++i) {
      ParticleState p;
      p.r = cfg.initial.positions[i];
      p.v = cfg.initial.velocities[i];
      if (!cfg.initial.angular_velocities.empty()) p.w = cfg.initial.angular_velocities[i];
      p.id = i;
      ps.push_back(p);
    }
    return ps;
  }
  if (cfg.initial.lattice == InitialParams::Lattice::random) {
    ps = random_positions(cfg);
    maxwellian(ps, cfg.initial.temperature, cfg.initial.rotational_temperature, sp.mass,
               sp.inertia_factor * sp.mass * 0.25 * sp.diameter * sp.diameter, cfg.run.seed);
    return ps;
  }
  // fcc: choose unit cells per dimension roughly proportional to the usable lengths.
  const std::int64_t N = cfg.count;
  Vec3 lo, len;
  for (int k = 0; k < 3; ++k) {
    const double margin = sp.periodic[k] ? 0.0 : 0.5 * sp.diameter * (1.0 + 1e-9);
    lo[k] = sp.box_lo[k] + margin;
    len[k] = (sp.box_hi[k] - sp.box_lo[k]) - 2.0 * margin;
    if (!(len[k] > 0))
      throw ConfigError(
          fmt::format("box: no room for a sphere along {} between the walls", "xyz"[k]));
  }
  const double vol = len.x * len.y * len.z;
  const double scale = std::cbrt(static_cast<double>(N) / (4.0 * vol));
  int n[3];
  for (int k = 0; k < 3; ++k) n[k] = std::max(1, static_cast<int>(std::lround(len[k] * scale)));
  while (4LL * n[0] * n[1] * n[2] < N) {
    int kmin = 0;  // grow the dimension with the widest spacing
    for (int k = 1; k < 3; ++k)
      if (len[k] / n[k] > len[kmin] / n[kmin]) kmin = k;
    ++n[kmin];
  }
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int iz = 0; iz < n[2] && static_cast<std::int64_t>(ps.size()) < N; ++iz)
    for (int iy = 0; iy < n[1] && static_cast<std::int64_t>(ps.size()) < N; ++iy)
      for (int ix = 0; ix < n[0] && static_cast<std::int64_t>(ps.size()) < N; ++ix)
        for (const auto& b : basis) {
          if (static_cast<std::int64_t>(ps.size()) >= N) break;
          ParticleState p;
          const int cell[3] = {ix, iy, iz};
          for (int k = 0; k < 3; ++k) {
            const double a = len[k] / n[k];
            // Periodic: quarter-cell offset keeps sites off the faces. Walled: sites span the
            // usable length exactly (a single layer sits in the middle).
            if (sp.periodic[k])
              p.r[k] = lo[k] + (cell[k] + b[k] + 0.25) * a;
            else if (n[k] == 1 && b[k] == 0.0)
              p.r[k] = lo[k] + 0.25 * len[k];
            else if (n[k] == 1)
              p.r[k] = lo[k] + 0.75 * len[k];
            else
              p.r[k] = lo[k] + (cell[k] + b[k]) * len[k] / (n[k] - 0.5);
          }
          p.id = ps.size();
          ps.push_back(p);
        }
  // Nearest fcc neighbours sit at half a face diagonal; refuse a lattice that overlaps.
  auto spacing = [&](int k) {
    return sp.periodic[k] ? len[k] / n[k] : (n[k] > 1 ? len[k] / (n[k] - 0.5) : len[k]);
  };
  double dmin = 1e300;
  for (int k = 0; k < 3; ++k)
    for (int l = k + 1; l < 3; ++l) dmin = std::min(dmin, 0.5 * std::hypot(spacing(k), spacing(l)));
  if (dmin < sp.diameter * (1.0 + 1e-9) && N > 1)
    throw ConfigError(fmt::format(
        "initial.lattice = \"fcc\": {} particles do not fit this box without overlap (nearest "
        "sites {:.4f} sigma apart, diameter {}); lower particles.count or enlarge the box",
        N, dmin, sp.diameter));
  maxwellian(ps, cfg.initial.temperature, cfg.initial.rotational_temperature, sp.mass,
             sp.inertia_factor * sp.mass * 0.25 * sp.diameter * sp.diameter, cfg.run.seed);
  return ps;
}

}  // namespace granshock::md
