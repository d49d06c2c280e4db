// SPDX-License-Identifier: MIT
/// @file Linking features across frames into tracks with a predictor. These particles move many
/// pixels per frame (about 10 px at 12 px per sigma and 1 m/s, 1 ms apart), so each feature is
/// looked for where it is predicted to be: its own last displacement when it has one, else the
/// local mean displacement of the features linked nearby in the last few frames (a coarse flow
/// grid, older links weighted down by half per frame; the frame's mean flow where too few).
/// Candidate pairs within the search radius are accepted in order of distance, each feature used
/// once. The very first displacement is the peak of the histogram of all short displacement vectors
/// (PIV).
#pragma once
#include <cstdint>
#include <vector>

#include "track/detect.hpp"

namespace granshock::track {

struct LinkParams {
  double search_radius = 6.0;  ///< around the predicted position [px]
  double flow_cell = 64.0;     ///< cell of the mean-flow predictor [px]
  double first_radius = 0.0;   ///< search radius without any prediction [px]; 0: 3 x search_radius
};

struct LinkStats {
  std::uint64_t links = 0, tracks = 0, predicted_by_track = 0, predicted_by_flow = 0,
                second_chance = 0;
};

/// ids[k][i]: the track id of feature i of frame k (ids count from 0 in order of appearance).
std::vector<std::vector<std::int64_t>> link(const std::vector<std::vector<Feature>>& frames,
                                            const LinkParams& p, LinkStats* stats = nullptr);

}  // namespace granshock::track
