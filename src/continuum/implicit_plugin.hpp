// SPDX-License-Identifier: MIT
/// @file The boundary between the continuum library and its PETSc plugin.
///
/// The implicit steady-state path (implicit.cpp) is the only code of granshock that needs PETSc,
/// and PETSc brought 59 shared libraries (its solver stack, a second HDF5, Open MPI's I/O) whose
/// loading and relocation every process paid for: `granshock --version` peaked at 31.9 MB
/// (bench/RESULTS.md, "A lean process").
/// So implicit.cpp is built alone into the shared module `libgranshock_implicit.so`, with its own
/// copy of the continuum and core code it calls, and the loader (implicit_loader.cpp) opens it on
/// the first implicit solve. MD, DSMC, tracking, analysis and the explicit continuum never map
/// PETSc (python/tests/test_lean_process.py reads /proc/self/maps to check it).
///
/// The plugin is found in $GRANSHOCK_PLUGIN_DIR alone when that is set, else, in order, beside
/// the object that holds the loader (the executable, the Python module), in ../lib/granshock
/// from there (an installed bin/), in ../../../granshock (an installed
/// lib/python3/dist-packages/granshock), and in the build tree it was configured with. Both sides
/// are built from one tree: the plugin answers with the layout of the types that cross the boundary
/// and its build's version, and a mismatch is refused.
#pragma once
#include <cstddef>

#include "continuum/implicit.hpp"

namespace granshock::continuum {

/// Bumped whenever a function below or its meaning changes.
inline constexpr int kImplicitPluginAbi = 1;

/// What the plugin exports, by one C symbol (`granshock_implicit_plugin`).
struct ImplicitPlugin {
  int abi = 0;
  std::size_t options_size = 0, status_size = 0, solver_size = 0, spec_size = 0;
  const char* git_describe = nullptr;  ///< the plugin build's kGitDescribe
  ImplicitStatus (*solve_steady)(Solver&, const ImplicitOptions&) = nullptr;
  void (*finalize)() = nullptr;  ///< PetscFinalize if the plugin initialised PETSc
  int (*world_ranks)() = nullptr;
  int (*world_rank)() = nullptr;
};

/// The layout the loader expects (the same expression on both sides).
inline ImplicitPlugin implicit_plugin_layout() {
  ImplicitPlugin p;
  p.abi = kImplicitPluginAbi;
  p.options_size = sizeof(ImplicitOptions);
  p.status_size = sizeof(ImplicitStatus);
  p.solver_size = sizeof(Solver);
  p.spec_size = sizeof(SolverSpec);
  return p;
}

// The plugin's side (implicit.cpp).
ImplicitStatus petsc_solve_steady(Solver& s, const ImplicitOptions& opt);
void petsc_finalize();
int world_ranks();
int world_rank();

}  // namespace granshock::continuum

extern "C" {
/// The plugin's one exported symbol; the loader resolves it with dlsym.
using granshock_implicit_plugin_fn = const granshock::continuum::ImplicitPlugin* (*)();
}
