// SPDX-License-Identifier: MIT
/// @file Exception types. Setup and I/O errors are exceptions whose message names the key or
/// file, what was expected and what was found; the app prints them and exits non-zero.
#pragma once
#include <stdexcept>
#include <string>

namespace granshock {

/// Base of every error granshock reports to a user.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A config key is unknown, missing, of the wrong type or out of range.
struct ConfigError : Error {
  using Error::Error;
};
/// A file cannot be read or written, or its contents are not what was expected.
struct IoError : Error {
  using Error::Error;
};
/// The simulation reached an impossible state (non-finite event time, overlap beyond tolerance,
/// a diverged or stalled solve): the CLI's exit status 4 (bad input is 2, a bug 3).
struct SimulationError : Error {
  using Error::Error;
};

}  // namespace granshock
