// SPDX-License-Identifier: MIT
/// @file Subcommand registration: each subcommand is a thin shell over a library function.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace granshock::app {
/// Adds `granshock md` to `app`; `run` receives the action to execute after parsing.
void add_md_command(CLI::App& app, std::function<void()>& run);
/// Adds `profile`, `compare`, `shock` and `streamlines`.
void add_analysis_commands(CLI::App& app, std::function<void()>& run);
/// Adds `figures` (runs python/granshock/figures.py with Debian's /usr/bin/python3).
void add_figures_command(CLI::App& app, std::function<void()>& run);
/// Adds `paper` (the whole reproduction, src/paper/paper.*).
void add_paper_command(CLI::App& app, std::function<void()>& run);
/// Adds `track`, `fields` and `render` (src/track, src/drivers/render_run).
void add_track_commands(CLI::App& app, std::function<void()>& run);
/// Adds `sweep` (src/drivers/ensemble).
void add_sweep_command(CLI::App& app, std::function<void()>& run);
/// Adds `continuum`.
void add_continuum_command(CLI::App& app, std::function<void()>& run);
/// Adds `dsmc` (src/drivers/dsmc_run over src/dsmc).
void add_dsmc_command(CLI::App& app, std::function<void()>& run);
}  // namespace granshock::app
