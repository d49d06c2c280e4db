// SPDX-License-Identifier: MIT
/// @file Engine state in HDF5: particles (positions, velocities, angular velocities, ids,
/// collision counters, TC memory) and the engine totals, shared by every checkpointing driver.
/// A checkpoint restored with `restore_engine` continues bitwise identically
/// (docs/architecture.md).
#pragma once
#include <array>
#include <cstdint>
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
  bool full = false;                                ///< a checkpoint (true) or a plain snapshot
  std::vector<std::array<std::int32_t, 3>> images;  ///< a checkpoint's periodic image counts
  bool modified = false;  ///< a snapshot read with allow_modified whose checksum did not match
};
/// Reads a snapshot or checkpoint; IoError naming the file and dataset on any mismatch.
LoadedState read_state(const h5::File& f, bool need_checkpoint, bool allow_modified = false);
/// A snapshot (or checkpoint) as a starting state: read_state with the file's digest checked,
/// a mismatch refused naming initial.allow_modified; with `allow_modified` (a snapshot edited on
/// purpose, e.g. with h5py) the digest and the particle checksum are skipped and a note on
/// stderr says the file was changed.
LoadedState load_snapshot(const std::string& path, bool allow_modified);
/// After constructing the engine from `L.particles` at `L.time`: restore counters and totals.
void restore_engine(Engine& e, const LoadedState& L);

}  // namespace granshock::md
