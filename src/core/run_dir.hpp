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
/// - `--force` keeps the old run's outputs (its summary lists them) until the new run finishes;
///   write_summary then removes those the new run did not write again, so that a run of another
///   kind leaves no stale file of the old one beside its own, and a rerun that fails loses nothing.
#pragma once
#include <filesystem>
#include <string>

namespace granshock {

enum class RunDirMode { fresh, resume, force };

/// Claims DIR (creating it) as described above for the life of this object; ConfigError or
/// IoError naming the directory on refusal (nothing is left locked then). What a library caller
/// (the Python module) holds around one run.
class RunDirLock {
 public:
  RunDirLock(const std::filesystem::path& dir, RunDirMode mode);
  ~RunDirLock();
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;
  int removed() const { return removed_; }  ///< stale temporary files removed

 private:
  void claimed(const std::filesystem::path& dir, RunDirMode mode);
  void remember_outputs(const std::filesystem::path& dir);
  int fd_ = -1, removed_ = 0;
};

/// Writes DIR/summary.json (atomically), the mark of a finished run, then removes the outputs of
/// a run that --force replaced which this run's summary does not list (plain names, '*' a
/// wildcard, a CSV's .json sidecar).
void write_summary(const std::filesystem::path& dir, const std::string& json_text);

/// Claims DIR for the rest of this process (the command line's runs); returns the number of
/// stale temporary files removed.
int claim_run_directory(const std::filesystem::path& dir, RunDirMode mode);

/// The resume skeleton every driver shares (md, wedge, DSMC): the checkpoint a `--resume`
/// continues must exist (IoError "COMMAND--resume: 'PATH' does not exist; nothing to resume").
void require_checkpoint(const std::filesystem::path& checkpoint, const std::string& command = {});

/// A resume of a finished run leaves its outputs as they are and says so on stderr (unless
/// quiet): "[granshock] the RUN in DIR is complete (DETAIL); nothing to resume".
void report_complete(bool quiet, const std::string& run, const std::filesystem::path& dir,
                     const std::string& detail = {});

}  // namespace granshock
