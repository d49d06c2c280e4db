// SPDX-License-Identifier: MIT
#include "core/run_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/io.hpp"

namespace granshock {

RunDirLock::RunDirLock(const std::filesystem::path& dir, RunDirMode mode) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) throw ConfigError("--out: expected a directory, found an empty path");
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
  if (mode == RunDirMode::force) {
    remember_outputs(dir);
    fs::remove(summary);
  }
  // temporary files of killed runs: nobody else writes here while the lock is held
  static const std::regex tmp_name(R"(.*\.tmp\.[0-9]+)");
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), tmp_name)) {
      fs::remove(e.path());
      ++removed_;
    }
}

namespace {

constexpr const char* kPrevious = ".granshock.previous";  // the replaced run's outputs, one a line

// the outputs a summary lists that are plain names in its directory ('*' a wildcard), with a
// CSV's .json sidecar
std::vector<std::string> listed_outputs(const nlohmann::json& summary) {
  std::vector<std::string> names;
  if (!summary.is_object() || !summary.contains("outputs") || !summary["outputs"].is_array())
    return names;
  for (const auto& o : summary["outputs"]) {
    if (!o.is_string()) continue;
    const std::string n = o.get<std::string>();
    if (n.empty() || n.find('/') != std::string::npos || n == "." || n == "..") continue;
    names.push_back(n);
    if (n.size() > 4 && n.substr(n.size() - 4) == ".csv") names.push_back(n + ".json");
  }
  return names;
}

std::regex pattern_of(const std::string& name) {
  std::string re;
  for (const char ch : name) {
    if (ch == '*')
      re += "[^/]*";
    else if (std::strchr(".^$|()[]{}+?\\", ch))
      re += std::string{'\\', ch};
    else
      re += ch;
  }
  return std::regex(re);
}

}  // namespace

void RunDirLock::remember_outputs(const std::filesystem::path& dir) {
  // --force: the old run's outputs are kept until the new run finishes (a rerun that fails
  // leaves them as they were), then those the new run did not write again are removed by
  // write_summary. The list survives a killed rerun (a later --force adds to it).
  namespace fs = std::filesystem;
  nlohmann::json old;
  try {
    std::ifstream in(dir / "summary.json");
    old = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return;  // an unreadable summary lists nothing
  }
  std::string text = fs::exists(dir / kPrevious) ? read_text(dir / kPrevious) : std::string();
  for (const auto& n : listed_outputs(old)) text += n + "\n";
  write_text_atomic(dir / kPrevious, text);
}

void write_summary(const std::filesystem::path& dir, const std::string& json_text) {
  namespace fs = std::filesystem;
  write_text_atomic(dir / "summary.json", json_text);
  if (!fs::exists(dir / kPrevious)) return;
  std::vector<std::regex> now;
  for (const auto& n : listed_outputs(nlohmann::json::parse(json_text, nullptr, false)))
    now.push_back(pattern_of(n));
  std::vector<std::regex> old;
  std::istringstream in(read_text(dir / kPrevious));
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) old.push_back(pattern_of(line));
  auto any = [](const std::vector<std::regex>& rs, const std::string& n) {
    return std::any_of(rs.begin(), rs.end(),
                       [&](const std::regex& r) { return std::regex_match(n, r); });
  };
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n != "summary.json" && any(old, n) && !any(now, n))
      fs::remove(e.path());
  }
  fs::remove(dir / kPrevious);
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
