// SPDX-License-Identifier: MIT
#include "core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace granshock {

Progress::Progress(bool enabled, double delay_s, double period_s)
    : enabled_(enabled),
      delay_(delay_s),
      period_(period_s),
      start_(std::chrono::steady_clock::now()) {}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(double fraction, const std::string& text, double fraction_at_start) {
  if (!enabled_) return;
  const double t = elapsed();
  if (t < delay_ || t - last_ < period_) return;
  last_ = t;
  std::string eta = "ETA ?";
  const double done = fraction - std::max(fraction_at_start, 0.0);  // by this process
  if (done > 1e-9 && fraction <= 1.0) eta = fmt::format("ETA {:.0f} s", t * (1 - fraction) / done);
  const bool tty = ::isatty(2);
  fmt::print(stderr, "{}[granshock] {:5.1f}% {} | {:.0f} s elapsed, {}{}", tty ? "\r" : "",
             fraction >= 0 ? 100 * fraction : 0.0, text, t, eta, tty ? "  " : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void Progress::update_eta(const std::string& text, double eta_s) {
  if (!enabled_) return;
  const double t = elapsed();
  if (t < delay_ || t - last_ < period_) return;
  last_ = t;
  const bool tty = ::isatty(2);
  fmt::print(stderr, "{}[granshock] {} | {:.0f} s elapsed, {}{}", tty ? "\r" : "", text, t,
             eta_s >= 0 ? fmt::format("ETA {:.0f} s", eta_s) : std::string("ETA ?"),
             tty ? "  " : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void Progress::finish() {
  if (enabled_ && printed_ && ::isatty(2)) fmt::print(stderr, "\n");
}

}  // namespace granshock
