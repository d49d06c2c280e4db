// SPDX-License-Identifier: MIT
/// @file Reproducible random streams keyed by (purpose, seed, stream index), after HOOMD's
/// RNGIdentifiers.h: every consumer of randomness has its own purpose id listed here, so adding
/// a consumer never shifts another consumer's numbers.
///
/// Generator: xoshiro256** (Blackman & Vigna 2018), seeded through splitmix64 of the key.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>

namespace granshock {

/// Purpose ids. Append only: never renumber.
enum class RngPurpose : std::uint64_t {
  initial_positions = 1,
  initial_velocities = 2,
  initial_angular_velocities = 3,
  inflow = 4,
  camera_noise = 5,
  bootstrap = 6,
  effective_restitution = 7,
  dsmc_collisions = 8,
  dsmc_inflow = 9,
};

class Rng {
 public:
  Rng(RngPurpose purpose, std::uint64_t seed, std::uint64_t stream = 0) {
    std::uint64_t k = splitmix(static_cast<std::uint64_t>(purpose) * 0x9E3779B97F4A7C15ULL ^
                               splitmix(seed) ^ splitmix(stream + 0x632BE59BD9B4E019ULL));
    for (auto& w : s_) {
      k += 0x9E3779B97F4A7C15ULL;
      w = splitmix(k);
    }
  }
  /// Next 64 random bits.
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box-Muller, both branches used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0.0;
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

 public:
  /// The seed of replica `k` of a run with seed `seed`: a splitmix64 hash of both,
  /// kept to 62 bits so that it is a valid TOML integer. Replica streams are therefore
  /// independent xoshiro streams (different keys), not overlapping sub-sequences.
  static std::uint64_t replica_seed(std::uint64_t seed, std::uint64_t k) {
    return splitmix(splitmix(seed) ^ splitmix(k + 0x5851F42D4C957F2DULL)) >> 2;
  }

 private:
  static std::uint64_t splitmix(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace granshock
