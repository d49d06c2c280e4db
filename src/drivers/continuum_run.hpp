// SPDX-License-Identifier: MIT
/// @file `granshock continuum CONFIG.toml --out DIR`: the 2-D
/// Jenkins-Richman solver on the paper's wedge geometry, run to a steady state (horizontally
/// averaged mass flux constant to a tolerance, 1e-4 by default: the paper's criterion), writing
/// fields.h5 in the MD schema, residuals.csv and summary.json.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>

#include "core/config.hpp"

namespace granshock::wedge {

/// `distributed`: the implicit solver spans all MPI ranks (the `continuum` command under mpirun;
/// every rank calls, rank 0 writes); false: this process alone (sweep points, paper stages).
/// `resume`: continue from out/checkpoint.h5 (written every run.checkpoint_every implicit steps;
/// the config must be the checkpoint's); the result is the uninterrupted run's, bit for bit.
nlohmann::json run_continuum(Config& cfg, const std::filesystem::path& out, bool quiet,
                             bool distributed = false, bool resume = false);

}  // namespace granshock::wedge
