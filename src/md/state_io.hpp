// SPDX-License-Identifier: MIT
/// @file Engine state in HDF5: particles (positions, velocities, angular velocities, ids,
/// collision counters, TC memory) and the engine totals, shared by every checkpointing driver.
/// A checkpoint restored with `restore_engine` continues bitwise identically
/// (docs/architecture.md).
#pragma once
#include <vector>

#include "core/h5.hpp"
#include "md/engine.hpp"

namespace granshock::md {

void write_particles(h5::File& f, const Engine& e);
void write_engine_stats(h5::File& f, const EngineStats& s);

struct LoadedState {
  std::vector<ParticleState> particles;
  std::vector<std::uint64_t> counters;
  std::vector<double> last_coll;
  double time = 0;
  EngineStats stats;
  bool full = false;  ///< a checkpoint (true) or a plain snapshot
};
/// Reads a snapshot or checkpoint; IoError naming the file and dataset on any mismatch.
LoadedState read_state(const h5::File& f, bool need_checkpoint);
/// After constructing the engine from `L.particles` at `L.time`: restore counters and totals.
void restore_engine(Engine& e, const LoadedState& L);

}  // namespace granshock::md
