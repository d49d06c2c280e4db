// SPDX-License-Identifier: MIT
/// @file `granshock`: one executable, one subcommand per job. Errors are printed as one line
/// naming the key or file at fault, and the exit status is non-zero.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.hpp"
#include "core/error.hpp"
#include "granshock/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"granshock: event-driven MD, continuum and analysis of supersonic granular flows"};
  app.require_subcommand(1);
  app.set_version_flag("--version", fmt::format("granshock {} ({})", granshock::kVersion,
                                                granshock::kGitDescribe));
  std::function<void()> run;
  granshock::app::add_md_command(app, run);
  granshock::app::add_analysis_commands(app, run);
  granshock::app::add_figures_command(app, run);
  granshock::app::add_continuum_command(app, run);
  granshock::app::add_paper_command(app, run);
  granshock::app::add_track_commands(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (run) run();
  } catch (const granshock::Error& e) {
    fmt::print(stderr, "granshock: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "granshock: internal error: {}\n", e.what());
    return 3;
  }
  return 0;
}
