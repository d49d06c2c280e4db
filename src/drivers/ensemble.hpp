// SPDX-License-Identifier: MIT
/// @file Beyond one machine: K replicas of a wedge run with exactly merged fields,
/// and parameter sweeps with dynamic load balancing, on Open MPI ranks when launched through
/// mpirun/srun and serially otherwise. Output directories must be on a filesystem all ranks see.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace granshock::wedge {

struct EnsembleOptions {
  std::string config;             ///< TOML config path
  std::vector<std::string> sets;  ///< --set overrides applied to every replica / point
  std::filesystem::path out;
  bool quiet = false, resume = false;
};

/// What `md --replicas` gives back (the headline of summary.json, which also lists every
/// replica's run). Only rank 0 holds it (`root`).
struct ReplicasResult {
  bool root = false;
  int replicas = 0, ranks = 1;
  double wall_seconds = 0;
  /// mean and standard error between the replicas of each number of their summaries
  struct Stat {
    double mean = 0, stderr_ = 0;
    std::size_t n = 0;
  };
  std::map<std::string, Stat> between_replicas;
};
/// What `sweep` gives back (the counts of sweep.json, which also lists every point's results).
/// Only rank 0 holds it (`root`).
struct SweepResult {
  bool root = false;
  std::int64_t points = 0;
  int done = 0, failed = 0, lost = 0, ranks = 1;
  double wall_seconds = 0;
};

/// `granshock md CONFIG --replicas K`: replica k (k = rank, rank + size, ...) runs with seed
/// Rng::replica_seed(run.seed, k) into out/replica-k/; the per-replica raw sums, one block per
/// replica, are reduced (MPI_Reduce, sum) to rank 0, which writes out/fields.h5 (+ .xdmf) and
/// out/summary.json.
ReplicasResult run_replicas(const EnsembleOptions& opt, int replicas);

/// `granshock sweep CONFIG --param key=v1,v2 ...`: the Cartesian product of the params, one
/// directory per point (out/point-NNN/ with point.json and status.json), taken by the ranks from
/// a shared counter as each finishes one (dynamic load balancing). A point that fails is recorded
/// with its error and the sweep goes on; --resume skips finished points and reruns lost (started,
/// never finished) and failed ones. Rank 0 writes out/sweep.json and out/sweep.csv.
SweepResult run_sweep(const EnsembleOptions& opt, const std::vector<std::string>& params);

/// The points of a sweep: each param "key=v1,v2,..." gives one axis; the product in order, the
/// last param varying fastest. ConfigError for a malformed param, a key also given in `sets`
/// (the --set would be dropped at every point), or more than kMaxSweepPoints points.
inline constexpr std::int64_t kMaxSweepPoints = 10000;
std::vector<std::vector<std::string>> sweep_points(const std::vector<std::string>& params,
                                                   const std::vector<std::string>& sets = {});

}  // namespace granshock::wedge
