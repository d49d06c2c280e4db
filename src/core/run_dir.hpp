// SPDX-License-Identifier: MIT
/// @file The run-directory contract: one run writes into a directory at
/// a time, a finished run is not overwritten by accident, and a killed run leaves no temporary
/// files behind for the next one.
///
/// - Lock: `DIR/.granshock.lock`, an flock held for the life of the process (the kernel
///   releases it when the process ends, kill -9 included); a second run into a locked directory
///   is refused naming the pid that holds it.
/// - Manifest: `summary.json` is written last and marks a run complete. A new run into a
///   directory that has one is refused unless `--force`; with `--force` it is removed before
///   anything else is written, so that a killed rerun never leaves the old summary beside the
///   new config.
/// - Clean start: temporary files (`*.tmp.<pid>`) left by killed runs are removed once the
///   lock is held.
#pragma once
#include <filesystem>

namespace granshock {

enum class RunDirMode { fresh, resume, force };

/// Claims DIR for this process (creating it) as described above; ConfigError or IoError naming
/// the directory on refusal. Returns the number of stale temporary files removed.
int claim_run_directory(const std::filesystem::path& dir, RunDirMode mode);

}  // namespace granshock
