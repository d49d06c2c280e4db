// SPDX-License-Identifier: MIT
#include "core/io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <fcntl.h>
#include <hdf5.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace granshock {

namespace {
bool h5_readable(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) return false;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  return H5Fclose(f) >= 0;
}
}  // namespace

AtomicPath::AtomicPath(std::filesystem::path target) : target_(std::move(target)) {
  tmp_ = target_;
  tmp_ += fmt::format(".tmp.{}", static_cast<long>(::getpid()));
}

AtomicPath::~AtomicPath() {
  if (!done_) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicPath::commit() {
  // the bytes must be on disk before the name points at them: fsync, checked
  {
    const int fd = ::open(tmp_.c_str(), O_RDONLY);
    if (fd < 0)
      throw IoError(fmt::format("cannot reopen '{}' to sync it: {}", tmp_.string(), std::strerror(errno)));
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0) throw IoError(fmt::format("cannot sync '{}': {}", tmp_.string(), std::strerror(err)));
  }
  // an HDF5 file is checked by opening it: a file whose last writes failed (truncated) is refused
  if (target_.extension() == ".h5" && !h5_readable(tmp_.string()))
    throw IoError(fmt::format("'{}' is not a readable HDF5 file after writing (disk full?); '{}' was left as it was",
                              tmp_.string(), target_.string()));
  std::error_code ec;
  std::filesystem::rename(tmp_, target_, ec);
  if (ec)
    throw IoError(fmt::format("cannot rename '{}' to '{}': {}", tmp_.string(), target_.string(),
                              ec.message()));
  done_ = true;
}

void write_text_atomic(const std::filesystem::path& path, const std::string& text) {
  AtomicPath ap(path);
  {
    std::ofstream out(ap.tmp(), std::ios::binary);
    if (!out) throw IoError(fmt::format("cannot write '{}'", ap.tmp().string()));
    out << text;
    out.flush();
    out.close();
    if (!out) throw IoError(fmt::format("error while writing '{}' (disk full?)", ap.tmp().string()));
  }
  ap.commit();
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("cannot read '{}'", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace granshock
