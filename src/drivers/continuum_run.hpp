// SPDX-License-Identifier: MIT
/// @file `granshock continuum CONFIG.toml --out DIR`: the 2-D
/// Jenkins-Richman solver on the paper's wedge geometry, run to a steady state (horizontally
/// averaged mass flux constant to a tolerance, 1e-4 by default: the paper's criterion), writing
/// fields.h5 in the MD schema, residuals.csv and summary.json.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/config.hpp"

namespace granshock::wedge {

/// `distributed`: the implicit solver spans all MPI ranks (the `continuum` command under mpirun;
/// every rank calls, rank 0 writes); false: this process alone (sweep points, paper stages).
/// `resume`: continue from out/checkpoint.h5 (written every run.checkpoint_every implicit steps;
/// the config must be the checkpoint's); the result is the uninterrupted run's, bit for bit.
/// What run_continuum gives back: summary.json's content (`summary`: Python's dict, a sweep
/// point's row) and, as typed members, what callers read of it (filled in one place,
/// continuum_result: a quantity renamed in the summary fails there, naming it).
struct ContinuumResult {
  nlohmann::ordered_json summary;
  bool ten_moment = false;  ///< continuum.model = "ten_moment"
  std::string state;        ///< steady, not_steady, ...
  bool steady = false;
  std::uint64_t steps = 0;
  int ranks = 1;
  double time_final_s = 0;  ///< [s] of flow (explicit and ten-moment)
  double residual = 0;      ///< the final residual (NaN if none)
  double wall_seconds = 0;
  std::uint64_t realizability_cuts = 0;  ///< ten-moment
  bool implicit = false;                 ///< the implicit path ran
  std::string stop_reason;               ///< implicit
  double residual_relative = 0;          ///< implicit: the residual over the start's
  double cell_updates_per_second = 0;    ///< explicit
  std::uint64_t positivity_fallbacks = 0;
  struct EnergyAudit {
    bool created_energy = false;
    double x_sigma = 0, y_sigma = 0;  ///< where the largest energy per mass is
    double max_specific_energy_m2s2 = 0, max_ratio = 0, supply_m2s2 = 0;
  } energy_audit;  ///< Navier-Stokes only
};
ContinuumResult continuum_result(nlohmann::ordered_json summary);

ContinuumResult run_continuum(Config& cfg, const std::filesystem::path& out, bool quiet,
                              bool distributed = false, bool resume = false);

}  // namespace granshock::wedge
