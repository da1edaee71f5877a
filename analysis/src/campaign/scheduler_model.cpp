#include "hinfcon/analysis/campaign/scheduler_model.h"

#include <algorithm>
#include <functional>
#include <queue>
#include <string>
#include <utility>

#include "hinfcon/analysis/campaign/sampling.h"
#include "hinfcon/common/error.h"

namespace hinfcon::campaign {

ScalingPrediction predict_scaling(const std::vector<double>& costs, int ranks, long runs,
                                  const SchedulerModel& model, std::uint64_t seed) {
  if (costs.empty()) throw ConfigError("scheduler model: no measured costs");
  if (ranks < 1 || runs < 1)
    throw ConfigError("scheduler model: expected ranks >= 1 and runs >= 1, got " +
                      std::to_string(ranks) + " and " + std::to_string(runs));
  SplitMix64 rng(seed);
  ScalingPrediction p{ranks, runs, 0.0, 0.0, 0.0, 0.0};
  // Workers by the time they become free (rank 0's local worker is worker 0).
  using Free = std::pair<double, int>;
  std::priority_queue<Free, std::vector<Free>, std::greater<Free>> free;
  for (int w = 0; w < ranks; ++w) free.push({0.0, w});
  double master_free = 0.0;
  for (long k = 0; k < runs; ++k) {
    const double c = costs[rng.below(costs.size())];
    p.serial_s += c;
    p.longest_s = std::max(p.longest_s, c);
    const auto [t, w] = free.top();
    free.pop();
    double start;
    if (w == 0) {  // rank 0's own thread takes the next run itself; the master journals it
      start = t;
      master_free = std::max(master_free, t) + model.service_s;
    } else {
      const double arrives = t + 0.5 * model.latency_s;
      const double served = (arrives >= master_free ? arrives + 0.5 * model.poll_s : master_free) +
                            model.service_s;
      master_free = served;
      start = served + 0.5 * model.latency_s;
    }
    const double done = start + c;
    p.makespan_s = std::max(p.makespan_s, done);
    free.push({done, w});
  }
  p.efficiency = p.serial_s / (ranks * p.makespan_s);
  return p;
}

}  // namespace hinfcon::campaign
