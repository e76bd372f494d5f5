#pragma once
/// MPI executor (OpenMPI): `mpirun -np K rdea run STUDY` — rank 0 runs the study as usual (journal,
/// resume, checkpoints, results) with one worker thread per other rank; each thread hands sample
/// indices to its rank and gets the finished record back, so fast ranks take more samples. Ranks
/// 1…K−1 only evaluate. Every sample still draws only from its own streams, so the results are
/// bitwise those of a single-process run. MPI types stay in mpi_executor.cpp.

#include <string>

#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

/// True if this process was started by an MPI launcher (mpirun/mpiexec, Slurm's srun with PMI).
bool launched_by_mpi();

/// MPI_Init_thread (MPI_THREAD_MULTIPLE) on construction, MPI_Finalize on destruction.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  /// True on every rank if `ok` is true on every rank (an MPI_Allreduce): a bad study on any rank
  /// ends all of them instead of leaving some waiting.
  [[nodiscard]] bool all(bool ok) const;
  /// Ends every rank at once (MPI_Abort), for a fatal error on one of them.
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0, size_ = 1;
};

/// Rank 0: runs the study with ranks 1…K−1 as workers, then tells them to stop. With one rank it
/// is an ordinary run.
RunResult run_study_mpi(Study& study, RunOptions options, const MpiSession& mpi);

/// Ranks ≥ 1: evaluates the samples rank 0 sends until told to stop. Returns normally after a stop;
/// a fatal error is sent to rank 0 (which ends the study) and then rethrown.
void serve_samples(Study& study, const MpiSession& mpi);

}  // namespace rdea::uq
