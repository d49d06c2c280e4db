// SPDX-License-Identifier: MIT
/// @file The implicit steady-state path of the continuum solver: pseudo-transient continuation
/// with local time steps and a linearised backward-Euler (one Newton step) per pseudo step, on
/// PETSc.
///
/// METHOD. The steady state solves R(U) = 0, R = dU/dt of `Solver::evaluate_rates` (the same
/// fluxes, immersed wedge, wall laws, gravity and cooling as the explicit schemes). Each pseudo
/// step solves
///     (D / cfl + J) dU = R(U),   D = diag(stiffness of each cell),   J = -dR/dU,
/// with GMRES, then U += dU (limited per cell: n and T change by at most 30 % per step).
/// The pseudo time step of each cell is cfl times its explicit limit (local time stepping), and
/// cfl is ramped: ×1.3 after a step that needed no limiting or lowered the residual, ×0.5 after
/// a bad one (over 1 % of the cells limited, the residual up tenfold), ×0.7 after a limited step
/// that raised it by over 40 %; a cell whose update was limited also halves its own step. J is the
/// Jacobian of the *first-order* residual (piecewise-constant reconstruction, a 3 x 3 stencil),
/// computed by coloured finite differences on the PETSc DMDA (9 colours x 4 variables), or of the
/// full second-order residual (5 x 5 box, 25 colours); the first-order Jacobian is the usual
/// preconditioning choice for MUSCL schemes and converges to the same steady state, which is set by
/// R alone.
///
/// PARALLEL. Under MPI (`distributed`), the grid is split into slabs of whole rows (a DMDA with one
/// process in x); each rank evaluates the residual of its rows with two exchanged ghost rows, the
/// linear solve is block Jacobi + ILU(0) across ranks. The result is the same steady state as on
/// one rank to the solver's tolerance (the linear iterations differ).
///
/// STOPPING RULE. Converged when both hold: the paper's criterion (the change of the row mass flux
/// sum_i rho v dx that dU/dt would make in `check_time`, relative to the mean row flux, below
/// `mass_flux_tol`) and the scaled 2-norm of R fallen by `rtol` from its first value.
///
/// REFERENCES
/// - W. Mulder & B. van Leer, J. Comput. Phys. 59, 232 (1985): implicit local-time-step
///   (pseudo-transient) iteration with SER for steady Euler flows.
/// - C. T. Kelley & D. E. Keyes, SIAM J. Numer. Anal. 35, 508 (1998): convergence of
///   pseudo-transient continuation.
/// - S. Balay et al., PETSc/TAO Users Manual (ANL-21/39, rev. 3.18): DMDA, MatFDColoring, KSP.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "continuum/solver.hpp"

namespace granshock::continuum {

struct ImplicitStatus {
  int iteration = 0;            ///< pseudo steps taken (counted over resumes)
  double residual = 0;          ///< scaled 2-norm of dU/dt relative to `residual0`
  double residual0 = 0;         ///< the first iteration's scaled 2-norm (absolute)
  double mass_flux_change = 0;  ///< the paper's criterion at this iteration
  double cfl = 0;               ///< the pseudo-time step in units of the explicit local limit
  int linear_iterations = 0;    ///< GMRES iterations of the last solve
  long linear_iterations_total = 0;
  int jacobians = 0;  ///< Jacobian evaluations on this grid (counted over resumes)
  std::uint64_t residual_evaluations = 0;  ///< full residual evaluations, Jacobian colours included
  std::uint64_t limited_cells = 0;         ///< cell updates shortened by max_change (total)
  std::uint64_t limited_last = 0;          ///< cell updates shortened in the last step
  int failed_solves = 0;  ///< linear solves that failed (the step was retried shorter)
  std::uint64_t nonfinite_probes =
      0;  ///< matrix-free product entries without a finite probe (taken as 0; this rank)
  // what a resume needs to continue bit for bit (filled for on_checkpoint, read from `resume`)
  std::vector<double> damp;    ///< per-cell pseudo-step factors of the whole grid, row-major
  std::vector<double> recent;  ///< the last residuals (the stall test)
  bool converged = false;
  std::string
      stop_reason;  ///< "converged", "mass_flux_criterion_residual_stalled", "max_iterations"
};

struct ImplicitOptions {
  double cfl_start = 10.0;  ///< first pseudo step, in units of each cell's explicit limit
  double cfl_max = 1e6;
  double cfl_growth = 1.3;  ///< growth per step that needed no limiting
  double rtol = 1e-5;  ///< residual drop that counts as converged (with the mass-flux criterion)
  double mass_flux_tol = 1e-4;
  double check_time = 1.0;  ///< [tau] the paper's check interval
  int max_iterations = 2000;
  int runaway_steps =
      50;  ///< stop when Solver::find_runaway holds for this many pseudo steps in a row
  /// Steady also when the mass-flux criterion holds and the residual's best over the last
  /// stall_window/2 steps is not below half its best over the stall_window/2 before
  /// (stop_reason "mass_flux_criterion_residual_stalled").
  int stall_window = 40;
  int jacobian_lag = 1;  ///< new Jacobian every this many steps
  bool full_jacobian =
      false;  ///< colour the full second-order residual (5 x 5), not the first-order one
  bool matrix_free =
      true;  ///< exact operator by directional differences; the coloured matrix preconditions
  double linear_rtol = 1e-2;
  int linear_max_iterations = 200;
  double max_change = 0.3;  ///< a cell's n and T may change by at most this fraction per step
  Cons scale{
      1, 1, 1, 1,
      1};  ///< scales of (rho, rho u, rho v, E, E_z) in the norm (E_z's with the plates only)
  bool distributed =
      false;  ///< slabs over MPI_COMM_WORLD (all ranks call); else this process alone
  /// The residual the drop `rtol` is measured from; 0: the starting state's. A solve started from
  /// a coarse grid's solution measures from the uniform start's (`residual_norm`), so that every
  /// grid is held to the same absolute residual.
  double reference_residual = 0;
  ImplicitStatus resume{};  ///< iteration, cfl, residual0, residual, damp, recent of a checkpoint
                            ///< (iteration 0: fresh)
  /// Called on rank 0 after every step; return false to stop (state kept).
  std::function<bool(const ImplicitStatus&)> on_iteration;
  /// Called on rank 0 every `checkpoint_every` steps (at the first step after that where a new
  /// Jacobian is due, so that a resume from it repeats the uninterrupted run bit for bit) with the
  /// whole state gathered into `s` and the status (damp and recent included).
  std::function<void(const Solver&, const ImplicitStatus&)> on_checkpoint;
  int checkpoint_every = 0;
};

/// Solve to a steady state in place, starting from `s`'s state, in the PETSc plugin (opened on the
/// first call; a missing or mismatched plugin is a SimulationError naming the paths tried).
/// Distributed: every rank calls it with the same solver; on return every rank's `s` holds the
/// whole state. Throws SimulationError naming the cell if a state or rate stops being finite (the
/// state of the last finite step is then in `s`).
ImplicitStatus solve_steady(Solver& s, const ImplicitOptions& opt);

/// The scaled residual norm of a state, as solve_steady measures it (rates of `s`'s current
/// state; sqrt of the mean over all cells of sum_q (R_q / scale_q)^2). One process.
double residual_norm(Solver& s, const Cons& scale);

/// The unknowns per cell the implicit path solves for: rho, rho u, rho v, E, and E_z (the
/// out-of-plane energy, state.hpp) when the plates are on.
int vars_of(const SolverSpec& spec);

/// Finalise PETSc if this process initialised it (call before MPI_Finalize; idempotent). A
/// process that never solved implicitly never loaded PETSc (implicit_plugin.hpp): a no-op then.
void implicit_finalize();

/// Ranks of the communicator the distributed solver uses (1 without MPI) and this rank.
int implicit_ranks(bool distributed);
int implicit_rank(bool distributed);

}  // namespace granshock::continuum
