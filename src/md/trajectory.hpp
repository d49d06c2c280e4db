// SPDX-License-Identifier: MIT
/// @file Trajectories in H5MD 1.1 (P. de Buyl, P. H. Colberg & F. Höfling, Comput. Phys. Commun.
/// 185, 1546 (2014); the specification at nongnu.org/h5md, version 1.1), the HDF5 layout that
/// OVITO, MDAnalysis and VMD read. One file per run, `trajectory.h5`:
///
///     h5md                      +-- version = [1, 1]; author (name), creator (name, version)
///     particles/all/box         +-- dimension = 3, boundary = periodic | none per axis,
///                               +-- granshock_origin [3] (lo)
///     particles/all/box/edges   \-- step, time (links to position's), value [T][3][3] (diagonal
///                                   hi - lo: the box vectors as rows)
///     particles/all/position    \-- step [T], time [T], value [T][N][3]   (sigma)
///     particles/all/velocity    \-- step, time (hard links to position's), value [T][N][3]
///     particles/all/angular_velocity  the same, [T][N][3] (granshock's own element)
///     particles/all/id          \-- step, time, value [T][N] (int64, fill value -1)
///     parameters                +-- config (TOML), sigma_m, tau_s, mass_kg, time_unit
///
/// Rows are the particles present at each frame, in id order; N grows when more particles are
/// present than before (the wedge's inflow), and the rows beyond a frame's count hold the fill
/// values (id -1, NaN vectors), as H5MD prescribes for a varying particle number. `step` is the
/// frame's index on the grid t = step x interval (strictly increasing); `time` is in tau. Each
/// value's `granshock_unit` attribute (fixed-length ASCII, the H5MD units grammar) names the
/// reduced unit: "sigma", "tau", "sigma tau-1", "tau-1"; /parameters gives them in SI. H5MD's
/// own `unit` is left out: it belongs to the SI units module, and a reader that cannot translate
/// it refuses the file. MDAnalysis reads it with `convert_units=False`. The file is
/// an append log: each frame is flushed when written, a resumed run cuts it back to the frames
/// its checkpoint recorded and continues.
#pragma once
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace granshock::md {

class Engine;

struct TrajectoryMeta {
  std::string creator_version;  ///< granshock's version
  std::string config;           ///< the effective config (TOML), stored in /parameters
  double sigma_m = 0, tau_s = 0, mass_kg = 0;  ///< the reduced units in SI (0: not set)
  double interval = 0;                         ///< between frames [tau]
};

/// The fixed box of a trajectory: lower and upper corner [sigma], periodic axes.
struct TrajectoryBox {
  Vec3 lo, hi;
  std::array<bool, 3> periodic{};
};

class TrajectoryWriter {
 public:
  /// A new file (keep_frames < 0) or `path` continued after its first keep_frames frames (a
  /// resume: IoError naming the file if it is missing, unreadable or shorter). `count`: the
  /// particles expected in a frame (the initial width of the arrays).
  TrajectoryWriter(const std::filesystem::path& path, const TrajectoryBox& box, std::size_t count,
                   const TrajectoryMeta& meta, std::int64_t keep_frames = -1);
  /// The MD engine's box and particle count.
  TrajectoryWriter(const std::filesystem::path& path, const Engine& e, const TrajectoryMeta& meta,
                   std::int64_t keep_frames = -1);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  /// One frame of every active particle at e.time(), then a flush.
  void append(const Engine& e, std::int64_t step);
  /// One frame of the given particles (any order; written in id order) at time `t` [tau] (the
  /// DSMC's, whose state exists at its steps only), then a flush.
  /// `images`: each particle's periodic image counts (H5MD's `image`; null: none, written 0).
  void append(double t, std::int64_t step, const std::vector<std::uint64_t>& ids,
              const std::vector<Vec3>& r, const std::vector<Vec3>& v, const std::vector<Vec3>& w,
              const std::vector<std::array<std::int32_t, 3>>* images = nullptr);
  std::int64_t frames() const { return frames_; }
  /// Flush and close, checked (IoError naming the file).
  void close();

 private:
  void reopen(const TrajectoryMeta& meta, std::int64_t keep_frames);
  void create(const TrajectoryBox& box, std::size_t count, const TrajectoryMeta& meta);
  void write_h5md_group(const TrajectoryMeta& meta);
  void write_parameters(const TrajectoryMeta& meta);
  void write_box(hid_t all, const TrajectoryBox& box);
  void create_elements(hid_t all, std::size_t count);
  void open_elements();
  void widen(std::int64_t width);
  void require_room_for_frame(std::size_t width);
  void release() noexcept;

  std::string path_;
  hid_t file_ = -1, step_ = -1, time_ = -1, pos_ = -1, vel_ = -1, spin_ = -1, id_ = -1, edges_ = -1;
  hid_t image_ = -1;  ///< particles/all/image/value; -1 in a file written before it existed
  std::array<double, 3> box_edges_{0, 0, 0};  ///< hi - lo, written with every frame
  std::int64_t frames_ = 0, width_ = 0;
};

/// The frame count (at most 1e5 over `duration` tau) and the free disk under `dir` a trajectory
/// of `count` particles at `interval` tau needs: ConfigError naming `key` when over.
void check_trajectory_budget(double duration, double interval, std::size_t count,
                             const std::filesystem::path& dir, const char* key);

/// The trajectory of a run: checks the frame count (at most 1e5 over `duration` tau) and the free
/// disk under `dir` (ConfigError naming `key`), opens `dir`/trajectory.h5 (new, or continued at
/// `frames` after a resume) and registers a system event on `e` writing a frame at each
/// t = step x meta.interval from `next_step` on (-1: the first grid time at or after e.time()).
/// `frames` and `next_step` are the caller's checkpointed counters, kept up to date.
std::unique_ptr<TrajectoryWriter> attach_trajectory(Engine& e, const std::filesystem::path& dir,
                                                    const TrajectoryMeta& meta, double duration,
                                                    bool resume, std::int64_t& frames,
                                                    std::int64_t& next_step, const char* key);

/// One frame read back: the particles present, in id order.
struct TrajectoryFrame {
  double time = 0;
  std::int64_t step = 0;
  std::vector<std::int64_t> id;
  std::vector<Vec3> r, v, w;
};

/// The number of frames of a trajectory file (IoError naming it if it is not one).
std::int64_t trajectory_frames(const std::filesystem::path& path);
/// Frame k (0-based) of a trajectory file.
TrajectoryFrame read_trajectory_frame(const std::filesystem::path& path, std::int64_t k);

}  // namespace granshock::md
