// SPDX-License-Identifier: MIT
/// @file DSMC of the inelastic Enskog-Boltzmann equation (see dsmc.hpp for the method).
#include "dsmc/dsmc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <variant>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.hpp"
#include "core/resources.hpp"
#include "core/rng.hpp"
#include "grains/contact_law.hpp"
#include "md/geometry.hpp"
#include "grains/kinetic_theory.hpp"

namespace granshock::dsmc {

namespace {
constexpr int kMaxContactsPerStep =
    1000;  // wall contacts of one particle in one step before it is a stall
constexpr std::uint64_t kNobody = ~0ULL;  // no last collision partner
}  // namespace

Dsmc::Dsmc(DsmcSpec spec, const std::vector<md::ParticleState>& particles, double time)
    : spec_(std::move(spec)), time_(time) {
  const md::SystemSpec& s = spec_.system;
  radius_ = 0.5 * s.diameter;
  inertia_ = s.inertia_factor * s.mass * radius_ * radius_;
  for (int d = 0; d < 3; ++d)
    if (spec_.cells[static_cast<std::size_t>(d)] < 1)
      throw ConfigError(fmt::format("dsmc: {} collision cells along axis {}; at least 1",
                                    spec_.cells[static_cast<std::size_t>(d)], d));
  if (!(spec_.dt > 0) || !std::isfinite(spec_.dt))
    throw ConfigError(fmt::format("dsmc: time step {} tau; > 0 expected", spec_.dt));
  if (!(spec_.weight > 0) || !std::isfinite(spec_.weight))
    throw ConfigError(fmt::format("dsmc: weight {}; > 0 expected", spec_.weight));
  if (spec_.position_shift && !(s.pair_law.e >= 0.5))
    throw ConfigError(fmt::format(
        "dsmc: the position shift needs a restitution of at least 0.5 (its displacement "
        "sigma (1 + e) / (2 e) grows without bound as e -> 0); found {}",
        s.pair_law.e));
  const Vec3 L = s.box_hi - s.box_lo;
  // the per-cell arrays (fluid fraction, g_max, remainder, the counting sort's start and fill:
  // 32 B; 48 with the chunks' share) before any is allocated; cells[] are ints, their product
  // may not fit one
  const double cells = static_cast<double>(spec_.cells[0]) * spec_.cells[1] * spec_.cells[2];
  require_memory(48.0 * cells,
                 fmt::format("dsmc: {} x {} x {} collision cells (dsmc.cell and the cell's size: "
                             "cell.width, cell.inlet_height, cell.outlet_depth, wedge.height)",
                             spec_.cells[0], spec_.cells[1], spec_.cells[2]));
  const std::size_t nc = static_cast<std::size_t>(spec_.cells[0]) * spec_.cells[1] * spec_.cells[2];
  cell_volume_ = L.x * L.y * L.z / static_cast<double>(nc);
  for (int d = 0; d < 3; ++d) cell_scale_[d] = spec_.cells[static_cast<std::size_t>(d)] / L[d];
  // between plates (z not periodic: walls at the z faces) the centres live in [lo + R, hi - R]:
  // partners are that much denser, and a contact direction that would put the partner's centre
  // in a plate is impossible (the thin cell's restricted collision geometry)
  if (!s.periodic[2]) {
    slab_ = true;
    z_lo_ = s.box_lo.z + radius_;
    z_hi_ = s.box_hi.z - radius_;
    if (!(z_hi_ > z_lo_))
      throw ConfigError(fmt::format(
          "dsmc: the gap {} sigma leaves no room for a sphere of diameter {}", L.z, s.diameter));
  }
  // the part of each cell outside the wedge (sampled on a 6 x 6 grid of the cell's x-y square;
  // the prism spans the gap), at least 5 % so that a sliver cell does not get a huge density
  fluid_.assign(nc, 1.0);
  for (const auto& o : s.obstacles) {
    if (!std::holds_alternative<md::Prism2D>(o)) continue;
    const auto& p = std::get<md::Prism2D>(o);
    for (int iy = 0; iy < spec_.cells[1]; ++iy)
      for (int ix = 0; ix < spec_.cells[0]; ++ix) {
        int inside = 0;
        for (int a = 0; a < 6; ++a)
          for (int b = 0; b < 6; ++b) {
            const double x = s.box_lo.x + (ix + (a + 0.5) / 6.0) * L.x / spec_.cells[0];
            const double y = s.box_lo.y + (iy + (b + 0.5) / 6.0) * L.y / spec_.cells[1];
            inside += p.signed_distance(x, y) < 0;
          }
        for (int iz = 0; iz < spec_.cells[2]; ++iz) {
          double& f =
              fluid_[(static_cast<std::size_t>(iz) * spec_.cells[1] + iy) * spec_.cells[0] + ix];
          f = std::max(0.05, f - inside / 36.0);
        }
      }
  }
  for (const auto& o : s.obstacles)
    bounds_.push_back(std::holds_alternative<md::Prism2D>(o) ? std::get<md::Prism2D>(o).bounds()
                                                             : std::pair<md::Vec2, md::Vec2>{});
  g_max_.assign(nc, 0.0);
  remainder_.assign(nc, 0.0);
  for (const auto& p : particles)
    if (!insert(p))
      throw ConfigError(fmt::format(
          "dsmc: initial particle {} at ({}, {}, {}) is outside the box or inside an obstacle",
          p.id, p.r.x, p.r.y, p.r.z));
}

bool Dsmc::insert(const md::ParticleState& p) {
  const md::SystemSpec& s = spec_.system;
  for (int d = 0; d < 3; ++d)
    if (!(p.r[d] >= s.box_lo[d] && p.r[d] < s.box_hi[d])) return false;
  if (!clear_of_obstacles(p.r)) return false;
  ++stats_.inserted;
  stats_.inserted_energy +=
      spec_.weight *
      (0.5 * s.mass * norm2(p.v) + 0.5 * inertia_ * norm2(p.w) - s.mass * dot(s.gravity, p.r));
  r_.push_back(p.r);
  last_.push_back(kNobody);
  v_.push_back(p.v);
  w_.push_back(p.w);
  id_.push_back(p.id);
  gone_.push_back(0);
  return true;
}

bool Dsmc::inject(const md::ParticleState& p, double flight) {
  if (!insert(p)) return false;
  const std::size_t i = r_.size() - 1;
  Tally t;
  fly(i, flight, t);
  t.add_to(stats_, wall_impulse_, shifts_skipped_);
  if (gone_[i]) {  // left again at once (an upward inflow particle through the top)
    const md::SystemSpec& s = spec_.system;
    stats_.removed_energy +=
        spec_.weight * (0.5 * s.mass * norm2(v_[i]) + 0.5 * inertia_ * norm2(w_[i]) -
                        s.mass * dot(s.gravity, r_[i]));
    ++stats_.removed;
    r_.pop_back(), v_.pop_back(), w_.pop_back(), id_.pop_back(), gone_.pop_back(), last_.pop_back();
  }
  return true;
}

DsmcState Dsmc::state() const {
  DsmcState s;
  s.time = time_;
  for (std::size_t i = 0; i < r_.size(); ++i) s.particles.push_back({r_[i], v_[i], w_[i], id_[i]});
  s.last = last_;
  s.g_max = g_max_;
  s.remainder = remainder_;
  s.stats = stats_;
  s.wall_impulse = wall_impulse_;
  s.shifts_skipped = shifts_skipped_;
  s.steps_on_threads = steps_on_threads_;
  return s;
}

void Dsmc::restore(const DsmcState& s) {
  if (s.g_max.size() != g_max_.size() || s.remainder.size() != remainder_.size() ||
      s.last.size() != s.particles.size())
    throw IoError(fmt::format(
        "dsmc: a checkpoint with {} cells and {} particles ({} partner records) does not fit "
        "this run's {} cells",
        s.g_max.size(), s.particles.size(), s.last.size(), g_max_.size()));
  r_.clear(), v_.clear(), w_.clear(), id_.clear(), gone_.clear();
  for (const auto& p : s.particles)
    r_.push_back(p.r), v_.push_back(p.v), w_.push_back(p.w), id_.push_back(p.id);
  gone_.assign(r_.size(), 0);
  last_ = s.last;
  g_max_ = s.g_max;
  remainder_ = s.remainder;
  stats_ = s.stats;
  wall_impulse_ = s.wall_impulse;
  shifts_skipped_ = s.shifts_skipped;
  steps_on_threads_ = s.steps_on_threads;
  time_ = s.time;
}

double Dsmc::mechanical_energy() const {
  const md::SystemSpec& s = spec_.system;
  double e = 0;
  for (std::size_t i = 0; i < r_.size(); ++i)
    e += 0.5 * s.mass * norm2(v_[i]) + 0.5 * inertia_ * norm2(w_[i]) -
         s.mass * dot(s.gravity, r_[i]);
  return spec_.weight * e;
}

void Dsmc::fly(std::size_t i, double dt, Tally& tally) {
  const md::SystemSpec& s = spec_.system;
  Vec3& r = r_[i];
  Vec3& v = v_[i];
  double left = dt, t_now = time_;
  int last = -1;  // the obstacle just hit: a contact at zero time is a graze, not a new collision
  for (int contacts = 0;; ++contacts) {
    if (contacts > kMaxContactsPerStep)
      throw SimulationError(fmt::format(
          "dsmc: particle {} had {} wall contacts in one step at t = {:.6g} tau (at rest "
          "on a wall? a smaller dsmc.dt or a wall restitution < 1 at low speed helps)",
          id_[i], contacts, time_));
    double t_hit = left;
    int hit = -1;
    // the reach of this flight (a prism farther than that from its bounding box cannot be hit)
    const double reach =
        std::sqrt(norm2(v)) * left + 0.5 * std::sqrt(norm2(s.gravity)) * left * left + radius_;
    for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
      if (std::holds_alternative<md::Prism2D>(s.obstacles[k])) {
        const auto& [lo, hi] = bounds_[k];
        if (r.x < lo.x - reach || r.x > hi.x + reach || r.y < lo.y - reach || r.y > hi.y + reach)
          continue;
      }
      // only a contact within this step matters: a prism's edges out of reach by then are not
      // solved for (any contact before `left` is found exactly as without the horizon)
      const double t = std::visit(
          [&](const auto& o) {
            if constexpr (std::is_same_v<std::decay_t<decltype(o)>, md::Prism2D>)
              return o.time_to_contact(r, v, s.gravity, radius_, t_now, left * (1.0 + 1e-9));
            else
              return o.time_to_contact(r, v, s.gravity, radius_, t_now);
          },
          s.obstacles[k]);
      if (t < t_hit && !(t <= 0 && static_cast<int>(k) == last))
        t_hit = t, hit = static_cast<int>(k);
    }
    r += v * t_hit + 0.5 * t_hit * t_hit * s.gravity;
    v += t_hit * s.gravity;
    left -= t_hit;
    t_now += t_hit;
    if (hit < 0) break;
    const md::Obstacle& o = s.obstacles[static_cast<std::size_t>(hit)];
    const Vec3 n = std::visit([&](const auto& w) { return w.contact_normal(r); }, o);
    const Vec3 vw = std::visit([](const auto& w) { return w.velocity; }, o);
    last = hit;
    const double gn = dot(v - vw, n);
    if (!(gn < 0)) continue;  // grazing: not approaching along the normal
    const grains::ContactLaw& law = md::law_of(o);
    const double ke = 0.5 * s.mass * norm2(v - vw) + 0.5 * inertia_ * norm2(w_[i]);
    const Vec3 v_before = v;
    grains::collide_wall(law, law.restitution(-gn), n, vw, v, w_[i], s.mass, radius_, inertia_);
    tally.impulse += spec_.weight * s.mass * dot(v - v_before, n);
    tally.dissipated +=
        spec_.weight * (ke - 0.5 * s.mass * norm2(v - vw) - 0.5 * inertia_ * norm2(w_[i]));
    ++tally.walls;
  }
  for (int d = 0; d < 3; ++d) {
    const double lo = s.box_lo[d], hi = s.box_hi[d], L = hi - lo;
    if (s.periodic[static_cast<std::size_t>(d)]) {
      r[d] -= L * std::floor((r[d] - lo) / L);
      if (r[d] >= hi) r[d] = lo;  // round-off of the wrap
    } else if (r[d] < lo || r[d] >= hi) {
      if (!s.remove_on_exit[static_cast<std::size_t>(d)])
        throw SimulationError(
            fmt::format("dsmc: particle {} left the box along axis {} at t = {:.6g} tau (a closed "
                        "face needs a wall)",
                        id_[i], d, time_ + dt));
      gone_[i] = 1;
      return;
    }
  }
}

bool Dsmc::shifted(const Vec3& r, const Vec3& d, Vec3& out) const {
  const md::SystemSpec& s = spec_.system;
  out = r + d;
  for (int k = 0; k < 3; ++k) {
    const double lo = s.box_lo[k], hi = s.box_hi[k], L = hi - lo;
    if (k == 2 &&
        slab_) {  // reflected into the slab of centres (|d| is about sigma: a few reflections)
      for (int bounce = 0; bounce < 8 && (out.z < z_lo_ || out.z > z_hi_); ++bounce)
        out.z = out.z < z_lo_ ? 2 * z_lo_ - out.z : 2 * z_hi_ - out.z;
      if (out.z < z_lo_ || out.z > z_hi_) return false;
    } else if (s.periodic[static_cast<std::size_t>(k)]) {
      out[k] -= L * std::floor((out[k] - lo) / L);
      if (out[k] >= hi) out[k] = lo;
    } else if (out[k] < lo || out[k] >= hi) {
      return false;
    }
  }
  return clear_of_obstacles(out);
}

bool Dsmc::clear_of_obstacles(const Vec3& r) const {
  for (const auto& o : spec_.system.obstacles) {
    const double gap = std::visit(
        [&](const auto& w) {
          if constexpr (std::is_same_v<std::decay_t<decltype(w)>, md::Prism2D>)
            return w.signed_distance(r.x, r.y) - radius_;
          else
            return w.gap(r, radius_, time_);
        },
        o);
    if (gap < 0) return false;
  }
  return true;
}

std::size_t Dsmc::cell_of(const Vec3& r) const {
  const Vec3& lo = spec_.system.box_lo;
  std::size_t c = 0;
  for (int d = 2; d >= 0; --d) {
    const int n = spec_.cells[static_cast<std::size_t>(d)];
    if (n == 1) continue;  // one cell across (the gap): index 0
    // truncation is the floor for what is inside; anything below the box is clamped to 0 anyway
    const int k = std::clamp(static_cast<int>((r[d] - lo[d]) * cell_scale_[d]), 0, n - 1);
    c = c * static_cast<std::size_t>(n) + static_cast<std::size_t>(k);
  }
  return c;
}

void Dsmc::Tally::add_to(DsmcStats& st, double& impulse_sum, std::uint64_t& skipped_sum) const {
  st.dissipated += dissipated;
  st.virial += virial;
  st.wall_collisions += walls;
  st.candidates += candidates;
  st.pair_collisions += pairs;
  impulse_sum += impulse;
  skipped_sum += shifts_skipped;
}

void Dsmc::merge_chunks(std::size_t used) {
  for (std::size_t k = 0; k < used; ++k)  // the first error of the lowest chunk: as one thread
    if (!chunks_[k].error.empty()) throw SimulationError(chunks_[k].error);
  for (std::size_t k = 0; k < used; ++k) {
    Chunk& ch = chunks_[k];
    ch.tally.add_to(stats_, wall_impulse_, shifts_skipped_);
    if (observer_)
      for (const PairSeen& p : ch.seen) observer_(p.ri, p.rj, p.virial);
  }
}

namespace {
// Fixed chunk sizes (not the thread count) set the order of the sums.
constexpr std::size_t kParticlesPerChunk = 2048, kCellsPerChunk = 128;
// Below this many particles a step (about 0.1 ms at the paper's 750) is shorter than waking the
// other threads: the loops run on the calling thread (the same result either way; the paper case
// ran 1.4x slower on two threads without it, bench/RESULTS.md)
constexpr std::size_t kParallelFrom = 8192;
}  // namespace

int Dsmc::threads() const {
#ifdef _OPENMP
  return spec_.threads > 0 ? spec_.threads : omp_get_max_threads();
#else
  return 1;
#endif
}

// Run body(k) for every chunk k < nch, over the OpenMP threads when `threaded`; a plain loop
// otherwise (an `if (false)` parallel region still costs a team's set-up per call). Returns the
// threads that ran.
template <class Body>
static int for_chunks(std::size_t nch, bool threaded, int threads, const Body& body) {
  if (!threaded || threads < 2) {
    for (std::size_t k = 0; k < nch; ++k) body(k);
    return 1;
  }
  int team = 1;
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (std::size_t k = 0; k < nch; ++k) {
#ifdef _OPENMP
    if (k == 0) team = omp_get_num_threads();
#endif
    body(k);
  }
  return team;
}

void Dsmc::fly_all() {
  const std::size_t n = r_.size(), nch = (n + kParticlesPerChunk - 1) / kParticlesPerChunk;
  if (chunks_.size() < nch) chunks_.resize(nch);
  const int team = for_chunks(nch, n >= kParallelFrom, threads(), [&](std::size_t k) {
    Chunk& ch = chunks_[k];
    ch.seen.clear(), ch.error.clear();
    Tally t;  // on this thread's stack: neighbouring chunks' tallies share cache lines
    try {
      for (std::size_t i = k * kParticlesPerChunk; i < std::min(n, (k + 1) * kParticlesPerChunk);
           ++i)
        fly(i, spec_.dt, t);
    } catch (const std::exception& e) {  // no exception may leave the parallel region
      ch.error = e.what();
    }
    ch.tally = t;
  });
  if (team > 1) ++steps_on_threads_;
  merge_chunks(nch);
}

double Dsmc::sort_by_cell() {
  const std::size_t nc = fluid_.size(), n = r_.size();
  start_.assign(nc + 1, 0);
  cell_.resize(n);  // workspaces kept between steps: no allocation per step
  for (std::size_t i = 0; i < n; ++i)
    ++start_[(cell_[i] = static_cast<std::uint32_t>(cell_of(r_[i]))) + 1];
  double occupied = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (start_[c + 1] > 0) occupied += 1;
    start_[c + 1] += start_[c];
  }
  order_.resize(n);
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill_[cell_[i]]++] = static_cast<std::uint32_t>(i);
  return occupied > 0 ? static_cast<double>(n) / occupied : 0.0;
}

void Dsmc::collide_cells() {
  stats_.mean_per_cell = sort_by_cell();
  const std::size_t nc = fluid_.size(), nch = (nc + kCellsPerChunk - 1) / kCellsPerChunk;
  if (chunks_.size() < nch) chunks_.resize(nch);
  // one stream per (step, chunk of cells): step * chunks + chunk is unique over the run
  const std::uint64_t stream0 = stats_.steps * static_cast<std::uint64_t>(nch);
  for_chunks(nch, r_.size() >= kParallelFrom, threads(), [&](std::size_t k) {
    Chunk& ch = chunks_[k];
    ch.seen.clear(), ch.error.clear();
    Tally t;
    Rng rng(RngPurpose::dsmc_collisions, spec_.seed, stream0 + k);
    try {
      for (std::size_t c = k * kCellsPerChunk; c < std::min(nc, (k + 1) * kCellsPerChunk); ++c)
        if (start_[c + 1] - start_[c] >= 2) collide_cell(c, rng, t, ch.seen);
    } catch (const std::exception& e) {
      ch.error = e.what();
    }
    ch.tally = t;
  });
  merge_chunks(nch);
}

void Dsmc::collide_cell(std::size_t c, Rng& rng, Tally& t, std::vector<PairSeen>& seen) {
  const md::SystemSpec& s = spec_.system;
  const double sigma = s.diameter, sphere = std::numbers::pi * sigma * sigma * sigma / 6.0;
  const std::uint32_t a = start_[c], N = start_[c + 1] - a;
  const double V = cell_volume_ * fluid_[c];  // the geometric volume: nu as the fields report it
  const double nu = std::min(0.6, N * spec_.weight * sphere / V);
  const double chi = spec_.enskog ? grains::g0_cs(nu) : 1.0;
  // between plates: the part of the cell where centres can be (the whole cell for interior
  // cells of a slab several cells deep; z_hi - z_lo over the gap for one cell across it)
  double V_centres = V;
  if (slab_) {
    const int nz = spec_.cells[2];
    const std::size_t iz = c / (static_cast<std::size_t>(spec_.cells[0]) * spec_.cells[1]);
    const double dz = (s.box_hi.z - s.box_lo.z) / nz;
    const double c_lo = nz == 1 ? s.box_lo.z : s.box_lo.z + static_cast<double>(iz) * dz;
    const double c_hi = nz == 1 ? s.box_hi.z : c_lo + dz;
    const double inside = std::min(c_hi, z_hi_) - std::max(c_lo, z_lo_);
    V_centres = nz == 1 ? V * (z_hi_ - z_lo_) / (s.box_hi.z - s.box_lo.z)
                        : V * std::max(inside, 1e-3 * dz) / dz;
  }
  double& gmax = g_max_[c];
  // A first estimate from a few pairs, a generous overestimate as Bird advises, raised whenever
  // a larger |g| is drawn. A pair faster than g_max is undercounted in the step that finds it
  // (its candidates were drawn for the lower g_max), and sparse cells (0.4 simulated particles
  // on average in the paper's free stream) estimate from one pair: with 2x the largest sampled
  // |g| the paper wedge's collision rate was 0.987x the MD's (0.950x at dt = 1 ms), with 6x
  // 1.006x (0.984x), with 20x 1.002x (0.978x), the same within the +-0.8 % noise: at 6x the
  // estimate no longer binds. It costs no measurable time (the candidate loop is cheap).
  if (gmax == 0) {
    for (int k = 0; k < 10; ++k) {
      const std::uint32_t i = order_[a + static_cast<std::uint32_t>(rng.uniform() * N)];
      const std::uint32_t j = order_[a + static_cast<std::uint32_t>(rng.uniform() * N)];
      gmax = std::max(gmax, 6.0 * std::sqrt(norm2(v_[i] - v_[j])));
    }
    if (!(gmax > 0)) gmax = 1e-12;
  }
  // candidates at the total cross-section pi sigma^2, accepted with |g| / g_max; the contact
  // direction of an accepted pair then drawn with density |g.k| on the hemisphere g.k < 0 (the
  // collision kernel Theta(-g.k)(-g.k) sigma^2 of the whole sphere, in two steps: 4x fewer
  // candidates than drawing k uniformly on the sphere first)
  const double expect = 0.5 * N * (N - 1.0) * spec_.weight * chi * std::numbers::pi * sigma *
                            sigma * gmax * spec_.dt / V_centres +
                        remainder_[c];
  const auto M = static_cast<std::uint64_t>(expect);
  remainder_[c] = expect - static_cast<double>(M);
  t.candidates += M;
  for (std::uint64_t m = 0; m < M; ++m) {
    const std::uint32_t pi = static_cast<std::uint32_t>(rng.uniform() * N);
    std::uint32_t pj = static_cast<std::uint32_t>(rng.uniform() * (N - 1));
    if (pj >= pi) ++pj;
    const std::uint32_t i = order_[a + pi], j = order_[a + pj];
    // no repeated collision: a pair that collided last with each other cannot again until one of
    // them met someone else (hard spheres separate after a collision; without the rule a fast
    // pair in a small cell collides several times in one step)
    if (last_[i] == id_[j] && last_[j] == id_[i]) continue;
    const Vec3 g = v_[i] - v_[j];
    const double gabs = std::sqrt(norm2(g));
    if (gabs > gmax) gmax = gabs;
    if (!(rng.uniform() * gmax < gabs)) continue;
    // k = -cos(t) g/|g| + sin(t) (cos(p) e1 + sin(p) e2), cos(t) = sqrt(u): density cos(t)
    const Vec3 gh = (1.0 / gabs) * g;
    const Vec3 e1 = std::abs(gh.x) < 0.9 ? Vec3{0, gh.z, -gh.y} : Vec3{-gh.z, 0, gh.x};
    const Vec3 u1 = (1.0 / std::sqrt(norm2(e1))) * e1, u2 = cross(gh, u1);
    const double ct = std::sqrt(rng.uniform()), st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
    const double ph = 2.0 * std::numbers::pi * rng.uniform();
    const Vec3 k = (-ct) * gh + (st * std::cos(ph)) * u1 + (st * std::sin(ph)) * u2;
    if (slab_) {  // the partner's centre at contact, r_i - sigma k, must lie between the plates
      const double zj = r_[i].z - sigma * k.z;
      if (zj < z_lo_ || zj > z_hi_) continue;
    }
    const double gn = dot(g, k);
    if (!(gn < 0)) continue;  // only by round-off (ct = 0)
    const double before = 0.5 * s.mass * (norm2(v_[i]) + norm2(v_[j])) +
                          0.5 * inertia_ * (norm2(w_[i]) + norm2(w_[j]));
    const double e = s.pair_law.restitution(-gn);
    const grains::ContactResult res =
        grains::collide_pair(s.pair_law, e, k, v_[i], w_[i], v_[j], w_[j], s.mass, s.mass, radius_,
                             radius_, inertia_, inertia_);
    if (spec_.position_shift) {  // the collisional transfer (dsmc.hpp): i by +a k, j by -a k, or
                                 // neither
      const Vec3 d = (sigma * (1.0 + e) / (2.0 * e)) * k;
      Vec3 ri, rj;
      if (shifted(r_[i], d, ri) && shifted(r_[j], -1.0 * d, rj))
        r_[i] = ri, r_[j] = rj;
      else
        ++t.shifts_skipped;
    }
    const double after = 0.5 * s.mass * (norm2(v_[i]) + norm2(v_[j])) +
                         0.5 * inertia_ * (norm2(w_[i]) + norm2(w_[j]));
    t.dissipated += spec_.weight * (before - after);
    last_[i] = id_[j];
    last_[j] = id_[i];
    const double vir = spec_.weight * sigma * dot(k, res.impulse);
    t.virial += vir;
    if (observer_) seen.push_back({r_[i], r_[j], vir});
    ++t.pairs;
  }
}

void Dsmc::step() {
  // 1. free flight with the walls; what crossed an open face leaves
  fly_all();
  std::size_t k = 0;
  const md::SystemSpec& s = spec_.system;
  for (std::size_t i = 0; i < r_.size(); ++i) {
    if (gone_[i]) {
      stats_.removed_energy +=
          spec_.weight * (0.5 * s.mass * norm2(v_[i]) + 0.5 * inertia_ * norm2(w_[i]) -
                          s.mass * dot(s.gravity, r_[i]));
      ++stats_.removed;
      continue;
    }
    r_[k] = r_[i], v_[k] = v_[i], w_[k] = w_[i], id_[k] = id_[i], last_[k] = last_[i], gone_[k] = 0;
    ++k;
  }
  r_.resize(k), v_.resize(k), w_.resize(k), id_.resize(k), gone_.resize(k), last_.resize(k);
  time_ += spec_.dt;
  // 2-3. cells and collisions, one random stream per step and chunk of cells (the run is the
  // same for a given seed on any number of threads)
  collide_cells();
  stats_.virial_time += spec_.dt;
  ++stats_.steps;
}

}  // namespace granshock::dsmc
