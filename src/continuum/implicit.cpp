// SPDX-License-Identifier: MIT
/// @file The implicit steady-state path (see implicit.hpp for the method and references).
#include "continuum/implicit.hpp"
#include "continuum/implicit_plugin.hpp"

#include <fmt/format.h>
#include <petscdmda.h>
#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "core/error.hpp"
#include "granshock/version.hpp"

namespace granshock::continuum {

namespace {

bool g_petsc_ours = false;

// Every PETSc call is checked; a failure is a SimulationError with PETSc's own text.
void check(PetscErrorCode ierr, const char* what) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw SimulationError(fmt::format("continuum (implicit): PETSc failed in {}: {}", what,
                                    text ? text : "unknown error"));
}
#define GS_PETSC(call) check((call), #call)

void ensure_petsc() {
  PetscBool done = PETSC_FALSE;
  PetscInitialized(&done);
  if (done) return;
  int mpi_up = 0;
  MPI_Initialized(&mpi_up);
  // PETSc's world is this process alone whenever MPI is up, so that initialising it is never a
  // collective call (the ranks of a sweep reach their first implicit solve at different times)
  // and no solve inherits a communicator from whichever solve came first: each names its own
  // (comm_of, from its options)
  if (mpi_up) PETSC_COMM_WORLD = MPI_COMM_SELF;
  // PETSC_OPTIONS (environment) still applies: e.g. -ksp_monitor, -ksp_type bcgs
  if (PetscInitializeNoArguments() != 0)
    throw SimulationError("continuum (implicit): PETSc failed to initialise");
  PetscPushErrorHandler(PetscReturnErrorHandler,
                        nullptr);  // errors come back as codes, not tracebacks
  g_petsc_ours = true;
  std::atexit(petsc_finalize);
}

// the communicator of one solve: every rank's slabs (distributed), or this process alone
MPI_Comm comm_of(bool distributed) { return distributed ? MPI_COMM_WORLD : PETSC_COMM_SELF; }

// The rank's slab: rows [j0, j0 + nyl) of the whole grid, solved by a Solver of its own whose
// y sides are exchange rows unless they are the domain's.
struct Slab {
  DM da = nullptr;      // stencil width 2: the residual's ghost rows
  DM da_jac = nullptr;  // the Jacobian's stencil (1: first order, 2: full)
  Vec local = nullptr;
  int nx = 0, ny = 0, j0 = 0, nyl = 0;
  int nq = 4;  // unknowns per cell: rho, rho u, rho v, E, and E_z with the plates (vars_of)
  std::unique_ptr<Solver> solver;
  std::uint64_t evaluations = 0;
  bool first_order = false;  // the residual the FD Jacobian differentiates
  Vec fd_base = nullptr;     // that residual at the base point (negated), owned by solve_steady
  ~Slab() {
    if (local) VecDestroy(&local);
    if (da_jac) DMDestroy(&da_jac);
    if (da) DMDestroy(&da);
  }
};

void load(Slab& sl, Vec U) {
  GS_PETSC(DMGlobalToLocalBegin(sl.da, U, INSERT_VALUES, sl.local));
  GS_PETSC(DMGlobalToLocalEnd(sl.da, U, INSERT_VALUES, sl.local));
  PetscScalar*** a = nullptr;
  GS_PETSC(DMDAVecGetArrayDOFRead(sl.da, sl.local, &a));
  PetscInt gxs, gys, gxm, gym;
  GS_PETSC(DMDAGetGhostCorners(sl.da, &gxs, &gys, nullptr, &gxm, &gym, nullptr));
  for (PetscInt j = gys; j < gys + gym; ++j) {
    const int lj = static_cast<int>(j) - sl.j0;
    if (lj < -2 || lj >= sl.nyl + 2) continue;
    const bool own = lj >= 0 && lj < sl.nyl;
    const Boundary side = lj < 0 ? sl.solver->spec().bc[2] : sl.solver->spec().bc[3];
    if (!own && side != Boundary::exchange)
      continue;  // the domain's own boundary: the solver fills it
    for (int i = 0; i < sl.nx; ++i) {
      Cons c{};
      for (int q = 0; q < sl.nq; ++q) c[q] = a[j][i][q];
      sl.solver->set_cons(i, lj, c);
    }
  }
  GS_PETSC(DMDAVecRestoreArrayDOFRead(sl.da, sl.local, &a));
}

// F = dU/dt of the rank's rows (the residual whose zero is the steady state); solid cells 0.
void rates(Slab& sl, Vec U, Vec F, bool first_order) {
  load(sl, U);
  sl.solver->evaluate_rates(first_order);
  ++sl.evaluations;
  PetscScalar*** f = nullptr;
  GS_PETSC(DMDAVecGetArrayDOF(sl.da, F, &f));
  for (int lj = 0; lj < sl.nyl; ++lj)
    for (int i = 0; i < sl.nx; ++i) {
      const auto& r = sl.solver->rate(i, lj);
      for (int q = 0; q < sl.nq; ++q) f[sl.j0 + lj][i][q] = r[q];
    }
  GS_PETSC(DMDAVecRestoreArrayDOF(sl.da, F, &f));
}

// The function MatFDColoring differentiates: G(U) = -dU/dt (so that J = dG/dU).
PetscErrorCode jacobian_function(void*, Vec U, Vec G, void* ctx) {
  auto& sl = *static_cast<Slab*>(ctx);
  try {
    rates(sl, U, G, sl.first_order);
  } catch (...) {
    return PETSC_ERR_FP;
  }
  PetscCall(VecScale(G, -1.0));
  // a perturbation that pushes a near-vacuum cell to a negative temperature gives no derivative:
  // take the base value there (that Jacobian entry becomes 0; the matrix only preconditions)
  if (sl.fd_base) {
    PetscScalar* g = nullptr;
    const PetscScalar* b = nullptr;
    PetscInt n = 0;
    PetscCall(VecGetLocalSize(G, &n));
    PetscCall(VecGetArray(G, &g));
    PetscCall(VecGetArrayRead(sl.fd_base, &b));
    for (PetscInt k = 0; k < n; ++k)
      if (!std::isfinite(g[k])) g[k] = b[k];
    PetscCall(VecRestoreArrayRead(sl.fd_base, &b));
    PetscCall(VecRestoreArray(G, &g));
  }
  return 0;
}

// The exact pseudo-time operator, matrix-free: y = D x - (R(U + h x) - R(U)) / h, the directional
// derivative of the full second-order residual by one extra evaluation (Jacobian-free
// Newton-Krylov; h as in Brown & Saad 1990: sqrt(machine eps) (1 + |U|) / |x|).
struct Shell {
  Slab* slab = nullptr;
  Vec U = nullptr, R = nullptr, D = nullptr, work = nullptr, Rw = nullptr;
  double unorm = 0;
  std::uint64_t nonfinite = 0;  // product entries whose probe rate was not finite (taken as 0)
};

PetscErrorCode shell_mult(Mat A, Vec x, Vec y) {
  Shell* sh = nullptr;
  PetscCall(MatShellGetContext(A, &sh));
  PetscReal xn = 0;
  PetscCall(VecNorm(x, NORM_2, &xn));
  if (!(xn > 0)) return VecSet(y, 0.0);
  double h = 1.49e-8 * (1.0 + sh->unorm) / xn;
  {
    // no cell may be perturbed by more than 1e-6 of its own density or energy: the near-vacuum
    // wake would otherwise be pushed to negative temperatures by a step sized for the whole grid
    const PetscScalar *u = nullptr, *v = nullptr;
    PetscInt n = 0;
    PetscCall(VecGetLocalSize(x, &n));
    PetscCall(VecGetArrayRead(sh->U, &u));
    PetscCall(VecGetArrayRead(x, &v));
    double cap = h;
    const int nq = sh->slab->nq;  // the capped unknowns: rho, E (and E_z)
    for (PetscInt k = 0; k + nq - 1 < n; k += nq) {
      for (int q = 0; q < nq; ++q) {
        if (q == 1 || q == 2) continue;
        const double a = std::abs(v[k + q]);
        if (a > 0 && u[k + q] > 0) cap = std::min(cap, 1e-6 * u[k + q] / a);
      }
    }
    PetscCall(VecRestoreArrayRead(x, &v));
    PetscCall(VecRestoreArrayRead(sh->U, &u));
    double cap_all = cap;
    MPI_Allreduce(&cap, &cap_all, 1, MPI_DOUBLE, MPI_MIN,
                  PetscObjectComm(reinterpret_cast<PetscObject>(x)));
    h = cap_all;
  }
  PetscCall(VecWAXPY(sh->work, h, x, sh->U));
  try {
    rates(*sh->slab, sh->work, sh->Rw, false);
  } catch (...) {
    return PETSC_ERR_FP;
  }
  {
    // a probe that leaves a rate non-finite (a near-vacuum cell pushed past what its closures
    // take) gives no derivative there: that entry of the product is taken as 0, as the coloured
    // preconditioner does, instead of handing GMRES a NaN (counted in `nonfinite_probes`)
    PetscScalar* w = nullptr;
    const PetscScalar* r = nullptr;
    PetscInt n = 0;
    PetscCall(VecGetLocalSize(sh->Rw, &n));
    PetscCall(VecGetArray(sh->Rw, &w));
    PetscCall(VecGetArrayRead(sh->R, &r));
    for (PetscInt k = 0; k < n; ++k)
      if (!std::isfinite(w[k])) {
        w[k] = r[k];
        ++sh->nonfinite;
      }
    PetscCall(VecRestoreArrayRead(sh->R, &r));
    PetscCall(VecRestoreArray(sh->Rw, &w));
  }
  PetscCall(VecAXPY(sh->Rw, -1.0, sh->R));   // R(U + h x) - R(U)
  PetscCall(VecPointwiseMult(y, sh->D, x));  // D x
  return VecAXPY(y, -1.0 / h, sh->Rw);       // D x - dR/dU x
}

}  // namespace

// The plugin's entry points (implicit_plugin.hpp); the loader (implicit_loader.cpp) reaches them
// through granshock_implicit_plugin below.
void petsc_finalize() {
  PetscBool up = PETSC_FALSE, down = PETSC_FALSE;
  PetscInitialized(&up);
  PetscFinalized(&down);
  if (g_petsc_ours && up && !down) {
    int mpi_down = 0;
    MPI_Finalized(&mpi_down);
    if (!mpi_down) PetscFinalize();
  }
}

// MPI_Comm_size or MPI_Comm_rank of the world when MPI is up
static int world_value(int (*query)(MPI_Comm, int*), int fallback) {
  int mpi_up = 0;
  MPI_Initialized(&mpi_up);
  if (!mpi_up) return fallback;
  int v = fallback;
  query(MPI_COMM_WORLD, &v);
  return v;
}
int world_ranks() { return world_value(MPI_Comm_size, 1); }
int world_rank() { return world_value(MPI_Comm_rank, 0); }

namespace {

// One implicit solve's machinery: the rank's slab of rows, its PETSc vectors, the coloured
// Jacobian, the Krylov solver, and the per-cell pseudo-step factors. solve_steady (below) takes
// the numbered steps of docs/architecture.md's continuum loop with it; the destructor frees
// every PETSc object.
struct PseudoTransient {
  const ImplicitOptions& opt;
  Solver& s;  ///< the whole grid (the start state; the result is gathered into it)
  const SolverSpec& gs;
  MPI_Comm comm;
  PetscMPIInt rank = 0, size = 1;
  Slab sl;  // declared first: destroyed after the vectors and matrices that use its DMs
  int nq = 4;
  bool greedy = false;  ///< greedy colouring (a periodic length the lattice colouring cannot take)
  bool closed = false;  ///< no inflow or outflow side: one pseudo step everywhere
  Vec U = nullptr, R = nullptr, dU = nullptr, D = nullptr, Ubest = nullptr, Gbase = nullptr;
  Mat J = nullptr, A = nullptr, Amf = nullptr;
  MatFDColoring fdc = nullptr;
  bool mf = true, lagged = false;
  Shell shell;
  Vec work = nullptr, Rw = nullptr;
  KSP ksp = nullptr;
  std::vector<double> damp;         ///< per-cell pseudo-step factor of this rank's rows
  std::vector<double> best_recent;  ///< the last stall_window residuals

  PseudoTransient(Solver& solver, const ImplicitOptions& options)
      : opt(options), s(solver), gs(solver.spec()), comm(comm_of(options.distributed)) {
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    make_slab();
    make_vectors();
    make_jacobian();
    make_krylov();
    damp.assign(static_cast<std::size_t>(sl.nx) * sl.nyl, 1.0);
    closed = std::none_of(gs.bc.begin(), gs.bc.end(), [](Boundary b) {
      return b == Boundary::inflow || b == Boundary::outflow;
    });
    best_recent = opt.resume.recent;
    if (opt.resume.iteration > 0 &&
        opt.resume.damp.size() == static_cast<std::size_t>(gs.nx) * gs.ny)
      std::copy_n(opt.resume.damp.begin() + static_cast<std::ptrdiff_t>(sl.j0) * sl.nx, damp.size(),
                  damp.begin());
  }
  ~PseudoTransient() {
    if (ksp) KSPDestroy(&ksp);
    if (fdc) MatFDColoringDestroy(&fdc);
    if (lagged && A) MatDestroy(&A);
    if (J) MatDestroy(&J);
    if (Amf) MatDestroy(&Amf);
    if (work) VecDestroy(&work);
    if (Rw) VecDestroy(&Rw);
    for (Vec* v : {&U, &R, &dU, &D, &Ubest, &Gbase})
      if (*v) VecDestroy(v);
  }
  PseudoTransient(const PseudoTransient&) = delete;
  PseudoTransient& operator=(const PseudoTransient&) = delete;

  // the grid's checks, the DMDAs (slabs of whole rows: one process in x) and the slab's solver
  void make_slab() {
    if (gs.scheme == SolverSpec::Scheme::paper)
      throw ConfigError(
          "continuum.solver = \"implicit\" discretises with MUSCL-HLLE; the paper's scheme is "
          "explicit "
          "(use solver = \"explicit\" with scheme = \"paper\")");
    if (size > 1 && gs.ny < 4 * size)
      throw ConfigError(fmt::format(
          "continuum (implicit): {} rows cannot be split over {} ranks (at least 4 rows each)",
          gs.ny, size));
    sl.nx = gs.nx;
    sl.ny = gs.ny;
    sl.nq = vars_of(gs);
    nq = sl.nq;
    const bool px = gs.bc[0] == Boundary::periodic && gs.bc[1] == Boundary::periodic;
    const bool py = gs.bc[2] == Boundary::periodic && gs.bc[3] == Boundary::periodic;
    if ((gs.bc[0] == Boundary::periodic) != (gs.bc[1] == Boundary::periodic) ||
        (gs.bc[2] == Boundary::periodic) != (gs.bc[3] == Boundary::periodic))
      throw ConfigError(
          "continuum: periodic boundaries come in pairs (both x sides or both y sides)");
    // A periodic side narrower than the stencil (a one-column channel) is wrapped by the slab
    // solver itself; the DMDA then sees no wrap (its couplings fall inside the stencil anyway).
    const int w_jac = opt.full_jacobian ? 2 : 1;
    const bool dm_px = px && gs.nx >= 2 * w_jac + 1 && gs.nx >= 5;
    if (py && gs.ny < 5)
      throw ConfigError("continuum (implicit): periodic y sides need at least 5 rows");
    const DMBoundaryType bx = dm_px ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE,
                         by = py ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE;
    GS_PETSC(DMDACreate2d(comm, bx, by, DMDA_STENCIL_BOX, gs.nx, gs.ny, 1, PETSC_DECIDE, nq, 2,
                          nullptr, nullptr, &sl.da));
    GS_PETSC(DMSetUp(sl.da));
    PetscInt xs, ys, xm, ym;
    GS_PETSC(DMDAGetCorners(sl.da, &xs, &ys, nullptr, &xm, &ym, nullptr));
    sl.j0 = static_cast<int>(ys);
    sl.nyl = static_cast<int>(ym);
    const PetscInt *lx = nullptr, *ly = nullptr;
    GS_PETSC(DMDAGetOwnershipRanges(sl.da, &lx, &ly, nullptr));
    GS_PETSC(DMDACreate2d(comm, bx, by, DMDA_STENCIL_BOX, gs.nx, gs.ny, 1, size, nq, w_jac, lx, ly,
                          &sl.da_jac));
    // the DMDA's lattice colouring needs a periodic length divisible by the stencil period; other
    // lengths are coloured greedily, which PETSc does on AIJ matrices
    const int period = 2 * w_jac + 1;
    greedy = (dm_px && gs.nx % period) || (py && gs.ny % period);
    GS_PETSC(DMSetMatType(sl.da_jac, greedy ? MATAIJ : MATBAIJ));
    GS_PETSC(DMSetUp(sl.da_jac));
    GS_PETSC(DMCreateLocalVector(sl.da, &sl.local));
    sl.first_order = !opt.full_jacobian;
    SolverSpec ls = gs;
    ls.ny = sl.nyl;
    ls.y0 = gs.y0 + sl.j0 * gs.dy;
    if (py || sl.j0 > 0) ls.bc[2] = Boundary::exchange;
    if (py || sl.j0 + sl.nyl < gs.ny) ls.bc[3] = Boundary::exchange;
    sl.solver = std::make_unique<Solver>(ls);
  }

  // the vectors, U holding the starting state
  void make_vectors() {
    GS_PETSC(DMCreateGlobalVector(sl.da, &U));
    for (Vec* v : {&R, &dU, &D, &Ubest, &Gbase}) GS_PETSC(VecDuplicate(U, v));
    PetscScalar*** u = nullptr;
    GS_PETSC(DMDAVecGetArrayDOF(sl.da, U, &u));
    for (int lj = 0; lj < sl.nyl; ++lj)
      for (int i = 0; i < sl.nx; ++i) {
        const auto c = s.cons(i, sl.j0 + lj);
        for (int q = 0; q < nq; ++q) u[sl.j0 + lj][i][q] = c[q];
      }
    GS_PETSC(DMDAVecRestoreArrayDOF(sl.da, U, &u));
  }

  // the Jacobian's pattern and colouring; lattice colouring where the DMDA offers it, else greedy
  void make_jacobian() {
    GS_PETSC(DMCreateMatrix(sl.da_jac, &J));
    ISColoring isc;
    if (greedy) {
      MatColoring mc;
      GS_PETSC(MatColoringCreate(J, &mc));
      GS_PETSC(MatColoringSetType(mc, MATCOLORINGGREEDY));
      GS_PETSC(MatColoringSetDistance(mc, 2));
      GS_PETSC(MatColoringApply(mc, &isc));
      GS_PETSC(MatColoringDestroy(&mc));
    } else {
      GS_PETSC(DMCreateColoring(sl.da_jac, IS_COLORING_GLOBAL, &isc));
    }
    GS_PETSC(MatFDColoringCreate(J, isc, &fdc));
    // PETSc's API takes the function as a generic pointer (through void*, which GCC allows
    // without -Wcast-function-type) and calls it with (void*, Vec, Vec, void*)
    void* fn = reinterpret_cast<void*>(&jacobian_function);
    GS_PETSC(MatFDColoringSetFunction(fdc, reinterpret_cast<PetscErrorCode (*)(void)>(fn), &sl));
    GS_PETSC(MatFDColoringSetFromOptions(fdc));
    GS_PETSC(MatFDColoringSetUp(J, isc, fdc));
    GS_PETSC(ISColoringDestroy(&isc));
  }

  // matrix-free: the operator is exact and the coloured (first-order) matrix only preconditions,
  // rebuilt every jacobian_lag steps together with its pseudo-time diagonal; otherwise the
  // coloured matrix is the operator (lagged: a copy of J plus the current diagonal)
  void make_krylov() {
    mf = opt.matrix_free;
    lagged = !mf && opt.jacobian_lag > 1;
    if (lagged)
      GS_PETSC(MatDuplicate(J, MAT_DO_NOT_COPY_VALUES, &A));
    else
      A = J;
    if (mf) {
      GS_PETSC(VecDuplicate(U, &work));
      GS_PETSC(VecDuplicate(U, &Rw));
      shell = {&sl, U, R, D, work, Rw, 0.0, 0};
      PetscInt nloc = 0, nglob = 0;
      GS_PETSC(VecGetLocalSize(U, &nloc));
      GS_PETSC(VecGetSize(U, &nglob));
      GS_PETSC(MatCreateShell(comm, nloc, nloc, nglob, nglob, &shell, &Amf));
      GS_PETSC(MatShellSetOperation(
          Amf, MATOP_MULT, reinterpret_cast<void (*)(void)>(reinterpret_cast<void*>(&shell_mult))));
    }
    GS_PETSC(KSPCreate(comm, &ksp));
    GS_PETSC(KSPSetOperators(ksp, mf ? Amf : A, A));
    GS_PETSC(KSPSetType(ksp, KSPGMRES));
    GS_PETSC(KSPGMRESSetRestart(ksp, 60));
    PC pc;
    GS_PETSC(KSPGetPC(ksp, &pc));
    GS_PETSC(PCSetType(pc, size > 1 ? PCBJACOBI : PCILU));  // block Jacobi over ranks, ILU(0)
    GS_PETSC(KSPSetTolerances(ksp, opt.linear_rtol, 1e-50, 1e10, opt.linear_max_iterations));
    GS_PETSC(KSPSetFromOptions(ksp));
  }

  // the norms of one residual: scaled 2-norm and the paper's mass-flux criterion
  void measure(double& norm, double& flux_change) {
    const Solver& ls = *sl.solver;
    const PetscScalar*** r = nullptr;
    GS_PETSC(DMDAVecGetArrayDOFRead(sl.da, R, &r));
    double ss = 0, dflux_max = 0, flux_sum = 0;
    for (int lj = 0; lj < sl.nyl; ++lj) {
      double dflux = 0, flux = 0;
      for (int i = 0; i < sl.nx; ++i) {
        if (ls.solid(i, lj)) continue;
        for (int q = 0; q < nq; ++q) {
          const double v = r[sl.j0 + lj][i][q] / opt.scale[q];
          ss += v * v;
        }
        dflux += r[sl.j0 + lj][i][2] * gs.dx;
        flux += ls.cons(i, lj)[2] * gs.dx;
      }
      dflux_max = std::max(dflux_max, std::abs(dflux));
      flux_sum += std::abs(flux);
    }
    GS_PETSC(DMDAVecRestoreArrayDOFRead(sl.da, R, &r));
    double in[2] = {ss, flux_sum}, out[2];
    MPI_Allreduce(in, out, 2, MPI_DOUBLE, MPI_SUM, comm);
    double dmax = dflux_max;
    MPI_Allreduce(&dflux_max, &dmax, 1, MPI_DOUBLE, MPI_MAX, comm);
    norm = std::sqrt(out[0] / (static_cast<double>(gs.nx) * gs.ny));
    const double mean = out[1] / gs.ny;
    flux_change = mean > 0 ? opt.check_time * dmax / mean : INFINITY;
  }

  // the first rank whose `bad` is not empty, or `size` when none; its text broadcast into buf
  int first_bad(const std::string& bad, char (&buf)[600]) {
    int mine = bad.empty() ? size : rank, first = size;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
    if (first == size) return first;
    if (rank == first) std::snprintf(buf, sizeof buf, "%s", bad.c_str());
    MPI_Bcast(buf, sizeof buf, MPI_CHAR, first, comm);
    return first;
  }

  // a non-finite state or rate anywhere stops every rank with the first bad cell's description
  void stop_if_nonfinite(const std::string& stage) {
    char buf[600] = {0};
    if (first_bad(sl.solver->find_nonfinite(true), buf) == size) return;
    throw SimulationError(fmt::format("continuum (implicit) diverged {}: {}", stage, buf));
  }

  // every rank's solver gets the whole state
  void gather_into(Vec X, Solver& target) {
    VecScatter sc;
    Vec all;
    GS_PETSC(VecScatterCreateToAll(X, &sc, &all));
    GS_PETSC(VecScatterBegin(sc, X, all, INSERT_VALUES, SCATTER_FORWARD));
    GS_PETSC(VecScatterEnd(sc, X, all, INSERT_VALUES, SCATTER_FORWARD));
    const PetscScalar* a = nullptr;
    GS_PETSC(VecGetArrayRead(all, &a));
    // one process in x: the global (PETSc) ordering is the natural one, rows of whole width
    for (int j = 0; j < gs.ny; ++j)
      for (int i = 0; i < gs.nx; ++i) {
        const std::size_t k = (static_cast<std::size_t>(j) * gs.nx + i) * nq;
        Cons c{};
        for (int q = 0; q < nq; ++q) c[q] = a[k + q];
        target.set_cons(i, j, c);
      }
    GS_PETSC(VecRestoreArrayRead(all, &a));
    GS_PETSC(VecScatterDestroy(&sc));
    GS_PETSC(VecDestroy(&all));
  }

  // the whole grid's damp on every rank (rows in rank order), for a checkpoint
  std::vector<double> gather_damp() {
    std::vector<double> all(static_cast<std::size_t>(gs.nx) * gs.ny);
    std::vector<int> counts(size), displs(size);
    const int mine = static_cast<int>(damp.size());
    MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    MPI_Allgatherv(damp.data(), mine, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                   MPI_DOUBLE, comm);
    return all;
  }

  // 7. the stopping rules: converged; or the paper's criterion met and the residual no longer
  // falling (minmod's switching can hold a Newton iteration in a cycle at a small residual):
  // steady by the paper's rule, and said so; or out of iterations
  bool stop_rule(ImplicitStatus& st) {
    if (st.residual < opt.rtol && st.mass_flux_change < opt.mass_flux_tol) {
      st.converged = true;
      st.stop_reason = "converged";
      return true;
    }
    best_recent.push_back(st.residual);
    if (best_recent.size() > static_cast<std::size_t>(opt.stall_window))
      best_recent.erase(best_recent.begin());
    if (st.mass_flux_change < opt.mass_flux_tol &&
        best_recent.size() == static_cast<std::size_t>(opt.stall_window) &&
        *std::min_element(best_recent.begin() + opt.stall_window / 2, best_recent.end()) >
            0.5 * *std::min_element(best_recent.begin(),
                                    best_recent.begin() + opt.stall_window / 2)) {
      st.converged = true;
      st.stop_reason = "mass_flux_criterion_residual_stalled";
      return true;
    }
    if (st.iteration >= opt.max_iterations) {
      st.stop_reason = "max_iterations";
      return true;
    }
    return false;
  }

  // 3. the Jacobian of -dU/dt by coloured finite differences
  void build_jacobian() {
    rates(sl, U, Gbase, sl.first_order);
    GS_PETSC(VecScale(Gbase, -1.0));
    sl.fd_base = Gbase;
    GS_PETSC(MatFDColoringSetF(fdc, Gbase));
    GS_PETSC(MatFDColoringApply(J, fdc, U, &sl));
  }

  // 3. the pseudo-time diagonal: each cell's explicit stability rate / cfl; then the operators
  void pseudo_time_operators(double cfl, bool new_jacobian) {
    const Solver& ls = *sl.solver;
    PetscScalar*** d = nullptr;
    GS_PETSC(DMDAVecGetArrayDOF(sl.da, D, &d));
    load(sl, U);
    // a closed (or periodic) domain takes one pseudo step everywhere: with local steps the
    // update's total mass sum_c dU_c is not the conserved sum_c D_c dU_c, and the steady
    // equations do not fix the mass of a closed box
    double uniform = 0;
    if (closed) {
      double local_max = 0;
      for (int lj = 0; lj < sl.nyl; ++lj)
        for (int i = 0; i < sl.nx; ++i)
          if (!ls.solid(i, lj)) local_max = std::max(local_max, ls.stiffness(i, lj));
      MPI_Allreduce(&local_max, &uniform, 1, MPI_DOUBLE, MPI_MAX, comm);
    }
    for (int lj = 0; lj < sl.nyl; ++lj)
      for (int i = 0; i < sl.nx; ++i) {
        const double k =
            ls.solid(i, lj) ? 1.0
            : closed        ? uniform / cfl
                     : ls.stiffness(i, lj) / (cfl * damp[static_cast<std::size_t>(lj) * sl.nx + i]);
        for (int q = 0; q < nq; ++q) d[sl.j0 + lj][i][q] = k;
      }
    GS_PETSC(DMDAVecRestoreArrayDOF(sl.da, D, &d));
    if (mf) {
      // the preconditioner keeps the diagonal of the step it was built in
      if (new_jacobian) GS_PETSC(MatDiagonalSet(A, D, ADD_VALUES));
      GS_PETSC(VecNorm(U, NORM_2, &shell.unorm));
      GS_PETSC(KSPSetOperators(ksp, Amf, A));
      GS_PETSC(KSPSetReusePreconditioner(ksp, new_jacobian ? PETSC_FALSE : PETSC_TRUE));
    } else {
      if (lagged) GS_PETSC(MatCopy(J, A, SAME_NONZERO_PATTERN));
      GS_PETSC(MatDiagonalSet(A, D, ADD_VALUES));
      GS_PETSC(KSPSetOperators(ksp, A, A));
    }
  }

  // 4. GMRES on (D + J) dU = dU/dt; returns PETSc's reason
  KSPConvergedReason linear_solve(ImplicitStatus& st) {
    GS_PETSC(KSPSolve(ksp, R, dU));
    PetscInt its = 0;
    GS_PETSC(KSPGetIterationNumber(ksp, &its));
    KSPConvergedReason reason;
    GS_PETSC(KSPGetConvergedReason(ksp, &reason));
    st.linear_iterations = static_cast<int>(its);
    st.linear_iterations_total += its;
    return reason;
  }

  // 5. the update, shortened per cell so that n and T change by at most max_change either way
  // and the velocity by max_change (|u| + c): far from the steady state (an impulsive start
  // against the wedge) the linearisation is not to be trusted further. Returns the number of
  // limited cells over all ranks.
  std::uint64_t limited_update() {
    const Solver& ls = *sl.solver;
    GS_PETSC(VecCopy(U, Ubest));  // the last finite state, kept if this step diverges
    std::uint64_t limited = 0;
    PetscScalar*** u = nullptr;
    const PetscScalar*** du = nullptr;
    GS_PETSC(DMDAVecGetArrayDOF(sl.da, U, &u));
    GS_PETSC(DMDAVecGetArrayDOFRead(sl.da, dU, &du));
    const double dmax = opt.max_change;
    for (int lj = 0; lj < sl.nyl; ++lj)
      for (int i = 0; i < sl.nx; ++i) {
        if (ls.solid(i, lj)) continue;
        PetscScalar* c = u[sl.j0 + lj][i];
        const PetscScalar* dc = du[sl.j0 + lj][i];
        Cons c0{}, dc0{};
        for (int q = 0; q < nq; ++q) {
          c0[q] = c[q];
          dc0[q] = dc[q];
        }
        const Primitive p0 = ls.to_prim(c0);
        const double vmax = dmax * (std::hypot(p0.u, p0.v) + ls.sound_speed(p0));
        double alpha = std::abs(dc[0]) > dmax * c[0] ? dmax * c[0] / std::abs(dc[0]) : 1.0;
        for (int tries = 0; tries < 30; ++tries) {
          Cons t = c0;
          for (int q = 0; q < nq; ++q) t[q] += alpha * dc0[q];
          const Primitive p = ls.to_prim(t);
          // with the plates T_zz too (the fifth unknown) changes by at most max_change
          const bool tz_ok =
              nq < kVars || (std::isfinite(p.Tz) && p.Tz >= 0 &&
                             (!(p0.Tz > 0) || std::abs(p.Tz - p0.Tz) <= dmax * p0.Tz));
          if (std::isfinite(p.T) && std::isfinite(p.u) && std::isfinite(p.v) && p.n > 0 &&
              std::abs(p.T - p0.T) <= dmax * p0.T && std::hypot(p.u - p0.u, p.v - p0.v) <= vmax &&
              tz_ok)
            break;
          alpha *= 0.5;
          if (tries == 29) alpha = 0.0;
        }
        // a cell whose update had to be limited takes shorter pseudo steps of its own from now
        // on (halved each time, recovering by 1.2 per clean step): one stiff wake cell must
        // not hold the whole grid's step back
        double& dmp = damp[static_cast<std::size_t>(lj) * sl.nx + i];
        if (alpha < 1.0) {
          ++limited;
          dmp = std::max(1e-4, 0.5 * dmp);
        } else {
          dmp = std::min(1.0, 1.2 * dmp);
        }
        for (int q = 0; q < nq; ++q) c[q] += alpha * dc[q];
      }
    GS_PETSC(DMDAVecRestoreArrayDOFRead(sl.da, dU, &du));
    GS_PETSC(DMDAVecRestoreArrayDOF(sl.da, U, &u));
    std::uint64_t limited_all = limited;
    MPI_Allreduce(&limited, &limited_all, 1, MPI_UINT64_T, MPI_SUM, comm);
    return limited_all;
  }

  // 6. the new residual; a non-finite value stops the run, and so does a cell that stays above
  // the energy limit for runaway_steps steps (a pseudo-time transient may pass it, a run-away
  // stays above it)
  void new_residual(int iteration, int& runaway_run) {
    rates(sl, U, R, false);
    stop_if_nonfinite(fmt::format("at pseudo step {}", iteration));
    char buf[600] = {0};
    runaway_run = first_bad(sl.solver->find_runaway(), buf) == size ? 0 : runaway_run + 1;
    if (runaway_run >= opt.runaway_steps)
      throw SimulationError(
          fmt::format("continuum (implicit) diverged at pseudo step {} ({} steps in a row above "
                      "the limit): {}",
                      iteration, opt.runaway_steps, buf));
  }

  // 6. the CFL ramp (see implicit.hpp): grow after a clean step, shrink after a bad one (a few
  // limited cells, in the wake or at the wedge's corners, do not hold the whole grid back)
  double next_cfl(double cfl, double previous_residual, double residual,
                  std::uint64_t limited_all) const {
    const double ratio = previous_residual / std::max(residual, 1e-300);
    const bool many_limited = static_cast<double>(limited_all) > 0.01 * gs.nx * gs.ny;
    if (many_limited || ratio < 0.1) return std::max(0.5 * cfl, 1e-3 * opt.cfl_start);
    if (limited_all == 0 || ratio > 1) return std::min(opt.cfl_max, cfl * opt.cfl_growth);
    if (ratio < 0.7) return std::max(0.7 * cfl, 1e-3 * opt.cfl_start);
    return cfl;
  }

  // the caller's stop request (rank 0 decides, every rank follows)
  bool caller_stops(const ImplicitStatus& st) {
    int stop = rank == 0 && opt.on_iteration && !opt.on_iteration(st) ? 1 : 0;
    MPI_Bcast(&stop, 1, MPI_INT, 0, comm);
    return stop != 0;
  }

  // the checkpoint: the whole state and damp gathered, written by rank 0
  void checkpoint(ImplicitStatus& st) {
    gather_into(U, s);
    st.damp = gather_damp();
    st.recent = best_recent;
    if (rank == 0) opt.on_checkpoint(s, st);
    st.damp.clear();
  }
};

}  // namespace

// The numbered steps are docs/architecture.md's continuum loop (the implicit driver); grid
// sequencing (step 1) is the caller's.
ImplicitStatus petsc_solve_steady(Solver& s, const ImplicitOptions& opt) {
  ensure_petsc();
  PseudoTransient pt(s, opt);
  ImplicitStatus st = opt.resume;  // a resume's counters continue (Jacobians included)
  st.converged = false;
  const std::uint64_t evaluations_before = st.residual_evaluations;  // this process counts from 0
  st.damp.clear();
  double cfl = st.iteration > 0 && st.cfl > 0 ? st.cfl : opt.cfl_start;
  try {
    // 2. the residual of the starting state
    rates(pt.sl, pt.U, pt.R, false);
    pt.stop_if_nonfinite("in the starting state");
    double norm, flux_change;
    pt.measure(norm, flux_change);
    if (st.iteration == 0)
      st.residual0 = opt.reference_residual > 0 ? opt.reference_residual : norm > 0 ? norm : 1.0;
    st.residual = norm / st.residual0;
    st.mass_flux_change = flux_change;
    st.cfl = cfl;
    GS_PETSC(VecCopy(pt.U, pt.Ubest));
    int since_jacobian = opt.jacobian_lag, since_checkpoint = 0;
    int runaway_run = 0;  // consecutive pseudo steps with a cell above the energy limit
    while (!pt.stop_rule(st)) {
      // 3. every jacobian_lag steps the coloured Jacobian; every step the pseudo-time diagonal
      const bool new_jacobian = since_jacobian >= opt.jacobian_lag;
      if (new_jacobian) {
        pt.build_jacobian();
        ++st.jacobians;
        since_jacobian = 0;
      }
      ++since_jacobian;
      pt.pseudo_time_operators(cfl, new_jacobian);
      // 4. GMRES
      const KSPConvergedReason reason = pt.linear_solve(st);
      if (reason == KSP_DIVERGED_NANORINF || reason == KSP_DIVERGED_PC_FAILED) {
        // no usable direction: a shorter pseudo step (a stronger diagonal) and a fresh Jacobian
        if (cfl <= opt.cfl_start * 1e-3)
          throw SimulationError(
              fmt::format("continuum (implicit): the linear solve failed ({}) at pseudo step {} "
                          "even with cfl {:.3g}",
                          KSPConvergedReasons[reason], st.iteration, cfl));
        cfl *= 0.25;
        st.cfl = cfl;
        since_jacobian = opt.jacobian_lag;
        ++st.failed_solves;
        continue;
      }
      // 5. the limited update
      const std::uint64_t limited = pt.limited_update();
      st.limited_cells += limited;
      st.limited_last = limited;
      ++st.iteration;
      // 6. the new residual, its guards, and the CFL ramp
      pt.new_residual(st.iteration, runaway_run);
      pt.measure(norm, flux_change);
      const double rel = norm / st.residual0;
      cfl = pt.next_cfl(cfl, st.residual, rel, limited);
      st.residual = rel;
      st.mass_flux_change = flux_change;
      st.cfl = cfl;
      st.residual_evaluations = evaluations_before + pt.sl.evaluations;
      st.nonfinite_probes = pt.shell.nonfinite;
      if (pt.caller_stops(st)) {
        st.stop_reason = "stopped";
        break;
      }
      ++since_checkpoint;
      if (opt.on_checkpoint && opt.checkpoint_every > 0 &&
          since_checkpoint >= opt.checkpoint_every && since_jacobian >= opt.jacobian_lag) {
        pt.checkpoint(st);
        since_checkpoint = 0;
      }
    }
    st.residual_evaluations = evaluations_before + pt.sl.evaluations;
    pt.gather_into(pt.U, s);
  } catch (...) {
    // every rank throws together (stop_if_nonfinite agrees on it): the state before the failing
    // step goes back to the caller, which writes it marked as diverged
    try {
      pt.gather_into(pt.Ubest, s);
    } catch (...) {
    }
    throw;
  }
  return st;
}

}  // namespace granshock::continuum

// The one symbol the plugin exports (implicit_plugin.hpp); everything else in the module is
// hidden (the CMake target links with --exclude-libs and default-hidden visibility).
extern "C" __attribute__((visibility("default"))) const granshock::continuum::ImplicitPlugin*
granshock_implicit_plugin() {
  using namespace granshock::continuum;
  static const ImplicitPlugin plugin = [] {
    ImplicitPlugin p = implicit_plugin_layout();
    p.git_describe = granshock::kGitDescribe;
    p.solve_steady = petsc_solve_steady;
    p.finalize = petsc_finalize;
    p.world_ranks = world_ranks;
    p.world_rank = world_rank;
    return p;
  }();
  return &plugin;
}
