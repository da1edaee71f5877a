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
    const double half = w == 0 ? 0.0 : 0.5 * model.latency_s;
    const double served = std::max(t + half, master_free) + model.service_s;
    master_free = served;
    const double done = served + half + c;
    p.makespan_s = std::max(p.makespan_s, done);
    free.push({done, w});
  }
  p.efficiency = p.serial_s / (ranks * p.makespan_s);
  return p;
}

}  // namespace hinfcon::campaign
