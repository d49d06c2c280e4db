// SPDX-License-Identifier: MIT
/// @file `granshock`: one executable, one subcommand per job. Errors are printed as one line
/// naming the key or file at fault, and the exit status is non-zero.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>

#include <unistd.h>

#include "commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/resources.hpp"
#include "granshock/version.hpp"
#include "continuum/implicit.hpp"
#include "parallel/parallel.hpp"

namespace {
int run_main(int argc, char** argv);
}

// OpenMP threads wait passively (sleep) at barriers unless the user chose a policy: libgomp's
// default spinning costs a busy machine far more than the second thread gains (the 4 sigma paper
// case beside one busy process: 27.4 s with 2 spinning threads, 14.2 s passive, 13.7 s on one
// thread; idle: 8.0 s spinning, 8.8 s passive; bench/RESULTS.md). libgomp reads OMP_WAIT_POLICY
// once, while the program loads, so the variable is set and the program executed again (same
// pid, same arguments; under mpirun too). Not under valgrind (it would not follow the exec).
// Only the continuum solver and the DSMC have parallel regions, so only a command that can run
// one pays for the second start (`--version`, md, tracking and analysis start once: 18 ms
// instead of 35, bench/startup.sh).
bool may_use_openmp(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string cmd = argv[1];
  if (cmd == "continuum" || cmd == "dsmc" || cmd == "paper" || cmd == "sweep") return true;
  for (int i = 2; i < argc; ++i)  // replicas run any config, a continuum one too
    if (std::strncmp(argv[i], "--replicas", 10) == 0) return true;
  return false;
}

void openmp_waits_passively(int argc, char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || !may_use_openmp(argc, argv)) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) return;
  setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  execv("/proc/self/exe", argv);  // returns only if it failed: run on with libgomp's default
}

int main(int argc, char** argv) {
  openmp_waits_passively(argc, argv);
  granshock::h5::own_the_exit();
  granshock::h5::quiet_errors();
  granshock::parallel::init(&argc, &argv);  // only under mpirun/srun
  const int rc = run_main(argc, argv);
  // An error on one rank of several: stop them all rather than leave the others waiting.
  if (rc != 0 && granshock::parallel::active() && granshock::parallel::size() > 1)
    granshock::parallel::abort_all(rc);
  granshock::continuum::implicit_finalize();  // PETSc before MPI
  granshock::parallel::finalize();
  return rc;
}

namespace {
// "; did you mean '--out'?" for the first --option the subcommand does not have, when one of its
// own is at most 3 edits away ("" otherwise): CLI11 says only that the argument was not expected
std::string nearest_option(CLI::App& app, int argc, char** argv) {
  if (argc < 3) return "";
  CLI::App* sub = nullptr;
  try {
    sub = app.get_subcommand(argv[1]);
  } catch (const CLI::OptionNotFound&) {
    return "";
  }
  std::vector<std::string> names;
  for (const CLI::Option* o : sub->get_options())
    for (const auto& n : o->get_lnames()) names.push_back("--" + n);
  for (int i = 2; i < argc; ++i) {
    std::string tok = argv[i];
    if (tok.rfind("--", 0) != 0) continue;
    tok = tok.substr(0, tok.find('='));
    if (std::find(names.begin(), names.end(), tok) != names.end()) continue;
    std::string best;
    std::size_t best_d = 4;
    for (const auto& n : names)
      if (const std::size_t d = granshock::edit_distance(tok, n); d < best_d) best_d = d, best = n;
    return best.empty() ? "" : fmt::format("; did you mean '{}'?", best);
  }
  return "";
}

int run_main(int argc, char** argv) {
  CLI::App app{"granshock: event-driven MD, continuum and analysis of supersonic granular flows"};
  app.require_subcommand(1);
  // --help shows each option's default (the value its variable holds before parsing), as
  // subcommands inherit option_defaults from the app
  app.option_defaults()->always_capture_default();
  app.set_version_flag(
      "--version", fmt::format("granshock {} ({})", granshock::kVersion, granshock::kGitDescribe));
  std::function<void()> run;
  granshock::app::add_md_command(app, run);
  granshock::app::add_analysis_commands(app, run);
  granshock::app::add_figures_command(app, run);
  granshock::app::add_continuum_command(app, run);
  granshock::app::add_dsmc_command(app, run);
  granshock::app::add_paper_command(app, run);
  granshock::app::add_track_commands(app, run);
  granshock::app::add_sweep_command(app, run);
  // an option whose "not given" is NaN (taken from a config or the input) shows no default
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    for (CLI::Option* opt : sub->get_options())
      if (opt->get_default_str() == "nan") opt->default_str("");
  // an unknown command word is named, with the commands there are (CLI11 would say only that a
  // subcommand is required)
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string list;
    for (const auto* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      list += (list.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      fmt::print(stderr,
                 "granshock: error: unknown command '{}'; the commands are {} (granshock --help)\n",
                 argv[1], list);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // a usage error is a bad input like any other: one line, the granshock prefix, exit 2
    fmt::print(stderr, "granshock: error: {}{} (see --help)\n", e.what(),
               nearest_option(app, argc, argv));
    return 2;
  }
  try {
    if (run) run();
  } catch (const granshock::SimulationError& e) {
    // the input was good but the simulation could not go on (diverged, stalled, collapsed):
    // exit 4, apart from bad input (2) and granshock's own bugs (3), so that a batch script or a
    // sweep can tell a physics failure from a typo
    fmt::print(stderr, "granshock: error: {}\n", e.what());
    return 4;
  } catch (const granshock::Error& e) {
    fmt::print(stderr, "granshock: error: {}\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // an output path that is a file, a read-only parent, a missing directory: the user's paths
    fmt::print(stderr, "granshock: error: {}\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // every large allocation is estimated first (core/resources); one that still fails is the
    // machine's limit, named, not a crash
    const granshock::MemoryBudget b = granshock::memory_budget();
    fmt::print(stderr,
               "granshock: error: out of memory: an allocation failed; {} {:.3g} GB (use a "
               "coarser grid, fewer particles or more memory)\n",
               b.what, b.bytes / 1e9);
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "granshock: internal error: {}\n", e.what());
    return 3;
  }
  return 0;
}
}  // namespace
