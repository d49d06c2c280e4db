// SPDX-License-Identifier: MIT
#include "core/io.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <csignal>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace granshock {

namespace {
// Fault injection for the kill tests (tests/cli/kill_final_writes.sh): GRANSHOCK_KILL_AFTER =
// NAME[#K] sends this process SIGKILL right after the K-th (default the first) output called NAME
// is committed, so that a test kills a run between two of its final writes exactly. Unset (every
// real run), this is one getenv per process.
void kill_point(const std::filesystem::path& target) {
  static const std::string spec = [] {
    const char* e = std::getenv("GRANSHOCK_KILL_AFTER");
    return std::string(e ? e : "");
  }();
  // GRANSHOCK_COMMIT_LOG = FILE: each committed output's name appended, one a line (the test
  // reads a reference run's sequence of writes from it)
  static const char* log = std::getenv("GRANSHOCK_COMMIT_LOG");
  if (log) std::ofstream(log, std::ios::app) << target.filename().string() << "\n";
  if (spec.empty()) return;
  static int seen = 0;
  const auto hash = spec.find('#');
  const std::string name = spec.substr(0, hash);
  const int k = hash == std::string::npos ? 1 : std::atoi(spec.c_str() + hash + 1);
  if (target.filename() == name && ++seen == k) ::kill(::getpid(), SIGKILL);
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
  kill_point(target_);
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

void write_csv_atomic(const std::filesystem::path& path, const std::string& text) {
  std::size_t pos = 0;
  nlohmann::ordered_json notes = nlohmann::ordered_json::array();
  while (pos < text.size() && text[pos] == '#') {
    const std::size_t end = text.find('\n', pos);
    std::string line =
        text.substr(pos + 1, end == std::string::npos ? std::string::npos : end - pos - 1);
    if (!line.empty() && line[0] == ' ') line.erase(0, 1);
    notes.push_back(line);
    pos = end == std::string::npos ? text.size() : end + 1;
  }
  const std::string table = text.substr(pos);
  const std::string header = table.substr(0, table.find('\n'));
  nlohmann::ordered_json cols = nlohmann::ordered_json::array();
  for (std::size_t a = 0; a <= header.size();) {
    const std::size_t b = std::min(header.find(',', a), header.size());
    cols.push_back(header.substr(a, b - a));
    a = b + 1;
  }
  const nlohmann::ordered_json side = {
      {"table", path.filename().string()}, {"description", notes}, {"columns", cols}};
  write_text_atomic(path, table);
  write_text_atomic(path.string() + ".json", side.dump(2) + "\n");
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("cannot read '{}'", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace granshock
