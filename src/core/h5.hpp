// SPDX-License-Identifier: MIT
/// @file A thin RAII wrapper over the HDF5 C API: just what granshock's snapshots, checkpoints
/// and fields need. Every error names the file and the dataset.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace granshock::h5 {

/// An open HDF5 file. Writing goes to `path` directly: use core/io.hpp's AtomicPath to write to a
/// temporary file and rename it into place.
/// For the executable only, first thing in main (before any other HDF5 call): HDF5's exit hook
/// is not installed, because it crashes on a file whose last write failed; every
/// file is closed by its owner, checked (`File::close`).
void own_the_exit();

/// Turn off HDF5's printing of its error stack (the HDF5-DIAG lines) for this process: every
/// failing call is checked and reported as one line naming the file (idempotent; File's
/// constructor and the trajectory writer call it, main first thing).
void quiet_errors();

class File {
 public:
  /// truncate_digest: a new file whose first 512 bytes (an HDF5 user block, which HDF5 tools
  /// skip) receive, at close(), an FNV-1a digest of the rest of the file; `verify_digest` checks
  /// it. Used for checkpoints and snapshots: a file changed or damaged after writing is refused.
  /// read_unverified: read without the digest check (a snapshot the user edited on purpose).
  enum class Mode { read, read_unverified, truncate, truncate_digest };
  File(const std::string& path, Mode mode);
  /// IoError naming the file if it carries a digest (truncate_digest) that its bytes do not
  /// match; files without one pass.
  static void verify_digest(const std::string& path);
  /// Closes the file if `close()` was not called; a failure there cannot be reported, so every
  /// writer calls `close()` before it commits the file (AtomicPath).
  ~File();
  /// Flush and close, checked: IoError naming the file if HDF5 cannot write its last buffers
  /// (a full disk, a file-size limit). Afterwards the object holds no file.
  void close();
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  /// Create a group (and parents), e.g. "particles".
  void create_group(const std::string& name);
  /// Deflate level (1-9; 0: none) for the 2-D datasets written from now on (chunked, shuffled).
  void set_compression(int level) { compression_ = level; }
  /// Write a dataset of doubles of shape rows x cols (cols = 1 writes a 1-D dataset).
  void write(const std::string& name, const std::vector<double>& data, std::size_t cols = 1,
             const std::string& unit = "");
  /// Write a dataset of doubles of any shape `dims` (slowest first; their product is data's size).
  void write_shaped(const std::string& name, const std::vector<double>& data,
                    const std::vector<std::size_t>& dims, const std::string& unit = "");
  void write(const std::string& name, const std::vector<std::int64_t>& data);
  void write(const std::string& name, const std::vector<std::uint64_t>& data);
  void attr(const std::string& obj, const std::string& name, const std::string& value);
  void attr(const std::string& obj, const std::string& name, double value);
  void attr(const std::string& obj, const std::string& name, std::int64_t value);

  /// Make the 1-D dataset `name` an HDF5 dimension scale called `dim` (netCDF-4 / xarray read it
  /// as a coordinate), and attach it as dimension `index` of the dataset `to`.
  void make_dimension_scale(const std::string& name, const std::string& dim);
  void attach_dimension_scale(const std::string& to, const std::string& scale, unsigned index);

  bool exists(const std::string& name) const;
  /// The declared dimensions of dataset `name` (slowest first), without reading it: what a reader
  /// sizes its whole content by before the first allocation.
  std::vector<std::size_t> shape(const std::string& name) const;
  /// Whether object `obj` (which must exist) has attribute `name`.
  bool has_attr(const std::string& obj, const std::string& name) const;
  /// Read a dataset; `cols` is checked against its second dimension (1 for 1-D).
  std::vector<double> read_double(const std::string& name, std::size_t cols = 1) const;
  std::vector<std::int64_t> read_int64(const std::string& name) const;
  std::vector<std::uint64_t> read_uint64(const std::string& name) const;
  std::string read_attr_string(const std::string& obj, const std::string& name) const;
  double read_attr_double(const std::string& obj, const std::string& name) const;
  std::int64_t read_attr_int64(const std::string& obj, const std::string& name) const;
  const std::string& path() const { return path_; }

 private:
  hid_t open_dataset(const std::string& name, std::size_t cols, std::size_t* rows) const;
  std::string path_;
  bool digest_ = false;
  int compression_ = 0;
  hid_t id_ = -1;
};

}  // namespace granshock::h5
