#pragma once
/// \file mpi.hpp
/// The MPI backend of the study engine (built when AUVDX_WITH_MPI finds MPI; core has no MPI
/// dependency). `mpirun -np N auvdx STUDY …`: every rank runs the same command; each study
/// (engine.hpp run_study) is collective.
///
/// Scheduling (master–worker, as Dakota's message-passing evaluation scheduler). Rank 0 owns
/// the list of points still to evaluate (what the store does not hold) and hands them out
/// dynamically, several per message: a batch has max(1, min(256, remaining / (4 N))) points
/// (guided self-scheduling, Polychronopoulos & Kuck 1987: big batches while much is left, so
/// messages stay rare; small ones at the end, so the ranks finish together), and each worker
/// has two batches queued (it never waits for rank 0 between batches). Each rank
/// evaluates its batch with TBB threads (--jobs) and sends back the encoded results; rank 0
/// also evaluates batches itself (its main thread) while a communication thread serves the
/// workers, decodes their results and commits every point (store insert, progress): rank 0
/// alone writes. A stop request on rank 0 ends the hand-out; batches in flight are still
/// committed. After the study rank 0 broadcasts every result and the outcome, so all ranks
/// continue identically (same bytes as one process, for any N).
///
/// Failure. A rank that dies ends the job (mpirun reports which rank and why and stops the
/// others); every point rank 0 committed is in the store, so the same command resumes.
#include <memory>
#include <string>

#include "auvdx/core/engine.hpp"

namespace auvdx::studies {

/// True when this auvdx was built with MPI.
bool mpi_available();

/// True when this process was started by mpirun/mpiexec (OpenMPI, PMIx or MPICH
/// environment); the number of processes of the job, 0 when not started so.
int mpirun_world_size();

/// This process's rank in the mpirun job from the same environment (before MPI_Init, which a
/// command that does not distribute never calls); 0 when not started by mpirun.
int mpirun_rank();

/// Removes the job's variables from this process's environment, so mpirun_world_size() is 0
/// here and in the processes it starts (merge runs an auvdx command: it must not join the job
/// as a rank). For commands that run on rank 0 alone.
void leave_mpirun_job();

class MpiBackend final : public Backend {
 public:
  /// Initialises MPI (thread level "serialized"); finalises in the destructor. Throws
  /// std::runtime_error when built without MPI.
  MpiBackend(int& argc, char**& argv);
  ~MpiBackend() override;
  MpiBackend(const MpiBackend&) = delete;
  MpiBackend& operator=(const MpiBackend&) = delete;

  std::size_t execute(const EngineJob& job, const EngineOptions& opt) override;
  bool writer() const override { return rank_ == 0; }
  int processes() const override { return size_; }
  void broadcast(std::string& bytes) override;

  int rank() const { return rank_; }
  /// Ends every rank of the job with `code` (after an error on one rank).
  [[noreturn]] void abort(int code);

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace auvdx::studies
