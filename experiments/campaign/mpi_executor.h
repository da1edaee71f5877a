#pragma once
// The MPI executor of campaigns (issue 19), built into hinfcon-mpi when CMake finds MPI.
// Master–worker self-scheduling: rank 0 holds the jobs, runs --threads of them itself and hands
// the next one to any other rank that asks; a rank asks again with the result of its last run.
// Only rank 0 writes (journal, outputs), so the table is the threaded executor's, byte for byte.
// MPI must be initialised (MPI_THREAD_FUNNELED: only rank 0's main thread calls MPI).
#include "hinfcon/analysis/campaign/executor.h"

namespace hinfcon::cli {

class MpiExecutor final : public campaign::Executor {
 public:
  MpiExecutor(int local_threads, campaign::Evaluate evaluate);
  std::vector<campaign::PointResult> run(const std::vector<campaign::Job>& jobs,
                                         const campaign::Done& done) override;
  std::string describe() const override;
  // The median of the master's own CPU time per message of another rank (receive, decode, journal,
  // reply), for the scheduler model: the median, because the first message to a rank pays for
  // setting up the connection (milliseconds) and the others cost tens of microseconds.
  double service_per_run_s() const;

 private:
  int local_threads_, ranks_;
  campaign::Evaluate evaluate_;
  std::vector<double> service_s_;
};

// The other ranks: ask rank 0 for runs until it says stop; returns the exit code.
int serve_campaign_worker(const campaign::Evaluate& evaluate);
// Rank 0, at exit: answers every worker's next request with stop.
void stop_campaign_workers();
// The rank and size of MPI_COMM_WORLD.
int mpi_rank();
int mpi_size();

}  // namespace hinfcon::cli
