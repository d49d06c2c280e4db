// SPDX-License-Identifier: MIT
/// @file Atomic output: write to a temporary file beside the target, then rename it into place,
/// so that a killed run never leaves a half-written file.
#pragma once
#include <filesystem>
#include <string>

namespace granshock {

/// Writes `text` to `path` atomically.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

/// Writes a CSV table that every reader opens as it is (`pandas.read_csv(path)`,
/// `numpy.genfromtxt(path, delimiter=",", names=True)`): `text`'s leading `# ...` lines (what
/// the table is, its units) go to a JSON sidecar `PATH.json` ({"table", "description" (those
/// lines), "columns"}), the header row and the data to PATH, both atomically (docs/formats.md).
void write_csv_atomic(const std::filesystem::path& path, const std::string& text);

/// A temporary path next to `target`; `commit()` renames it onto the target. If the object is
/// destroyed without commit, the temporary file is removed.
class AtomicPath {
 public:
  explicit AtomicPath(std::filesystem::path target);
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;
  const std::filesystem::path& tmp() const { return tmp_; }
  std::string str() const { return tmp_.string(); }
  void commit();

 private:
  std::filesystem::path target_, tmp_;
  bool done_ = false;
};

/// Read a whole text file; IoError naming the file if it cannot be read.
std::string read_text(const std::filesystem::path& path);

}  // namespace granshock
