// SPDX-License-Identifier: MIT
/// @file Linking features across frames into tracks with a predictor. These particles move many
/// pixels per frame (about 10 px at 12 px per sigma and 1 m/s, 1 ms apart), so each feature is
/// looked for where it is predicted to be: its own last displacement, or the local mean
/// displacement of the features linked nearby in the last few frames (a coarse flow grid, older
/// links weighted down by half per frame; the frame's mean flow where too few) once that has
/// predicted the track better on average over its links (diffusing particles), or where the
/// feature has no displacement of its own yet.
/// Each feature of the later frame is used once. Candidate pairs within the search radius form
/// subnetworks (connected groups of features that compete for the same candidates); in each, the
/// links are chosen to minimise the sum of squared distances from the predictions, a feature left
/// unlinked costing its search radius squared (trackpy's criterion, Crocker & Grier 1996), solved
/// exactly as an assignment problem (Kuhn-Munkres with a dummy column per feature; Munkres, J. Soc.
/// Indust. Appl. Math. 5, 32, 1957). `strategy = greedy` accepts pairs in order of distance
/// instead, which can break two tracks where one wrong early pair takes another's partner. The
/// very first displacement is the peak of the histogram of all short displacement vectors
/// (PIV).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "track/detect.hpp"

namespace granshock::track {

struct LinkParams {
  enum class Strategy { optimal, greedy };
  double search_radius = 6.0;  ///< around the predicted position [px]
  double flow_cell = 64.0;     ///< cell of the mean-flow predictor [px]
  double first_radius = 0.0;   ///< search radius without any prediction [px]; 0: 3 x search_radius
  Strategy strategy = Strategy::optimal;
  /// gap closing (trackpy's `memory`): a track unseen for up to this many frames may take a
  /// feature that is still free after the frame's own links, near where the local mean flow (or
  /// its own last step) puts it after the gap; 0: none
  int memory = 0;
  /// false: no predictor, each feature looked for within search_radius of where it was (trackpy's
  /// default linking; no flow seeding, no second chance)
  bool predict = true;
  /// subnetworks with more features than this are linked greedily (the exact solution costs
  /// O(n^3)); counted in LinkStats::oversized_subnets
  int max_subnet = 400;
};

/// "optimal" or "greedy" (a ConfigError naming `key` otherwise), and back.
LinkParams::Strategy parse_strategy(const std::string& text, const std::string& key);
const char* strategy_name(LinkParams::Strategy s);

struct LinkStats {
  std::uint64_t links = 0, tracks = 0, predicted_by_track = 0, predicted_by_flow = 0,
                second_chance = 0;
  std::uint64_t subnets = 0;            ///< groups of two or more features solved jointly
  std::uint64_t oversized_subnets = 0;  ///< groups above max_subnet, linked greedily
  std::uint64_t gaps_closed = 0;        ///< links across missing frames (memory)
};

/// ids[k][i]: the track id of feature i of frame k (ids count from 0 in order of appearance).
std::vector<std::vector<std::int64_t>> link(const std::vector<std::vector<Feature>>& frames,
                                            const LinkParams& p, LinkStats* stats = nullptr);

}  // namespace granshock::track
