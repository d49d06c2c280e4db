// SPDX-License-Identifier: MIT
#include "md/state_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/error.hpp"

namespace granshock::md {

namespace {
// FNV-1a over the bytes of the particle arrays: a checkpoint or snapshot changed or damaged after
// it was written is refused on reading (31 of 40 random byte corruptions of a
// checkpoint resumed silently, one with T = NaN)
std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  return h;
}
constexpr std::uint64_t kFnvBasis = 14695981039346656037ULL;
template <class... V>
std::int64_t particles_checksum(const V&... v) {
  std::uint64_t h = kFnvBasis;
  ((h = fnv1a(h, v.data(), v.size() * sizeof(typename V::value_type))), ...);
  return static_cast<std::int64_t>(h);
}
}  // namespace

// The arrays one at a time, each gathered, written, hashed (FNV-1a runs on over the arrays in
// this order, as particles_checksum does) and freed: the peak memory holds one array's copy, not
// all six (at 10^5 particles the snapshot at the end of a run was the largest allocation).
void write_particles(h5::File& f, const Engine& e) {
  std::vector<std::int32_t> slots;
  slots.reserve(e.count());
  for (std::size_t s = 0; s < e.capacity(); ++s)
    if (e.active(static_cast<std::int32_t>(s))) slots.push_back(static_cast<std::int32_t>(s));
  std::uint64_t h = kFnvBasis;
  auto vec3 = [&](const char* name, const char* unit, auto value) {
    std::vector<double> a;
    a.reserve(3 * slots.size());
    for (const std::int32_t i : slots) {
      const Vec3 x = value(i);
      a.insert(a.end(), {x.x, x.y, x.z});
    }
    f.write(name, a, 3, unit);
    h = fnv1a(h, a.data(), a.size() * sizeof(double));
  };
  auto scalar = [&](const char* name, const char* unit, auto value) {
    std::vector<decltype(value(0))> a;
    a.reserve(slots.size());
    for (const std::int32_t i : slots) a.push_back(value(i));
    if constexpr (std::is_same_v<decltype(value(0)), double>)
      f.write(name, a, 1, unit);
    else
      f.write(name, a);
    h = fnv1a(h, a.data(), a.size() * sizeof(a[0]));
  };
  vec3("particles/position", "sigma", [&](std::int32_t i) { return e.state(i).r; });
  vec3("particles/velocity", "sigma/tau", [&](std::int32_t i) { return e.state(i).v; });
  vec3("particles/angular_velocity", "1/tau", [&](std::int32_t i) { return e.state(i).w; });
  scalar("particles/id", nullptr,
         [&](std::int32_t i) { return static_cast<std::int64_t>(e.state(i).id); });
  scalar("particles/counter", nullptr,
         [&](std::int32_t i) { return static_cast<std::uint64_t>(e.counter(i)); });
  scalar("particles/last_collision_time", "tau",
         [&](std::int32_t i) { return e.last_collision_time(i); });
  f.attr("particles", "fnv1a64", static_cast<std::int64_t>(h));
  // the periodic image counts [3n] (x, y, z per particle; the trajectory's `image` continues
  // across a resume): outside the particle checksum, which files written before them carry
  std::vector<std::int64_t> img;
  img.reserve(3 * slots.size());
  for (const std::int32_t i : slots)
    for (int k = 0; k < 3; ++k) img.push_back(e.image(i)[static_cast<std::size_t>(k)]);
  f.write("particles/image", img);
}

void write_engine_stats(h5::File& f, const EngineStats& s) {
  f.create_group("engine");
  auto ai = [&](const char* n, std::uint64_t v) {
    f.attr("engine", n, static_cast<std::int64_t>(v));
  };
  ai("events", s.events);
  ai("pair_collisions", s.pair_collisions);
  ai("wall_collisions", s.wall_collisions);
  ai("cell_crossings", s.cell_crossings);
  ai("stale_events", s.stale_events);
  ai("system_events", s.system_events);
  ai("grazing", s.grazing);
  ai("inserted", s.inserted);
  ai("removed", s.removed);
  ai("virial_on", s.virial_on ? 1 : 0);
  ai("virial_collisions", s.virial_collisions);
  ai("virial_after", s.virial_after);
  f.attr("engine", "dissipated", s.dissipated);
  f.attr("engine", "wall_work", s.wall_work);
  f.attr("engine", "wrap_correction", s.wrap_correction);
  f.attr("engine", "inserted_energy", s.inserted_energy);
  f.attr("engine", "removed_energy", s.removed_energy);
  f.attr("engine", "virial_sum", s.virial_sum);
  f.attr("engine", "virial_start_time", s.virial_start_time);
  f.attr("engine", "overlap_seen", s.overlap_seen);
  f.write("engine/removed_face",
          std::vector<std::uint64_t>(std::begin(s.removed_face), std::end(s.removed_face)));
}

namespace {
constexpr const char* kEditedHint =
    " (a snapshot edited on purpose is read with initial.allow_modified = true)";

// A checkpoint's periodic image counts (particles/image, [3n]; absent before they existed: none)
std::vector<std::array<std::int32_t, 3>> read_images(const h5::File& f, const std::string& path,
                                                     std::size_t n) {
  std::vector<std::array<std::int32_t, 3>> images;
  if (!f.exists("particles/image")) return images;
  const auto img = f.read_int64("particles/image");
  if (img.size() != 3 * n)
    throw IoError(fmt::format("'{}': dataset 'particles/image' has {} values for {} particles",
                              path, img.size(), n));
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::int32_t, 3> a{};
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int64_t periods = img[3 * i + k];
      if (periods < -2147483647 || periods > 2147483647)
        throw IoError(fmt::format("'{}': dataset 'particles/image', particle {}: {} periods", path,
                                  i, periods));
      a[k] = static_cast<std::int32_t>(periods);
    }
    images.push_back(a);
  }
  return images;
}
}  // namespace

LoadedState load_snapshot(const std::string& path, bool allow_modified) {
  bool digest_ok = true;
  try {
    h5::File::verify_digest(path);
  } catch (const IoError& e) {
    if (!allow_modified) throw IoError(std::string(e.what()) + kEditedHint);
    digest_ok = false;
  }
  LoadedState L =
      read_state(h5::File(path, h5::File::Mode::read_unverified), false, allow_modified);
  if (L.modified || !digest_ok)
    fmt::print(stderr,
               "granshock: note: '{}' was changed after granshock wrote it (it no longer matches "
               "its digest); read as it is because initial.allow_modified = true\n",
               path);
  return L;
}

LoadedState read_state(const h5::File& f, bool need_checkpoint, bool allow_modified) {
  LoadedState L;
  const std::string format = f.read_attr_string("/", "format");
  const std::string path = f.path();
  if (format.rfind("granshock-", 0) != 0)
    throw IoError(
        fmt::format("'{}': attribute 'format' is '{}', expected a granshock snapshot or "
                    "checkpoint",
                    path, format));
  L.full = format.rfind("granshock-checkpoint", 0) == 0;
  if (need_checkpoint && !L.full)
    throw IoError(fmt::format("'{}': is a '{}', not a checkpoint", path, format));
  L.time = f.read_attr_double("/", "time");
  const auto r = f.read_double("particles/position", 3);
  const auto v = f.read_double("particles/velocity", 3);
  const auto w = f.read_double("particles/angular_velocity", 3);
  const auto id = f.read_int64("particles/id");
  const std::size_t n = id.size();
  if (r.size() != 3 * n || v.size() != 3 * n || w.size() != 3 * n)
    throw IoError(
        fmt::format("'{}': particle datasets disagree in length ({} ids, {} positions, {} "
                    "velocities, {} angular velocities)",
                    path, n, r.size() / 3, v.size() / 3, w.size() / 3));
  if (!std::isfinite(L.time))
    throw IoError(fmt::format("'{}': attribute 'time' is {}, not a finite time", path, L.time));
  std::int64_t stored = 0;
  bool has_checksum = true;
  try {
    stored = f.read_attr_int64("particles", "fnv1a64");
  } catch (const Error&) {
    has_checksum = false;  // written before checksums existed
  }
  if (has_checksum) {
    const auto cnt = f.read_uint64("particles/counter");
    const auto tl = f.read_double("particles/last_collision_time");
    L.modified = particles_checksum(r, v, w, id, cnt, tl) != stored;
    if (L.modified && !(allow_modified && !L.full))
      throw IoError(fmt::format(
          "'{}': the particle data do not match their checksum: the file was changed or damaged "
          "after it was written{}",
          path, L.full ? "" : kEditedHint));
  }
  // a finite state, or nothing (a snapshot made by hand with a NaN position was
  // accepted; the digest protects only files granshock wrote)
  for (const auto& [name, a] :
       {std::pair{"position", &r}, {"velocity", &v}, {"angular_velocity", &w}})
    for (std::size_t k = 0; k < a->size(); ++k)
      if (!std::isfinite((*a)[k]))
        throw IoError(fmt::format(
            "'{}': dataset 'particles/{}', particle {}: expected finite values, found {}", path,
            name, k / 3, (*a)[k]));
  {  // ids name particles in every output: each once, and >= 0 (they are stored unsigned)
    std::vector<std::int64_t> sorted(id);
    std::sort(sorted.begin(), sorted.end());
    if (!sorted.empty() && sorted.front() < 0)
      throw IoError(fmt::format("'{}': dataset 'particles/id': expected ids >= 0, found {}", path,
                                sorted.front()));
    if (const auto d = std::adjacent_find(sorted.begin(), sorted.end()); d != sorted.end())
      throw IoError(
          fmt::format("'{}': dataset 'particles/id': id {} appears more than once", path, *d));
  }
  for (std::size_t i = 0; i < n; ++i) {
    ParticleState p;
    p.r = {r[3 * i], r[3 * i + 1], r[3 * i + 2]};
    p.v = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    p.w = {w[3 * i], w[3 * i + 1], w[3 * i + 2]};
    p.id = static_cast<std::uint64_t>(id[i]);
    L.particles.push_back(p);
  }
  if (!L.full) return L;
  L.images = read_images(f, path, n);
  L.counters = f.read_uint64("particles/counter");
  L.last_coll = f.read_double("particles/last_collision_time");
  auto gi = [&](const char* nm) {
    return static_cast<std::uint64_t>(f.read_attr_int64("engine", nm));
  };
  EngineStats& s = L.stats;
  s.events = gi("events");
  s.pair_collisions = gi("pair_collisions");
  s.wall_collisions = gi("wall_collisions");
  s.cell_crossings = gi("cell_crossings");
  s.stale_events = gi("stale_events");
  s.system_events = gi("system_events");
  s.grazing = gi("grazing");
  s.inserted = gi("inserted");
  s.removed = gi("removed");
  s.virial_on = gi("virial_on") != 0;
  s.virial_collisions = gi("virial_collisions");
  s.virial_after = gi("virial_after");
  s.dissipated = f.read_attr_double("engine", "dissipated");
  s.wall_work = f.read_attr_double("engine", "wall_work");
  s.wrap_correction = f.read_attr_double("engine", "wrap_correction");
  s.inserted_energy = f.read_attr_double("engine", "inserted_energy");
  s.removed_energy = f.read_attr_double("engine", "removed_energy");
  s.virial_sum = f.read_attr_double("engine", "virial_sum");
  s.virial_start_time = f.read_attr_double("engine", "virial_start_time");
  if (f.has_attr("engine", "overlap_seen"))  // checkpoints from before the incremental audit
    s.overlap_seen = f.read_attr_double("engine", "overlap_seen");
  const auto rf = f.read_uint64("engine/removed_face");
  for (std::size_t k = 0; k < 6 && k < rf.size(); ++k) s.removed_face[k] = rf[k];
  if (L.counters.size() != n || L.last_coll.size() != n)
    throw IoError(fmt::format("'{}': {} counters and {} collision times for {} particles", path,
                              L.counters.size(), L.last_coll.size(), n));
  return L;
}

void restore_engine(Engine& e, const LoadedState& L) {
  e.restore(L.counters, L.last_coll, L.stats, &L.images);
}

}  // namespace granshock::md
