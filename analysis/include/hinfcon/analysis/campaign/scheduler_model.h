#pragma once
// A model of the campaign's dynamic scheduler (issue 19), to predict its parallel efficiency on
// more ranks than this machine has from the cost distribution measured here. Master–worker
// self-scheduling as in experiments/campaign/mpi_executor.cpp: rank 0 is the master and also
// runs one worker locally; each of the other ranks asks the master for a run when it is free. A
// request reaches the master after latency/2, waits until the master is free, costs it `service`
// seconds (decoding the result, the journal line, the reply), and the job reaches the worker
// latency/2 later; rank 0's worker takes its next run at once (the master still journals it). A request that finds the master
// idle waits half its polling period first. Runs are dealt in point order.
//   efficiency = Σ cost / (ranks × makespan)
// Costs are drawn with replacement from the measured ones (a bootstrap, SplitMix64 of `seed`).
#include <cstdint>
#include <vector>

namespace hinfcon::campaign {

struct SchedulerModel {
  double latency_s = 50e-6;  // one request + reply on the network
  double service_s = 20e-6;  // the master's work per finished run
  double poll_s = 200e-6;    // an idle master looks for requests every poll_s (waits poll_s/2)
};

struct ScalingPrediction {
  int ranks = 0;
  long runs = 0;
  double serial_s = 0.0;    // Σ cost
  double makespan_s = 0.0;  // the model's wall time
  double efficiency = 0.0;
  double longest_s = 0.0;   // the longest run drawn (a lower bound on the makespan)
};

// Throws ConfigError for no costs, ranks < 1 or runs < 1.
ScalingPrediction predict_scaling(const std::vector<double>& costs, int ranks, long runs,
                                  const SchedulerModel& model, std::uint64_t seed = 1);

}  // namespace hinfcon::campaign
