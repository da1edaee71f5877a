#include "hinfcon/analysis/campaign/executor.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

#include "hinfcon/common/error.h"

namespace hinfcon::campaign {

ThreadExecutor::ThreadExecutor(int threads, Evaluate evaluate)
    : threads_(threads), evaluate_(std::move(evaluate)) {
  if (threads < 1)
    throw ConfigError("--threads: expected at least 1 thread, got " + std::to_string(threads));
}

std::string ThreadExecutor::describe() const {
  return std::to_string(threads_) + (threads_ == 1 ? " thread" : " threads");
}

std::vector<PointResult> ThreadExecutor::run(const std::vector<Job>& jobs, const Done& done) {
  std::vector<PointResult> out(jobs.size());
  std::mutex mutex;
  std::size_t next = 0;
  std::exception_ptr error;  // from `done` (a journal that cannot be written)
  auto worker = [&](int id) {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= jobs.size() || error) return;
        k = next++;
      }
      PointResult r = evaluate_(jobs[k]);
      r.worker = id;
      std::lock_guard<std::mutex> lock(mutex);
      out[k] = r;
      try {
        if (done) done(jobs[k], out[k]);
      } catch (...) {
        if (!error) error = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads_, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int i = 0; i < n; ++i) pool.emplace_back(worker, i);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace hinfcon::campaign
