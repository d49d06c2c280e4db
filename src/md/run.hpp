// SPDX-License-Identifier: MIT
/// @file The `granshock md` driver: builds the engine from an MdConfig, registers sampling,
/// audits, checkpoints and progress as system events, and writes the run directory
/// (summary.json, thermo.csv, config.effective.toml, snapshot.h5, checkpoint.h5).
/// Tests call `run_md` directly; the app is a thin shell over it.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

#include "md/config.hpp"
#include "md/geometry.hpp"

namespace granshock::md {

struct RunOptions {
  std::filesystem::path out;  ///< run directory (created)
  bool resume = false;        ///< continue from out/checkpoint.h5
  bool quiet = false;         ///< no progress line
};

/// One row of thermo.csv.
struct ThermoRow {
  double time, cpp, T_trans, T_rot, Z_interval, energy, dissipated, balance, overlap;
  double virial, virial_time;  ///< cumulative collisional virial and its accumulation time
};

/// Compressibility factor of the production window and its standard error from block
/// averaging over `blocks` contiguous blocks of thermo rows.
struct ZEstimate {
  double z = 0, stderr_ = 0;
  int blocks = 0;
};
ZEstimate compressibility(const std::vector<ThermoRow>& rows, std::size_t n_particles,
                          int blocks = 10);

/// Translational and rotational granular temperatures about the mean velocity, at the engine's
/// current time: T = m <|v - <v>|^2> / 3, T_rot = I <|w|^2> / 3 [m sigma^2 / tau^2].
struct Temperatures {
  double trans = 0, rot = 0;
  Vec3 mean_v;
};
Temperatures temperatures(const class Engine& e);

/// Run (or resume) and return the summary that was written to out/summary.json.
nlohmann::json run_md(const MdConfig& cfg, const RunOptions& opt);

/// Read thermo.csv written by a run.
std::vector<ThermoRow> read_thermo(const std::filesystem::path& csv);

/// Write a snapshot: particle states at the engine's current time (HDF5, docs/architecture.md,
/// "Files a run writes").
void write_snapshot(const std::filesystem::path& path, const class Engine& engine,
                    const MdConfig& cfg);

}  // namespace granshock::md
