// SPDX-License-Identifier: MIT
#include "md/engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace granshock::md {

Engine::Engine(SystemSpec spec, const std::vector<ParticleState>& particles, double time)
    : spec_(std::move(spec)), time_(time) {
  radius_ = 0.5 * spec_.diameter;
  inertia_ = spec_.inertia_factor * spec_.mass * radius_ * radius_;
  sigma2_ = spec_.diameter * spec_.diameter;
  gravity_ = spec_.gravity.x != 0.0 || spec_.gravity.y != 0.0 || spec_.gravity.z != 0.0;
  L_ = spec_.box_hi - spec_.box_lo;
  const char* axis = "xyz";
  double total_cells = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (!(L_[k] > 0))
      throw ConfigError(
          fmt::format("box: extent along {} must be positive, found {}", axis[k], L_[k]));
    if (spec_.periodic[k] && L_[k] < 2.0 * spec_.diameter)
      throw ConfigError(fmt::format(
          "box: periodic length along {} is {} sigma; it must be at least two diameters ({}) so "
          "that the touching image is the nearest one. Use walls for thinner gaps.",
          axis[k], L_[k], 2.0 * spec_.diameter));
    int n = spec_.cells[k];
    if (n <= 0)
      n = std::max(1, static_cast<int>(std::floor(L_[k] / (spec_.diameter * (1.0 + 1e-12)))));
    if (L_[k] / n < spec_.diameter && n > 1)
      throw ConfigError(
          fmt::format("cells along {}: {} cells of {} sigma are narrower than a diameter", axis[k],
                      n, L_[k] / n));
    ncell_[k] = n;
    total_cells *= n;
  }
  // Keep an automatically chosen cell array within a sane multiple of the particle count (cells
  // may be larger than a diameter; correctness only needs edges >= diameter): 16 cells per
  // particle (5 bytes each) allow diameter-sized cells down to a packing fraction of about 0.03,
  // the fastest choice measured (N = 10 976, phi 0.05: 1.01 sigma cells 441 k collisions/s,
  // 1.22 sigma 432 k, 2.03 sigma 301 k); beyond that the dimension with the most cells loses 5 %
  // of them at a time, keeping cells near cubic. Explicit counts (SystemSpec::cells) are kept.
  const double max_cells = std::max(1000.0, 16.0 * static_cast<double>(particles.size()) + 1000.0);
  while (total_cells > max_cells) {
    int kmax = -1;
    for (int k = 0; k < 3; ++k)
      if (spec_.cells[k] <= 0 && ncell_[k] > 1 && (kmax < 0 || ncell_[k] > ncell_[kmax])) kmax = k;
    if (kmax < 0) break;
    ncell_[kmax] = std::max(1, std::min(ncell_[kmax] - 1, static_cast<int>(0.95 * ncell_[kmax])));
    total_cells = double(ncell_[0]) * ncell_[1] * ncell_[2];
  }
  for (int k = 0; k < 3; ++k) cell_size_[k] = L_[k] / ncell_[k];
  head_.assign(static_cast<std::size_t>(ncell_[0]) * ncell_[1] * ncell_[2], -1);
  // neighbour cells of an interior cell as index offsets, z outermost and x innermost as in
  // scan_neighbourhood's general loop: all 27 (9 in a thin cell of one bounded layer), and those
  // of the slab beyond each face
  for (int k = 0; k < 3; ++k) flat_[k] = ncell_[k] == 1 && !spec_.periodic[k];
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((flat_[0] && dx) || (flat_[1] && dy) || (flat_[2] && dz))
          continue;  // one bounded layer
        const std::int32_t o = (dz * ncell_[1] + dy) * ncell_[0] + dx;
        offsets_all_.push_back(o);
        const int d[3] = {dx, dy, dz};
        for (int k = 0; k < 3; ++k)
          if (d[k] != 0) offsets_face_[2 * k + (d[k] > 0 ? 1 : 0)].push_back(o);
      }
  // Local obstacles (prisms) are only tested by particles whose cell they come within a radius
  // of: a particle's next event is at the latest its next cell crossing, so it cannot reach
  // anything farther. Plane walls are tested by everyone.
  near_.assign(head_.size(), 0);
  int nlocal = 0;
  for (const auto& o : spec_.obstacles) {
    if (!is_local(o)) {
      local_index_.push_back(-1);
      continue;
    }
    if (nlocal >= 8) throw ConfigError("at most 8 prisms (wedges) are supported");
    const auto [blo, bhi] = std::get<Prism2D>(o).bounds();
    const double m = radius_ * (1.0 + 1e-9) + 1e-9;
    for (int iy = 0; iy < ncell_[1]; ++iy)
      for (int ix = 0; ix < ncell_[0]; ++ix) {
        const double x0 = spec_.box_lo.x + ix * cell_size_.x, x1 = x0 + cell_size_.x;
        const double y0 = spec_.box_lo.y + iy * cell_size_.y, y1 = y0 + cell_size_.y;
        if (x1 + m < blo.x || x0 - m > bhi.x || y1 + m < blo.y || y0 - m > bhi.y) continue;
        for (int iz = 0; iz < ncell_[2]; ++iz)
          near_[(static_cast<std::size_t>(iz) * ncell_[1] + iy) * ncell_[0] + ix] |=
              std::uint8_t(1u << nlocal);
      }
    local_index_.push_back(nlocal++);
  }
  systems_.reserve(kSys);
  queue_.resize(kSys);
  grow(particles.size());
  stall_limit_ = std::max<std::uint64_t>(1000000, 10 * particles.size());
  slow_impact_ = 1e-6 * std::sqrt(norm(spec_.gravity) * spec_.diameter);
  for (const auto& p : particles) insert(p);
  stats_.inserted = 0;  // the initial state is not an insertion
  stats_.inserted_energy = 0.0;
}

void Engine::grow(std::size_t cap) {
  if (cap <= body_.size()) return;
  const std::size_t old = body_.size();
  body_.resize(cap);
  w_.resize(cap);
  id_.resize(cap);
  image_.resize(cap, {0, 0, 0});
  last_coll_.resize(cap, -kNever);
  slow_walls_.resize(cap, 0);
  event_.resize(cap);
  cache_.resize(cap);
  cidx_.resize(cap);
  cell_.resize(cap, -1);
  prev_.resize(cap, -1);
  active_.resize(cap, 0);
  queue_.resize(kSys + cap);
  for (std::size_t s = cap; s-- > old;) free_.push_back(static_cast<std::int32_t>(s));
}

double Engine::volume() const { return L_.x * L_.y * L_.z; }

void Engine::add_periodic(double first, double period, Callback cb, std::uint64_t fired) {
  if (systems_.size() >= static_cast<std::size_t>(kSys))
    throw SimulationError("too many system events registered");
  systems_.push_back({first, period, fired, std::move(cb), nullptr, kNever});
  const auto s = static_cast<std::int32_t>(systems_.size() - 1);
  queue_.update(s, systems_.back().next());
}

void Engine::add_event(double first, std::function<double(Engine&)> cb) {
  if (systems_.size() >= static_cast<std::size_t>(kSys))
    throw SimulationError("too many system events registered");
  System sys{first, 0.0, 0, nullptr, std::move(cb), first};
  systems_.push_back(std::move(sys));
  queue_.update(static_cast<std::int32_t>(systems_.size() - 1), first);
}

template <class F>
void Engine::for_each_near(const std::array<int, 3>& ci, F&& f) const {
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int d[3] = {dx, dy, dz};
        int c[3];
        bool ok = true;
        for (int k = 0; k < 3; ++k) {
          c[k] = ci[k] + d[k];
          if (c[k] < 0 || c[k] >= ncell_[k]) {
            if (!spec_.periodic[k])
              ok = false;
            else
              c[k] = (c[k] + ncell_[k]) % ncell_[k];
          }
        }
        if (!ok) continue;
        for (std::int32_t j = head_[(c[2] * ncell_[1] + c[1]) * ncell_[0] + c[0]]; j >= 0;
             j = body_[j].next)
          f(j);
      }
}

bool Engine::can_insert(const Vec3& r) const {
  for (const auto& o : spec_.obstacles)
    if (std::visit([&](const auto& w) { return w.gap(r, radius_, time_); }, o) < 0.0) return false;
  std::array<int, 3> ci;
  cell_of_position(r, ci);
  bool free = true;
  for_each_near(ci, [&](std::int32_t j) {
    if (norm2(min_image(r - position_at(j, time_))) < sigma2_) free = false;
  });
  return free;
}

// ---------------------------------------------------------------- state access

Vec3 Engine::position_at(std::int32_t s, double t) const {
  const Body& b = body_[s];
  const double dt = t - b.t;
  return b.r + dt * b.v + (0.5 * dt * dt) * spec_.gravity;
}
Vec3 Engine::velocity_at(std::int32_t s, double t) const {
  return body_[s].v + (t - body_[s].t) * spec_.gravity;
}
ParticleState Engine::state(std::int32_t s) const {
  return {position_at(s, time_), velocity_at(s, time_), w_[s], id_[s]};
}

double Engine::particle_energy(const Vec3& r, const Vec3& v, const Vec3& w) const {
  return 0.5 * spec_.mass * norm2(v) + 0.5 * inertia_ * norm2(w) -
         spec_.mass * dot(spec_.gravity, r);
}

double Engine::mechanical_energy() const {
  double e = stats_.wrap_correction;
  for (std::size_t s = 0; s < body_.size(); ++s) {
    if (!active_[s]) continue;
    const auto i = static_cast<std::int32_t>(s);
    e += particle_energy(position_at(i, time_), velocity_at(i, time_), w_[s]);
  }
  return e;
}

Vec3 Engine::min_image(Vec3 d) const {
  for (int k = 0; k < 3; ++k) {
    if (!spec_.periodic[k]) continue;
    if (d[k] > 0.5 * L_[k])
      d[k] -= L_[k];
    else if (d[k] < -0.5 * L_[k])
      d[k] += L_[k];
  }
  return d;
}

// ---------------------------------------------------------------- cells

std::int32_t Engine::cell_of_position(const Vec3& r, std::array<int, 3>& idx) const {
  for (int k = 0; k < 3; ++k) {
    int c = static_cast<int>(std::floor((r[k] - spec_.box_lo[k]) / cell_size_[k]));
    idx[k] = std::clamp(c, 0, ncell_[k] - 1);
  }
  return (idx[2] * ncell_[1] + idx[1]) * ncell_[0] + idx[0];
}

void Engine::cell_insert(std::int32_t s, std::int32_t c) {
  cell_[s] = c;
  prev_[s] = -1;
  body_[s].next = head_[c];
  if (head_[c] >= 0) prev_[head_[c]] = s;
  head_[c] = s;
}

void Engine::cell_remove(std::int32_t s) {
  const std::int32_t c = cell_[s];
  if (prev_[s] >= 0)
    body_[prev_[s]].next = body_[s].next;
  else
    head_[c] = body_[s].next;
  if (body_[s].next >= 0) prev_[body_[s].next] = prev_[s];
  cell_[s] = -1;
}

// ---------------------------------------------------------------- insert / erase

std::int32_t Engine::insert(const ParticleState& p) {
  if (free_.empty()) grow(std::max<std::size_t>(16, body_.size() * 2));
  const std::int32_t s = free_.back();
  free_.pop_back();
  Vec3 r = p.r;
  std::array<std::int32_t, 3> image{0, 0, 0};
  const char* axis = "xyz";
  if (!isfinite(r) || !isfinite(p.v) || !isfinite(p.w)) {
    free_.push_back(s);
    throw ConfigError(fmt::format("particle id {}: non-finite position or velocity", p.id));
  }
  for (int k = 0; k < 3; ++k) {
    if (spec_.periodic[k]) {
      // one wrap by the whole number of periods (a loop of r -= L never ends where r - L == r,
      // a position of 1e17 sigma hung the run); fmod is exact
      if (r[k] < spec_.box_lo[k])
        r[k] += L_[k], image[k] = -1;  // the common case: one period out
      else if (r[k] >= spec_.box_hi[k])
        r[k] -= L_[k], image[k] = 1;
      if (r[k] < spec_.box_lo[k] || r[k] >= spec_.box_hi[k]) {
        double d = std::fmod(p.r[k] - spec_.box_lo[k], L_[k]);
        if (d < 0) d += L_[k];
        r[k] = spec_.box_lo[k] + d;
        if (!(r[k] < spec_.box_hi[k])) r[k] = spec_.box_lo[k];  // d within round-off of L
        const double periods = std::round((p.r[k] - r[k]) / L_[k]);
        image[k] = std::abs(periods) < 2e9 ? static_cast<std::int32_t>(periods) : 0;
      }
    } else if (r[k] < spec_.box_lo[k] || r[k] > spec_.box_hi[k]) {
      free_.push_back(s);
      throw ConfigError(
          fmt::format("particle id {}: position {} = {} lies outside the box [{}, {}]", p.id,
                      axis[k], r[k], spec_.box_lo[k], spec_.box_hi[k]));
    }
  }
  for (const auto& o : spec_.obstacles) {
    const double gap = std::visit([&](const auto& w) { return w.gap(r, radius_, time_); }, o);
    if (gap < -1e-9 * spec_.diameter) {
      free_.push_back(s);
      throw ConfigError(fmt::format("particle id {} at ({}, {}, {}) overlaps '{}' by {} sigma",
                                    p.id, r.x, r.y, r.z, name_of(o), -gap));
    }
  }
  body_[s].r = r;
  body_[s].v = p.v;
  body_[s].t = time_;
  w_[s] = p.w;
  id_[s] = p.id;
  image_[s] = image;
  ++body_[s].counter;  // invalidates any stale event that still names this slot's previous occupant
  last_coll_[s] = -kNever;
  slow_walls_[s] = 0;
  active_[s] = 1;
  ++active_count_;
  cidx_[s] = {};
  std::array<int, 3> idx;
  cell_insert(s, cell_of_position(r, idx));
  cidx_[s] = {idx[0], idx[1], idx[2]};
  ++stats_.inserted;
  stats_.inserted_energy += particle_energy(r, p.v, p.w);
  predict_full(s);
  return s;
}

void Engine::erase(std::int32_t s) {
  if (!active_[s]) return;
  advance(s, time_);
  active_[s] = 0;
  --active_count_;
  ++body_[s].counter;
  cell_remove(s);
  event_[s] = Event{};
  queue_.update(kSys + s, kNever);
  free_.push_back(s);
}

// ---------------------------------------------------------------- prediction

void Engine::advance(std::int32_t s, double t) {
  Body& b = body_[s];
  const double dt = t - b.t;
  if (dt == 0.0) return;
  b.r += dt * b.v + (0.5 * dt * dt) * spec_.gravity;
  b.v += dt * spec_.gravity;
  b.t = t;
}

// The inner loop of every prediction: the earliest contact of s with any particle of one cell's
// list, from its first particle (with kShift, the images shifted by `shift`). Partners are
// brought to the current time on the fly; with kGravity = false (g = 0, the box workloads) the
// drift terms are left out, which is exact. Inlined into both loops of scan_neighbourhood.
template <bool kGravity, bool kShift>
[[gnu::always_inline]] inline void Engine::scan_cell(std::int32_t s, std::int32_t first,
                                                     const Vec3& shift, const Body& bi,
                                                     Candidates& best) const {
  const Vec3& g = spec_.gravity;
  for (std::int32_t j = first; j >= 0; j = body_[j].next) {
    if (j == s) continue;
    const Body& bj = body_[j];
    const double dt = time_ - bj.t;
    Vec3 vj = bj.v, rj = bj.r + dt * bj.v;
    if constexpr (kGravity) {
      vj += dt * g;
      rj += (0.5 * dt * dt) * g;
    }
    Vec3 dr = bi.r - rj;
    if constexpr (kShift) dr -= shift;
    const double t = time_ + pair_time(dr, bi.v - vj, spec_.diameter);
    if (t < best.first.t) {
      best.second = best.first;
      best.first = {t, j, bj.counter};
    } else if (t < best.second.t) {
      best.second = {t, j, bj.counter};
    }
  }
}

template <bool kGravity>
void Engine::scan_lists(std::int32_t s, const std::int32_t* first, const Vec3* shift, int n,
                        Candidates& best) const {
  const Body& bi = body_[s];
  if (shift == nullptr) {
    for (int k = 0; k < n; ++k) scan_cell<kGravity, false>(s, first[k], Vec3{}, bi, best);
  } else {
    for (int k = 0; k < n; ++k) scan_cell<kGravity, true>(s, first[k], shift[k], bi, best);
  }
}

void Engine::scan_neighbourhood(std::int32_t s, Candidates& best, int only_dim, int only_dir) {
  const auto& ci = cidx_[s];
  std::int32_t first[27];
  // a cell away from every domain face (or in the one layer of a bounded thin dimension): no
  // wrap and no image shift, the neighbours at fixed index offsets, visited in the general
  // loop's order below (ties go to the first found)
  if (interior(ci)) {
    const auto& offsets =
        only_dim < 0 ? offsets_all_ : offsets_face_[2 * only_dim + (only_dir > 0 ? 1 : 0)];
    // first the occupied cells' first particles, in order and without branches, each
    // prefetched (an empty cell prefetches particle 0: harmless), so that their cache misses
    // overlap instead of queueing behind one another in the list walks
    const std::int32_t* head = head_.data() + cell_[s];
    const Body* body = body_.data();
    int n = 0;
    for (const std::int32_t o : offsets) {
      const std::int32_t f = head[o];
      const std::int32_t empty = f >> 31;  // -1 for an empty cell, else 0: masks, not a branch
      __builtin_prefetch(body + (f & ~empty));
      first[n] = f;
      n += 1 + empty;
    }
    if (gravity_)
      scan_lists<true>(s, first, nullptr, n, best);
    else
      scan_lists<false>(s, first, nullptr, n, best);
    return;
  }
  int idx[3][3];
  double sh[3][3];
  int cnt[3];
  for (int k = 0; k < 3; ++k) {
    cnt[k] = 0;
    const int lo = (k == only_dim) ? only_dir : -1;
    const int hi = (k == only_dim) ? only_dir : 1;
    for (int d = lo; d <= hi; ++d) {
      int c = ci[k] + d;
      double shift = 0.0;
      if (c < 0) {
        if (!spec_.periodic[k]) continue;
        c += ncell_[k];
        shift = -L_[k];
      } else if (c >= ncell_[k]) {
        if (!spec_.periodic[k]) continue;
        c -= ncell_[k];
        shift = L_[k];
      }
      if (!spec_.periodic[k] && ncell_[k] == 1 && d != 0) continue;
      idx[k][cnt[k]] = c;
      sh[k][cnt[k]] = shift;
      ++cnt[k];
    }
  }
  Vec3 shift[27];
  int n = 0;
  for (int a = 0; a < cnt[2]; ++a)
    for (int b = 0; b < cnt[1]; ++b)
      for (int c = 0; c < cnt[0]; ++c) {
        const std::int32_t h = head_[(idx[2][a] * ncell_[1] + idx[1][b]) * ncell_[0] + idx[0][c]];
        __builtin_prefetch(body_.data() + std::max(h, 0));  // as above: no branch per cell
        first[n] = h;
        shift[n] = Vec3{sh[0][c], sh[1][b], sh[2][a]};
        n += h >= 0 ? 1 : 0;
      }
  if (gravity_)
    scan_lists<true>(s, first, shift, n, best);
  else
    scan_lists<false>(s, first, shift, n, best);
}

void Engine::predict_full(std::int32_t s) {
  Candidates best;
  scan_neighbourhood(s, best, -1, 0);
  cache_[s] = best;
  finish_prediction(s, best.first);
}

bool Engine::promote_candidate(std::int32_t s) {
  Candidates& c = cache_[s];
  if (c.second.j == -1) {  // the scans found no other contact: there is none
    c.first = {};
    return true;
  }
  if (c.second.j < 0 || !current(c.second)) return false;
  c.first = c.second;
  c.second = {-kNever, kUnknown, 0};  // below every time: a scan never replaces it
  return true;
}

bool Engine::interior(const std::array<int, 3>& c) const {
  for (int k = 0; k < 3; ++k)
    if (!flat_[k] && !(c[k] >= 1 && c[k] + 1 < ncell_[k])) return false;
  return true;
}

void Engine::predict_after_crossing(std::int32_t s, int dim, int dir) {
  if (cache_[s].first.j >= 0 && !current(cache_[s].first) && !promote_candidate(s)) {
    predict_full(s);  // the cached partners have changed course: their predictions are void
    return;
  }
  Candidates best = cache_[s];
  scan_neighbourhood(s, best, dim, dir);  // only the slab of cells that just became neighbours
  cache_[s] = best;
  finish_prediction(s, best.first);
}

void Engine::finish_prediction(std::int32_t s, const PairCache& best) {
  Event ev;
  if (best.j >= 0) ev = {best.t, best.j, best.count, EventKind::pair, 0};
  const Body& b = body_[s];
  const Vec3& g = spec_.gravity;
  // the cell crossings first (applied after the obstacles, in the same order as ever): with the
  // pair event they bound the time within which an obstacle contact can matter
  double t_up[3], t_dn[3];
  const auto& ci = cidx_[s];
  for (int k = 0; k < 3; ++k) {
    // Bounded dimensions keep their boundary events too: a particle that escapes the walls is
    // caught at the domain face (removed at an open outlet, or reported).
    const double lo = spec_.box_lo[k] + ci[k] * cell_size_[k];
    const double hi = (ci[k] == ncell_[k] - 1) ? spec_.box_hi[k] : lo + cell_size_[k];
    const double x = b.r[k], v = b.v[k], a = g[k];
    if (a == 0.0) {  // one division, towards the face the velocity points at; no branches
      const double face[2] = {lo, hi};  // indexed, which the compiler keeps free of a branch
      const double t = v != 0.0 ? std::max(0.0, (face[v > 0.0 ? 1 : 0] - x) / v) : kNever;
      t_up[k] = v > 0.0 ? t : kNever;
      t_dn[k] = v < 0.0 ? t : kNever;
    } else {
      t_up[k] = downward_root(hi - x, -v, -a);
      t_dn[k] = downward_root(x - lo, v, a);
    }
  }
  // An obstacle contact after the earliest of these is never this particle's next event. The
  // horizon carries a margin far above the round-off of time_ + dt (so a contact an ulp before
  // the bound is still solved for).
  double horizon = kNever;
  if (!spec_.obstacles.empty()) {  // box runs have none: no work added to their hot path
    double h = ev.t;
    for (int k = 0; k < 3; ++k) h = std::min({h, time_ + t_up[k], time_ + t_dn[k]});
    if (h < kNever) horizon = (h - time_) * (1.0 + 1e-9) + 1e-9 * (1.0 + std::abs(time_));
  }
  const std::uint8_t near = near_[cell_[s]];
  for (std::size_t w = 0; w < spec_.obstacles.size(); ++w) {
    if (local_index_[w] >= 0 && !(near & (1u << local_index_[w]))) continue;
    const double dt = std::visit(
        [&](const auto& o) {
          if constexpr (std::is_same_v<std::decay_t<decltype(o)>, Prism2D>)
            return o.time_to_contact(b.r, b.v, g, radius_, time_, horizon);
          else
            return o.time_to_contact(b.r, b.v, g, radius_, time_);
        },
        spec_.obstacles[w]);
    const double t = time_ + dt;
    if (t < ev.t) ev = {t, -1, 0, EventKind::wall, static_cast<std::uint8_t>(w)};
  }
  // the earliest face (the first of equal ones, in the order x up, x down, y up, ...), then
  // against the pair or wall event, which keeps a tie: the same choice as comparing each face
  // with the event in turn, with selects instead of unpredictable branches
  double t_cell = kNever;
  int face = 0;
  for (int k = 0; k < 3; ++k) {
    const double tu = time_ + t_up[k], td = time_ + t_dn[k];
    face = tu < t_cell ? 2 * k + 1 : face;
    t_cell = std::min(tu, t_cell);
    face = td < t_cell ? 2 * k : face;
    t_cell = std::min(td, t_cell);
  }
  if (t_cell < ev.t) ev = {t_cell, -1, 0, EventKind::cell, static_cast<std::uint8_t>(face)};
  schedule(s, ev);
}

void Engine::check_event_time(std::int32_t s, const Event& ev) const {
  if (std::isnan(ev.t) || ev.t < time_) {
    static const char* kinds[] = {"none", "pair collision", "wall collision", "cell crossing"};
    throw SimulationError(fmt::format(
        "non-finite or past event time {} for a {} of particle slot {} (id {}) with {} {} at "
        "simulated time {}; position ({}, {}, {}), velocity ({}, {}, {})",
        ev.t, kinds[static_cast<int>(ev.kind)], s, id_[s],
        ev.kind == EventKind::wall ? "obstacle" : "partner",
        ev.kind == EventKind::wall ? static_cast<int>(ev.aux) : ev.partner, time_, body_[s].r.x,
        body_[s].r.y, body_[s].r.z, body_[s].v.x, body_[s].v.y, body_[s].v.z));
  }
}

void Engine::schedule(std::int32_t s, const Event& ev) {
  check_event_time(s, ev);
  event_[s] = ev;
  queue_.update(kSys + s, ev.t);
}

// ---------------------------------------------------------------- event handlers

void Engine::do_pair(std::int32_t i, std::int32_t j) {
  advance(i, time_);
  advance(j, time_);
  Body& bi = body_[i];
  Body& bj = body_[j];
  const Vec3 dr = min_image(bi.r - bj.r);
  const double dist = norm(dr);
  stats_.overlap_seen = std::max(stats_.overlap_seen, (spec_.diameter - dist) / spec_.diameter);
  // the approach test is the predictor's own (scan_cell: dr . dv < 0 on the same positions), so
  // that a pair found not approaching here is not predicted to collide again at once; the
  // normalised gn of a nearly tangent pair could disagree in sign with it (an
  // e = 0 run livelocked, the same pair 2000 times per step, the clock stopped)
  if (!(dot(dr, bi.v - bj.v) <
        0.0)) {  // grazing: round-off says they no longer approach; nothing to do
    ++stats_.grazing;
    predict_full(i);
    predict_full(j);
    return;
  }
  const Vec3 n = dr / dist;
  const double gn = dot(bi.v - bj.v, n);
  const grains::ContactLaw& law = spec_.pair_law;
  double e = law.restitution(-std::min(gn, 0.0));
  if (spec_.tc_time > 0.0 &&
      (time_ - last_coll_[i] < spec_.tc_time || time_ - last_coll_[j] < spec_.tc_time))
    e = 1.0;
  const double e_before = 0.5 * spec_.mass * (norm2(bi.v) + norm2(bj.v)) +
                          0.5 * inertia_ * (norm2(w_[i]) + norm2(w_[j]));
  const grains::ContactResult res =
      grains::collide_pair(law, e, n, bi.v, w_[i], bj.v, w_[j], spec_.mass, spec_.mass, radius_,
                           radius_, inertia_, inertia_);
  const double e_after = 0.5 * spec_.mass * (norm2(bi.v) + norm2(bj.v)) +
                         0.5 * inertia_ * (norm2(w_[i]) + norm2(w_[j]));
  const double loss = e_before - e_after;
  stats_.dissipated += loss;
  ++stats_.pair_collisions;
  if (!stats_.virial_on && stats_.pair_collisions > stats_.virial_after) {
    stats_.virial_on = true;
    stats_.virial_start_time = time_;
  }
  if (stats_.virial_on) {
    stats_.virial_sum += dot(dr, res.impulse);
    ++stats_.virial_collisions;
  }
  ++body_[i].counter;
  ++body_[j].counter;
  last_coll_[i] = last_coll_[j] = time_;
  if (!observers_.empty()) {
    const CollisionRecord rec{EventKind::pair, i, j, time_, dr, res.impulse, loss};
    for (auto& o : observers_) o(*this, rec);
  }
  predict_full(i);
  predict_full(j);
}

void Engine::do_wall(std::int32_t i, int w) {
  advance(i, time_);
  Body& b = body_[i];
  const Obstacle& obs = spec_.obstacles[w];
  const double gap = std::visit([&](const auto& o) { return o.gap(b.r, radius_, time_); }, obs);
  stats_.overlap_seen = std::max(stats_.overlap_seen, -gap / spec_.diameter);
  const Vec3 n = std::visit([&](const auto& o) { return o.contact_normal(b.r); }, obs);
  const Vec3 vw = std::visit([](const auto& o) { return o.velocity; }, obs);
  const double gn = dot(b.v - vw, n);
  if (!(gn < 0.0)) {
    ++stats_.grazing;
    predict_full(i);
    return;
  }
  // Impacts slower than slow_impact_ (1e-6 sqrt(g sigma)) are elastic. A grain in lasting
  // contact with a wall under gravity (sliding down the wedge's face) bounces with ever smaller
  // normal speed at constant e: infinitely many impacts in a finite time, which an event-driven
  // engine cannot pass. Elastic micro-bounces at this speed carry the contact instead: the
  // Coulomb impulses mu (1 + e) m |v_n| per bounce, one bounce per 2 |v_n| / |g_n|, add up to the
  // sliding friction mu m |g_n| (e = 1), and the energy they keep is below 1e-12 g sigma.
  // (Without them the soak run's grain, on the face with 7.65e-12 sigma/tau of normal speed after
  // 1e6 impacts, stopped the run.) A grain that has come to rest (normal and tangential speeds
  // both below slow_impact_: a ball on a floor) cannot be carried this way and stops the run
  // after stall_limit_ such impacts, naming it.
  const Vec3 u_rel = b.v - vw;
  const bool slow = -gn < slow_impact_;
  const bool resting = slow && norm(u_rel - gn * n) < slow_impact_;
  if (resting) {
    if (++slow_walls_[i] > stall_limit_)
      throw SimulationError(fmt::format(
          "particle id {} came to rest on '{}' at t = {:.17g} tau: {} wall collisions in a row at "
          "impact and sliding speeds below 1e-6 sqrt(g sigma) (last {:.3g} sigma/tau). A resting "
          "contact cannot be resolved by event-driven dynamics: use a wall restitution > 0 with "
          "the TC model (collision.tc_time > 0), or a restitution_law that tends to 1 at low "
          "speed",
          id_[i], name_of(obs), time_, slow_walls_[i], -gn));
  } else {
    slow_walls_[i] = 0;
  }
  const grains::ContactLaw& law = law_of(obs);
  double e = slow ? 1.0 : law.restitution(-gn);
  if (spec_.tc_time > 0.0 && time_ - last_coll_[i] < spec_.tc_time) e = 1.0;
  const Vec3 u = b.v - vw;
  const double ke_frame = 0.5 * spec_.mass * norm2(u) + 0.5 * inertia_ * norm2(w_[i]);
  const grains::ContactResult res =
      grains::collide_wall(law, e, n, vw, b.v, w_[i], spec_.mass, radius_, inertia_);
  const double ke_frame_after = 0.5 * spec_.mass * norm2(b.v - vw) + 0.5 * inertia_ * norm2(w_[i]);
  const double loss = ke_frame - ke_frame_after;
  stats_.dissipated += loss;
  stats_.wall_work += dot(res.impulse, vw);
  ++stats_.wall_collisions;
  ++body_[i].counter;
  last_coll_[i] = time_;
  if (!observers_.empty()) {
    const CollisionRecord rec{EventKind::wall, i, w, time_, radius_ * n, res.impulse, loss};
    for (auto& o : observers_) o(*this, rec);
  }
  predict_full(i);
}

void Engine::do_cell(std::int32_t i, int face) {
  advance(i, time_);
  const int k = face / 2;
  const int dir = (face & 1) ? 1 : -1;
  auto& ci = cidx_[i];
  int c = ci[k] + dir;
  Body& b = body_[i];
  ++stats_.cell_crossings;
  if (c < 0 || c >= ncell_[k]) {
    if (spec_.periodic[k]) {
      const double shift = (c < 0) ? L_[k] : -L_[k];
      c = (c < 0) ? ncell_[k] - 1 : 0;
      b.r[k] += shift;
      image_[i][k] += (shift > 0) ? -1 : 1;
      stats_.wrap_correction += spec_.mass * spec_.gravity[k] * shift;
    } else if (spec_.remove_on_exit[k]) {
      stats_.removed_energy += particle_energy(b.r, b.v, w_[i]);
      ++stats_.removed;
      ++stats_.removed_face[face];
      erase(i);
      return;
    } else {
      throw SimulationError(fmt::format(
          "particle id {} left the box through the {} face of {} at time {} (position {}); add "
          "a wall there or make the boundary periodic",
          id_[i], dir > 0 ? "upper" : "lower", "xyz"[k], time_, b.r[k]));
    }
  }
  ci[k] = c;
  cell_remove(i);
  cell_insert(i, (ci[2] * ncell_[1] + ci[1]) * ncell_[0] + ci[0]);
  if (ncell_[k] < 3)
    predict_full(i);  // the new slab may wrap onto cells already scanned
  else
    predict_after_crossing(i, k, dir);
}

// ---------------------------------------------------------------- the loop

void Engine::run_until(double t_end) {
  stop_requested_ = false;
  while (!stop_requested_) {
    const std::int32_t slot = queue_.top();
    const double t = queue_.key(slot);
    if (!(t <= t_end)) break;  // also ends when nothing is scheduled (t = inf)
    queue_.note_pop(t);
    if (slot < kSys) {  // 1. system event: sampling, checkpoint, audit, action
      time_ = t;
      System& sys = systems_[slot];
      ++sys.k;
      ++stats_.system_events;
      if (sys.next_cb) {
        sys.next_time = kNever;
        queue_.update(slot, kNever);
        const double next = sys.next_cb(*this);
        if (std::isnan(next) || next < time_)
          throw SimulationError(fmt::format(
              "system event {} asked for its next firing at {} < now {}", slot, next, time_));
        systems_[slot].next_time = next;
        queue_.update(slot, next);
      } else {
        queue_.update(slot, sys.next());
        sys.cb(*this);
      }
      continue;
    }
    const std::int32_t i = slot - kSys;
    // the next event's particle, fetched while this one runs (at 10^5 particles every event
    // starts with cache misses on its particle's state)
    if (const std::int32_t next = queue_.likely_next() - kSys; next >= 0) {
      __builtin_prefetch(&body_[next]);
      __builtin_prefetch(&event_[next]);
      __builtin_prefetch(&cache_[next]);
    }
    const Event& ev = event_[i];
    if (ev.kind == EventKind::pair &&  // 2. stale: the partner changed course since prediction
        (!active_[ev.partner] || body_[ev.partner].counter != ev.partner_count)) {
      ++stats_.stale_events;
      advance(i, time_);
      if (promote_candidate(i))
        finish_prediction(i, cache_[i].first);  // the next contact was already known
      else
        predict_full(i);
      continue;
    }
    // 3. advance the clock (particles catch up lazily); the stall watchdog counts events that
    //    leave it where it was
    //    (or move it by less than 1e-12 of t: a ball coming to rest on a floor bounces ever
    //    faster while the clock creeps forward by a few ulps)
    if (t - time_ > 1e-12 * std::max(std::abs(time_), 1.0))
      stalled_events_ = 0;
    else if (++stalled_events_ > stall_limit_)
      report_stall(i, ev);
    time_ = t;
    ++stats_.events;
    if (heartbeat_ && (++heartbeat_count_ & 0xFFFF) == 0) heartbeat_(*this);
    const std::uint64_t collisions_before = stats_.pair_collisions;
    switch (ev.kind) {  // 4. apply, notify observers, re-predict the particles involved
      case EventKind::pair:
        do_pair(i, ev.partner);
        break;
      case EventKind::wall:
        do_wall(i, ev.aux);
        break;
      case EventKind::cell:
        do_cell(i, ev.aux);
        break;
      case EventKind::none:
        throw SimulationError(
            fmt::format("particle slot {} popped with no event at time {}", i, t));
    }
    if (stats_.pair_collisions >= collision_limit_) break;
    if (spec_.sort_interval && stats_.pair_collisions != collisions_before &&
        stats_.pair_collisions % spec_.sort_interval == 0)
      sort_and_resync();  // 5. periodic spatial sort, at fixed collision counts (deterministic)
  }
  if (!stop_requested_ && stats_.pair_collisions < collision_limit_ && std::isfinite(t_end) &&
      t_end > time_)
    time_ = t_end;
  for (std::size_t s = 0; s < body_.size(); ++s)
    if (active_[s]) advance(static_cast<std::int32_t>(s), time_);
}

void Engine::report_stall(std::int32_t i, const Event& ev) const {
  const char* what = ev.kind == EventKind::pair   ? "pair collision"
                     : ev.kind == EventKind::wall ? "wall collision"
                                                  : "cell crossing";
  const std::string with =
      ev.kind == EventKind::pair   ? fmt::format(" with particle id {}", id_[ev.partner])
      : ev.kind == EventKind::wall ? fmt::format(" with '{}'", name_of(spec_.obstacles[ev.aux]))
                                   : std::string();
  throw SimulationError(
      fmt::format("simulated time stopped advancing at t = {:.17g} tau: {} events in a row moved "
                  "the clock by less than 1e-12 "
                  "of t, the last a {} of "
                  "particle id {}{} ({} pair collisions so far). This is inelastic collapse or a "
                  "resting contact, which "
                  "event-driven dynamics cannot resolve: switch on the TC model (collision.tc_time "
                  "> 0, Luding & McNamara 1998) "
                  "or use restitution_law = \"bizon\" (e -> 1 at low impact speed)",
                  time_, stalled_events_, what, id_[i], with, stats_.pair_collisions));
}

void Engine::sync_and_wrap(std::int32_t i) {
  advance(i, time_);
  Body& b = body_[i];
  for (int k = 0; k < 3; ++k) {
    if (!spec_.periodic[k]) continue;
    if (b.r[k] < spec_.box_lo[k]) {
      b.r[k] += L_[k];
      --image_[i][k];
      stats_.wrap_correction += spec_.mass * spec_.gravity[k] * L_[k];
    } else if (b.r[k] >= spec_.box_hi[k]) {
      b.r[k] -= L_[k];
      ++image_[i][k];
      stats_.wrap_correction -= spec_.mass * spec_.gravity[k] * L_[k];
    }
  }
}

void Engine::restore(const std::vector<std::uint64_t>& counters,
                     const std::vector<double>& last_collision, const EngineStats& stats,
                     const std::vector<std::array<std::int32_t, 3>>* images) {
  if (images && !images->empty() && images->size() != counters.size())
    throw SimulationError(
        fmt::format("restore: {} image counts for {} particles", images->size(), counters.size()));
  if (counters.size() != active_count_ || last_collision.size() != active_count_)
    throw SimulationError(
        fmt::format("restore: {} counters and {} collision times for {} particles", counters.size(),
                    last_collision.size(), active_count_));
  for (std::size_t s = 0; s < counters.size(); ++s) {
    if (!active_[s])
      throw SimulationError(
          fmt::format("restore: slot {} is empty (the engine must hold the "
                      "checkpoint's particles in slots 0..n-1)",
                      s));
    body_[s].counter = static_cast<std::uint32_t>(counters[s]);
    last_coll_[s] = last_collision[s];
    image_[s] = images && !images->empty() ? (*images)[s] : std::array<std::int32_t, 3>{0, 0, 0};
  }
  stats_ = stats;
  resync();  // counters restored: predict again exactly as after the checkpoint
}

void Engine::start_virial_after(std::uint64_t pair_collisions) {
  stats_.virial_after = pair_collisions;
  if (pair_collisions == 0 && !stats_.virial_on) {
    stats_.virial_on = true;
    stats_.virial_start_time = time_;
  }
}

void Engine::resync() {
  std::fill(head_.begin(), head_.end(), -1);
  for (std::size_t s = 0; s < body_.size(); ++s) {
    if (!active_[s]) continue;
    const auto i = static_cast<std::int32_t>(s);
    sync_and_wrap(i);
    Body& b = body_[s];
    std::array<int, 3> idx;
    cell_insert(i, cell_of_position(b.r, idx));
    cidx_[s] = {idx[0], idx[1], idx[2]};
  }
  for (std::size_t s = 0; s < body_.size(); ++s)
    if (active_[s]) predict_full(static_cast<std::int32_t>(s));
}

void Engine::renumber_and_resync(bool by_cell) {
  std::vector<std::pair<std::int32_t, std::int32_t>> order;  // (cell, old slot)
  order.reserve(active_count_);
  for (std::size_t s = 0; s < body_.size(); ++s) {
    if (!active_[s]) continue;
    const auto i = static_cast<std::int32_t>(s);
    sync_and_wrap(i);
    Body& b = body_[s];
    std::array<int, 3> idx;
    order.emplace_back(by_cell ? cell_of_position(b.r, idx) : 0, i);
  }
  std::sort(order.begin(), order.end());  // by (cell, slot), or by slot alone
  // one array at a time, so that the peak memory holds one array's copy, not all of them
  auto permute = [&order](auto& v, const auto& empty) {
    std::remove_reference_t<decltype(v)> out(v.size(), empty);
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k].second];
    v.swap(out);
  };
  permute(body_, Body{});
  permute(w_, Vec3{});
  permute(id_, std::uint64_t{0});
  permute(image_, std::array<std::int32_t, 3>{0, 0, 0});
  permute(last_coll_, -kNever);
  permute(slow_walls_, std::uint32_t{0});
  std::fill(active_.begin(), active_.end(), 0);
  std::fill(active_.begin(), active_.begin() + static_cast<std::ptrdiff_t>(order.size()), 1);
  free_.clear();
  for (std::size_t s = body_.size(); s-- > order.size();) {
    free_.push_back(static_cast<std::int32_t>(s));
    event_[s] = Event{};
    queue_.update(kSys + static_cast<std::int32_t>(s), kNever);
  }
  resync();
}

std::size_t Engine::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(body_) + bytes(w_) + bytes(id_) + bytes(image_) + bytes(last_coll_) + bytes(event_) +
         bytes(cache_) + bytes(cidx_) + bytes(cell_) + bytes(prev_) + bytes(active_) +
         bytes(free_) + bytes(head_) + queue_.memory_bytes();
}

double Engine::max_overlap() const {
  double worst = 0.0;
  std::int32_t wi = -1, wj = -1, wo = -1;
  scan_overlaps(worst, wi, wj, wo);
  return worst / spec_.diameter;
}

double Engine::audit_overlaps() {
  const double worst = max_overlap();
  stats_.overlap_seen = std::max(stats_.overlap_seen, worst);
  return worst;
}

double Engine::take_overlap_seen() {
  const double seen = stats_.overlap_seen;
  stats_.overlap_seen = 0.0;
  return seen;
}

// O(N): the particles are counting-sorted by their cell (each lies in its cell at the current
// time: crossings are events) into contiguous arrays of positions at the current time; then every
// occupied cell is checked against itself and its 13 forward neighbours (a half shell: each pair
// once; where a periodic dimension has fewer than 3 cells a pair may be seen twice, harmless for
// a maximum). A distance is square-rooted only for a pair closer than the worst so far.
void Engine::scan_overlaps(double& worst, std::int32_t& wi, std::int32_t& wj,
                           std::int32_t& wo) const {
  const std::size_t ncells = head_.size();
  std::vector<std::int32_t> start(ncells + 1, 0), slot(active_count_);
  std::vector<Vec3> r(active_count_);
  for (std::size_t s = 0; s < body_.size(); ++s)
    if (active_[s]) ++start[cell_[s] + 1];
  for (std::size_t c = 0; c < ncells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t s = 0; s < body_.size(); ++s) {
      if (!active_[s]) continue;
      const auto i = static_cast<std::int32_t>(s);
      const std::int32_t k = fill[cell_[s]]++;
      slot[k] = i;
      r[k] = position_at(i, time_);
      for (std::size_t o = 0; o < spec_.obstacles.size(); ++o) {
        const double gap = std::visit([&](const auto& w) { return w.gap(r[k], radius_, time_); },
                                      spec_.obstacles[o]);
        if (-gap > worst) worst = -gap, wi = i, wj = -1, wo = static_cast<std::int32_t>(o);
      }
    }
  }
  // a pair can be worse only if closer than diameter - worst; the margin keeps this filter
  // conservative, and the comparison of d with worst decides
  const double limit = spec_.diameter - worst;
  double limit2 = limit > 0.0 ? limit * limit * (1.0 + 1e-9) : -1.0;
  const Vec3 period{spec_.periodic[0] ? L_.x : 0.0, spec_.periodic[1] ? L_.y : 0.0,
                    spec_.periodic[2] ? L_.z : 0.0};
  auto image = [&](double d, double p) {  // min_image's rule along one dimension (p = 0: bounded)
    if (d > 0.5 * p) return d - p;
    if (d < -0.5 * p) return d + p;
    return d;
  };
  auto check = [&](std::int32_t a, std::int32_t b) {
    const double dx = image(r[a].x - r[b].x, period.x), dy = image(r[a].y - r[b].y, period.y),
                 dz = image(r[a].z - r[b].z, period.z);
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (!(d2 < limit2)) return;
    const double d = spec_.diameter - std::sqrt(d2);
    if (d > worst) worst = d, wi = slot[a], wj = slot[b], wo = -1, limit2 = d2 * (1.0 + 1e-9);
  };
  // per dimension and cell, the index of the cell at offsets -1, 0, +1 (-1 beyond a wall)
  std::array<std::vector<int>, 3> nb;
  for (int k = 0; k < 3; ++k) {
    nb[k].resize(3 * static_cast<std::size_t>(ncell_[k]));
    for (int c = 0; c < ncell_[k]; ++c)
      for (int d = -1; d <= 1; ++d) {
        int n = c + d;
        if (n < 0 || n >= ncell_[k]) n = spec_.periodic[k] ? (n + ncell_[k]) % ncell_[k] : -1;
        nb[k][3 * c + d + 1] = n;
      }
  }
  static constexpr int kHalf[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0}, {-1, -1, 1},
                                       {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1}, {1, 0, 1},
                                       {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};
  for (int cz = 0; cz < ncell_[2]; ++cz)
    for (int cy = 0; cy < ncell_[1]; ++cy)
      for (int cx = 0; cx < ncell_[0]; ++cx) {
        const std::int32_t c = (cz * ncell_[1] + cy) * ncell_[0] + cx;
        const std::int32_t b0 = start[c], b1 = start[c + 1];
        if (b0 == b1) continue;
        for (std::int32_t a = b0; a < b1; ++a)
          for (std::int32_t b = a + 1; b < b1; ++b) check(a, b);
        for (const auto& d : kHalf) {
          const int x = nb[0][3 * cx + d[0] + 1], y = nb[1][3 * cy + d[1] + 1],
                    z = nb[2][3 * cz + d[2] + 1];
          if (x < 0 || y < 0 || z < 0) continue;
          const std::int32_t c2 = (z * ncell_[1] + y) * ncell_[0] + x;
          if (c2 == c) continue;  // a dimension of one cell: the pairs within c are done above
          for (std::int32_t a = b0; a < b1; ++a)
            for (std::int32_t b = start[c2]; b < start[c2 + 1]; ++b) check(a, b);
        }
      }
}

std::string Engine::describe_max_overlap() const {
  double worst = 0.0;
  std::int32_t wi = -1, wj = -1, wo = -1;
  scan_overlaps(worst, wi, wj, wo);
  if (wi < 0) return {};
  const Vec3 r = position_at(wi, time_);
  const std::string other = wj >= 0 ? fmt::format("particle id {}", id_[wj])
                                    : fmt::format("'{}'", name_of(spec_.obstacles[wo]));
  return fmt::format(
      "{:.3g} sigma between particle id {} and {} at ({:.4g}, {:.4g}, {:.4g}) sigma, t = {:.17g} "
      "tau",
      worst / spec_.diameter, id_[wi], other, r.x, r.y, r.z, time_);
}

}  // namespace granshock::md
