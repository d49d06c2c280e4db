// SPDX-License-Identifier: MIT
/// @file Macro benchmark of the EDMD engine (a benchmark, not a test: nothing here asserts a
/// timing). Workloads: elastic smooth, inelastic (e = 0.97) and rough Walton spheres
/// (e = 0.97, mu = 0.15, beta0 = 0.35) in periodic boxes at packing 0.05 and 0.2 with
/// N = 10976 (4*14^3) and 97556 (4*29^3), equilibrated for 5 collisions per particle before
/// timing; plus rough spheres under gravity between walls. Reports pair collisions per second,
/// all events per second, ns per collision and the engine's resident bytes per particle.
/// Run: ./build/bench/md_throughput --benchmark_repetitions=5
/// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <fstream>
#include <numbers>
#include <unistd.h>

#include "md/engine.hpp"
#include "md/init.hpp"

using namespace granshock;
using namespace granshock::md;

namespace {

double resident_bytes() {
  std::ifstream f("/proc/self/statm");
  double pages_total = 0, pages_res = 0;
  f >> pages_total >> pages_res;
  return pages_res * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

enum Kind { elastic = 0, inelastic = 1, rough = 2, rough_gravity_walls = 3 };

void BM_md(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const double phi = state.range(1) / 100.0;
  const auto kind = static_cast<Kind>(state.range(2));
  const int N = 4 * k * k * k;
  const double L = std::cbrt(N * std::numbers::pi / (6.0 * phi));
  SystemSpec sp;
  sp.box_hi = {L, L, L};
  sp.sort_interval = static_cast<std::uint64_t>(state.range(3) * N / 2);
  if (kind == inelastic) sp.pair_law = {0.97, 0.0, -1.0, grains::RestitutionLaw::constant, 1.0};
  if (kind >= rough) sp.pair_law = {0.97, 0.15, 0.35, grains::RestitutionLaw::constant, 1.0};
  if (kind == rough_gravity_walls) {
    sp.periodic = {true, true, false};
    sp.gravity = {0, 0, -0.05};
    sp.obstacles = {PlaneWall{"floor", {0, 0, 1}, 0.0, {}, sp.pair_law},
                    PlaneWall{"lid", {0, 0, -1}, -L, {}, sp.pair_law}};
  }
  std::vector<ParticleState> ps = fcc_lattice(k, L);
  maxwellian(ps, 1.0, kind >= rough ? 1.0 : 0.0, 1.0, 0.1, 12345);
  const double rss0 = resident_bytes();
  Engine e(sp, ps);
  const double rss_bytes = (resident_bytes() - rss0) / N;  // resident growth (allocator-dependent)
  const double bytes = static_cast<double>(e.memory_bytes()) / N;  // the engine's arrays
  ps.clear();
  ps.shrink_to_fit();
  e.set_collision_limit(static_cast<std::uint64_t>(2.5 * N));  // equilibrate: 5 per particle
  e.run_until(kNever);
  std::uint64_t coll = 0, events = 0;
  for (auto _ : state) {
    const auto c0 = e.stats().pair_collisions;
    const auto e0 = e.stats().events + e.stats().stale_events;
    e.set_collision_limit(c0 + static_cast<std::uint64_t>(10.0 * N));  // 20 per particle
    e.run_until(kNever);
    coll += e.stats().pair_collisions - c0;
    events += e.stats().events + e.stats().stale_events - e0;
  }
  state.counters["collisions_per_s"] =
      benchmark::Counter(static_cast<double>(coll), benchmark::Counter::kIsRate);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(events), benchmark::Counter::kIsRate);
  state.counters["ns_per_collision"] = benchmark::Counter(
      static_cast<double>(coll) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_particle"] = bytes;
  state.counters["rss_bytes_per_particle"] = rss_bytes;
  state.counters["N"] = N;
}

}  // namespace

// args: k (N = 4 k^3), 100 * packing fraction, kind, spatial sort every this many collisions
// per particle (0 = never)
BENCHMARK(BM_md)
    ->ArgNames({"k", "phi%", "kind", "sort"})
    ->ArgsProduct({{14, 29}, {5, 20}, {elastic, inelastic, rough}, {0}})
    ->Args({29, 20, elastic, 10})
    ->Args({29, 5, elastic, 10})
    ->Args({14, 5, rough_gravity_walls, 10})
    ->Args({14, 20, rough_gravity_walls, 10})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

BENCHMARK_MAIN();
