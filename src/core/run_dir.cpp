// SPDX-License-Identifier: MIT
#include "core/run_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <regex>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace granshock {

RunDirLock::RunDirLock(const std::filesystem::path& dir, RunDirMode mode) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw IoError(fmt::format("--out '{}' is a file, not a directory", dir.string()));
  fs::create_directories(dir);
  const fs::path lock = dir / ".granshock.lock";
  // the descriptor stays open (and the lock held) while this object lives
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw IoError(fmt::format("cannot create '{}': {}", lock.string(), std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {0};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    throw ConfigError(fmt::format(
        "another granshock run (pid {}) is writing into '{}'; wait for it or choose another "
        "--out",
        n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "?", dir.string()));
  }
  fd_ = fd;
  try {
    claimed(dir, mode);
  } catch (...) {
    ::close(fd_);  // a refused directory is not left locked (a Python session goes on)
    fd_ = -1;
    throw;
  }
}

void RunDirLock::claimed(const std::filesystem::path& dir, RunDirMode mode) {
  namespace fs = std::filesystem;
  const int fd = fd_;
  const fs::path lock = dir / ".granshock.lock";
  const std::string pid = std::to_string(static_cast<long>(::getpid()));
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    throw IoError(fmt::format("cannot write '{}': {}", lock.string(), std::strerror(errno)));
  const fs::path summary = dir / "summary.json";
  if (mode == RunDirMode::fresh && fs::exists(summary))
    throw ConfigError(fmt::format(
        "'{}' holds a finished run (summary.json); give --force to replace it, --resume to "
        "continue it, or another --out",
        dir.string()));
  if (mode == RunDirMode::force) fs::remove(summary);
  // temporary files of killed runs: nobody else writes here while the lock is held
  static const std::regex tmp_name(R"(.*\.tmp\.[0-9]+)");
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), tmp_name)) {
      fs::remove(e.path());
      ++removed_;
    }
}

RunDirLock::~RunDirLock() {
  if (fd_ >= 0) ::close(fd_);
}

int claim_run_directory(const std::filesystem::path& dir, RunDirMode mode) {
  // the command line's claims: held until the process ends (the kernel releases them then,
  // kill -9 included)
  static std::vector<std::unique_ptr<RunDirLock>> held;
  held.push_back(std::make_unique<RunDirLock>(dir, mode));
  return held.back()->removed();
}

void require_checkpoint(const std::filesystem::path& checkpoint, const std::string& command) {
  if (!std::filesystem::exists(checkpoint))
    throw IoError(fmt::format("{}--resume: '{}' does not exist; nothing to resume",
                              command.empty() ? "" : command + " ", checkpoint.string()));
}

void report_complete(bool quiet, const std::string& run, const std::filesystem::path& dir,
                     const std::string& detail) {
  if (quiet) return;
  fmt::print(stderr, "[granshock] the {} in {} is complete{}; nothing to resume\n", run,
             dir.string(), detail.empty() ? "" : " (" + detail + ")");
}

}  // namespace granshock
