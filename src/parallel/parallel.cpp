// SPDX-License-Identifier: MIT
/// @file MPI or serial (see parallel.hpp).
#include "parallel/parallel.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#ifdef GRANSHOCK_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only (the deprecated C++ bindings are not linked)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace granshock::parallel {

namespace {
bool g_active = false;
int g_rank = 0, g_size = 1;
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

bool built_with_mpi() {
#ifdef GRANSHOCK_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool init(int* argc, char*** argv) {
#ifdef GRANSHOCK_HAVE_MPI
  if (!launched_by_mpi()) return false;
  int ok = 0;
  MPI_Initialized(&ok);
  if (!ok) MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_active = true;
  return true;
#else
  (void)argc;
  (void)argv;
  return false;
#endif
}

void finalize() {
#ifdef GRANSHOCK_HAVE_MPI
  if (g_active) MPI_Finalize();
#endif
  g_active = false;
}

void abort_all(int code) {
#ifdef GRANSHOCK_HAVE_MPI
  if (g_active && g_size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

bool active() { return g_active; }
int rank() { return g_rank; }
int size() { return g_size; }

int openmp_threads_for(int ranks) {
  if (std::getenv("OMP_NUM_THREADS") != nullptr) return 0;
  return std::max(ranks, g_size) > 1 ? 1 : 0;
}

void barrier() {
#ifdef GRANSHOCK_HAVE_MPI
  if (g_active) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

void reduce_sum_to_root(std::vector<double>& data) {
#ifdef GRANSHOCK_HAVE_MPI
  if (!g_active || g_size == 1) return;
  std::vector<double> out(g_rank == 0 ? data.size() : 0);
  MPI_Reduce(data.data(), g_rank == 0 ? out.data() : nullptr, static_cast<int>(data.size()),
             MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  if (g_rank == 0) data.swap(out);
#else
  (void)data;
#endif
}

void broadcast(std::string& s) {
#ifdef GRANSHOCK_HAVE_MPI
  if (!g_active || g_size == 1) return;
  long n = static_cast<long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  s.resize(static_cast<std::size_t>(n));
  MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
#else
  (void)s;
#endif
}

SharedCounter::SharedCounter() {
#ifdef GRANSHOCK_HAVE_MPI
  if (g_active && g_size > 1) {
    auto* w = new MPI_Win;
    MPI_Win_allocate(g_rank == 0 ? static_cast<MPI_Aint>(sizeof(std::int64_t)) : 0,
                     sizeof(std::int64_t), MPI_INFO_NULL, MPI_COMM_WORLD, &base_, w);
    if (g_rank == 0) {
      MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, *w);
      *base_ = 0;
      MPI_Win_unlock(0, *w);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    win_ = w;
  }
#endif
}

SharedCounter::~SharedCounter() {
#ifdef GRANSHOCK_HAVE_MPI
  if (win_) {
    auto* w = static_cast<MPI_Win*>(win_);
    MPI_Win_free(w);
    delete w;
  }
#endif
}

std::int64_t SharedCounter::fetch_add(std::int64_t v) {
#ifdef GRANSHOCK_HAVE_MPI
  if (win_) {
    auto* w = static_cast<MPI_Win*>(win_);
    std::int64_t old = 0;
    MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, *w);
    MPI_Fetch_and_op(&v, &old, MPI_INT64_T, 0, 0, MPI_SUM, *w);
    MPI_Win_unlock(0, *w);
    return old;
  }
#endif
  const std::int64_t old = local_;
  local_ += v;
  return old;
}

}  // namespace granshock::parallel
