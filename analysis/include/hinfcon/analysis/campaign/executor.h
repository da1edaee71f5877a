#pragma once
// Executors of a campaign (issue 19): they run jobs (one closed-loop run each) in any order on
// any number of workers and hand every result back in the jobs' order, so the outputs do not
// depend on the executor. Dynamic load balancing: a worker takes the next job when it is free
// (runs differ in cost by orders of magnitude: folds stop early). Here the threads of one
// process; experiments/campaign/mpi_executor.cpp spreads the same jobs over MPI ranks.
#include <functional>
#include <string>
#include <vector>

#include "hinfcon/analysis/campaign/point_result.h"

namespace hinfcon::campaign {

// One closed-loop run: the scenario's TOML text, the law and the true actuator. `key` names the
// run in the journal (campaign.h: the hash of the scenario, controller, actuator and version).
struct Job {
  std::size_t id = 0;  // position in the batch
  std::string key, controller, actuator, scenario_text;
};

// Runs a job; must not throw (failures are outcomes).
using Evaluate = std::function<PointResult(const Job&)>;
// Called once per finished job, never concurrently, in completion order.
using Done = std::function<void(const Job&, const PointResult&)>;

class Executor {
 public:
  virtual ~Executor() = default;
  // Runs every job; the result of jobs[k] in position k.
  virtual std::vector<PointResult> run(const std::vector<Job>& jobs, const Done& done) = 0;
  // "4 threads", "2 MPI ranks × 1 thread", for the progress lines.
  virtual std::string describe() const = 0;
};

class ThreadExecutor final : public Executor {
 public:
  ThreadExecutor(int threads, Evaluate evaluate);
  std::vector<PointResult> run(const std::vector<Job>& jobs, const Done& done) override;
  std::string describe() const override;

 private:
  int threads_;
  Evaluate evaluate_;
};

}  // namespace hinfcon::campaign
