// SPDX-License-Identifier: MIT
/// @file A progress line on stderr for long runs: starts printing only after a few seconds of
/// wall time, then at most every `period` seconds.
#pragma once
#include <chrono>
#include <string>

namespace granshock {

class Progress {
 public:
  explicit Progress(bool enabled, double delay_s = 3.0, double period_s = 2.0);
  /// `fraction` in [0, 1] of the whole run (negative if unknown); `text` describes the state.
  /// `fraction_at_start`: the fraction done when this process began (a resumed run), so that
  /// the ETA extrapolates this process's own rate, not the whole run's over this process's time.
  void update(double fraction, const std::string& text, double fraction_at_start = 0.0);
  /// The same with an ETA of the caller's own (seconds; negative: unknown), e.g. from a
  /// residual's trend, where the fraction done is not known.
  void update_eta(const std::string& text, double eta_s);
  void finish();
  double elapsed() const;

 private:
  bool enabled_, printed_ = false;
  double delay_, period_, last_ = -1e300;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace granshock
