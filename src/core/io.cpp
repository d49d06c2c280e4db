// SPDX-License-Identifier: MIT
#include "core/io.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace granshock {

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
      throw IoError(
          fmt::format("cannot reopen '{}' to sync it: {}", tmp_.string(), std::strerror(errno)));
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0)
      throw IoError(fmt::format("cannot sync '{}': {}", tmp_.string(), std::strerror(err)));
  }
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
    if (!out)
      throw IoError(fmt::format("error while writing '{}' (disk full?)", ap.tmp().string()));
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
