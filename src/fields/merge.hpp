// SPDX-License-Identifier: MIT
/// @file Exact merging of time-averaged fields: every MD fields.h5 keeps the raw sums
/// it was made from (group `raw`: counts and raw moments per block, samples and sampled time per
/// block, the solid mask and the finalize parameters). Merging K files adds sums, never averages:
/// the merged accumulator has one block per input (block k = all of input k's blocks), so the
/// standard errors of the merged fields come from the spread between the inputs (replicas).
#pragma once
#include <string>
#include <vector>

#include "fields/accumulator.hpp"

namespace granshock::fields {

struct RawFields {
  Accumulator acc{Grid2D{}, 1};
  FinalizeParams params;
  std::vector<double> solid;  ///< 1 inside obstacles, per bin
  std::string config, source, path;
  std::string lacks;  ///< comma-separated fields the source could not measure (tracks: no v_z);
                      ///< dropped on merging
  double window_s = 0, samples = 0;
};

/// Read the raw sums of a fields.h5; IoError naming the file if it has none (fields written by
/// the continuum solver or by tracks of an old version) or they are inconsistent.
RawFields read_raw(const std::string& path);

/// One block per input, summed from the input's blocks. IoError naming the first input that does
/// not match the first one's grid or finalize parameters, or that holds exactly the samples of an
/// earlier one (the standard errors come from the spread between independent inputs).
Accumulator merge_by_input(const std::vector<RawFields>& inputs);

/// Finalize `acc` with the parameters and solid mask of `like`, and write fields.h5 (+ .xdmf)
/// holding the merged raw sums, with attributes naming the inputs; `window_s` is the total
/// averaging window of the inputs (the sum of theirs).
void write_merged(const std::string& h5_path, const Accumulator& acc, const RawFields& like,
                  const std::vector<std::string>& sources, double window_s);

}  // namespace granshock::fields
