// SPDX-License-Identifier: MIT
/// @file Open MPI when the process was launched by mpirun/srun, plain serial otherwise: the same
/// binary runs both ways. MPI is initialised only when a launcher's environment is present
/// (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_SIZE or PMI_RANK), so `granshock md` without mpirun never
/// touches MPI. Built without MPI (Open MPI not found), every call is the one-rank case.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace granshock::parallel {

/// Start MPI if launched through an MPI launcher; returns true if MPI is now active.
bool init(int* argc, char*** argv);
void finalize();
bool active();
int rank();
int size();
/// The OpenMP threads a solver on this rank should use, for its driver to pass explicitly: 0
/// (OpenMP's default) when OMP_NUM_THREADS is set or this process is alone, else 1 (several
/// ranks on a node would oversubscribe the cores, and libgomp's spinning waits then cost more
/// than the threads gain). `ranks` counts the processes sharing the node's cores (at least
/// size()). Nothing here changes the process's OpenMP state.
int openmp_threads_for(int ranks);
/// Abort every rank (MPI_Abort) or exit(code) when serial.
[[noreturn]] void abort_all(int code);
/// Whether this binary was built with MPI support.
bool built_with_mpi();
void barrier();
/// Element-wise sum over all ranks into rank 0's `data` (other ranks' data unchanged).
void reduce_sum_to_root(std::vector<double>& data);
/// Broadcast a string from rank 0.
void broadcast(std::string& s);
/// A counter shared by all ranks (MPI one-sided on rank 0): fetch_add returns the value before
/// adding. Collective to create and destroy.
class SharedCounter {
 public:
  SharedCounter();
  ~SharedCounter();
  SharedCounter(const SharedCounter&) = delete;
  SharedCounter& operator=(const SharedCounter&) = delete;
  std::int64_t fetch_add(std::int64_t v);

 private:
  std::int64_t local_ = 0;
  void* win_ = nullptr;  // MPI_Win when active
  std::int64_t* base_ = nullptr;
};

}  // namespace granshock::parallel
