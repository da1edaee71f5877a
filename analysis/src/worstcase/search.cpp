#include "hinfcon/analysis/worstcase/search.h"

#include <nlopt.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <type_traits>

#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"
#include "hinfcon/common/limits.h"

namespace hinfcon::worstcase {
namespace {

using Clock = std::chrono::steady_clock;

struct AlgorithmInfo {
  Algorithm algorithm;
  const char* name;
  nlopt_algorithm nlopt;
  bool local, gradient;
};

constexpr AlgorithmInfo kAlgorithms[] = {
    {Algorithm::kBobyqa, "bobyqa", NLOPT_LN_BOBYQA, true, false},
    {Algorithm::kCobyla, "cobyla", NLOPT_LN_COBYLA, true, false},
    {Algorithm::kNelderMead, "nelder-mead", NLOPT_LN_NELDERMEAD, true, false},
    {Algorithm::kMma, "mma", NLOPT_LD_MMA, true, true},
    {Algorithm::kSlsqp, "slsqp", NLOPT_LD_SLSQP, true, true},
    {Algorithm::kDirectL, "direct-l", NLOPT_GN_DIRECT_L, false, false},
    {Algorithm::kCrs2, "crs2", NLOPT_GN_CRS2_LM, false, false},
    {Algorithm::kIsres, "isres", NLOPT_GN_ISRES, false, false},
    {Algorithm::kMlsl, "mlsl", NLOPT_G_MLSL_LDS, false, false},
};

const AlgorithmInfo& info(Algorithm a) {
  for (const AlgorithmInfo& i : kAlgorithms)
    if (i.algorithm == a) return i;
  throw std::logic_error("worst-case search: algorithm without an entry in kAlgorithms");
}

std::uint64_t splitmix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t start_seed(std::uint64_t seed, int start) {
  return splitmix64(seed + static_cast<std::uint64_t>(start + 1) * 0x9E3779B97F4A7C15ULL);
}

// The NLopt handle, destroyed with its owner; NLopt's return flags become exceptions in check().
struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using Opt = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

Opt make_opt(nlopt_algorithm algorithm, int n) {
  Opt o(nlopt_create(algorithm, static_cast<unsigned>(n)));
  if (!o)
    throw std::runtime_error("NLopt: cannot create an optimiser of dimension " + std::to_string(n));
  return o;
}

void check(nlopt_result r, const char* call) {
  if (r < 0)
    throw std::runtime_error(std::string("NLopt ") + call + ": " + nlopt_result_to_string(r));
}

// State shared by the worker threads: the next start to run, the error and deadline flags, and
// the progress line (which never affects a result).
struct Shared {
  const DisturbedSystem& system;
  const SearchOptions& options;
  Clock::time_point begin;
  std::optional<Clock::time_point> deadline;
  std::atomic<int> next_start{0};
  std::atomic<bool> failed{false};
  std::atomic<long> evaluations{0};
  std::mutex progress_mutex;
  double progress_best = 0.0;       // guarded by progress_mutex
  Clock::time_point last_progress;  // guarded by progress_mutex
  bool warned = false;              // guarded by progress_mutex: the long-work warning was given
  static constexpr double kLongWork = 180.0;  // s

  Shared(const DisturbedSystem& s, const SearchOptions& o) : system(s), options(o) {
    begin = Clock::now();
    last_progress = begin;
    if (o.budget_seconds)
      deadline = begin + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(*o.budget_seconds));
  }

  // `best` is the caller's best so far: an update skipped while another thread holds the lock
  // comes back with the caller's next evaluation.
  void report(double best) {
    if (!options.progress) return;
    std::unique_lock<std::mutex> lock(progress_mutex, std::try_to_lock);
    if (!lock.owns_lock()) return;
    progress_best = std::max(progress_best, best);
    const Clock::time_point now = Clock::now();
    if (std::chrono::duration<double>(now - last_progress).count() < options.progress_interval_s)
      return;
    last_progress = now;
    const double t = std::chrono::duration<double>(now - begin).count();
    const long done = evaluations.load();
    std::string budget;
    // The time left: by the evaluation budget at the rate so far, or by the time budget.
    double left = std::numeric_limits<double>::infinity();
    if (options.budget_evaluations) {
      budget = "/" + std::to_string(*options.budget_evaluations);
      if (done > 0) left = t * static_cast<double>(*options.budget_evaluations - done) / done;
    }
    if (options.budget_seconds) left = std::min(left, *options.budget_seconds - t);
    char estimate[64] = "";
    if (std::isfinite(left)) std::snprintf(estimate, sizeof estimate, ", about %.0f s left", left);
    std::fprintf(stderr, "worst-case: %ld%s evaluations, best gain %.6g (ratio %.6g), %.1f s%s\n",
                 done, budget.c_str(), std::sqrt(progress_best), progress_best, t, estimate);
    if (left > kLongWork && !warned) {
      warned = true;
      std::fprintf(stderr, "worst-case: warning: this search will take about %.3g min more at the "
                           "rate so far; Ctrl-C stops it and removes its temporaries\n",
                   left / 60.0);
    }
  }
};

// One start: the objective on the sphere, its budget, and the best point it has seen (kept here,
// not taken from NLopt, so that a forced stop loses nothing).
struct Start {
  Shared& shared;
  ResponseEvaluator& evaluator;
  nlopt_opt opt = nullptr;
  long cap = std::numeric_limits<long>::max();
  double sqrt_energy = 1.0;

  long evaluations = 0;
  double best = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_c, u, c, g;
  Response best_response;
  std::vector<HistoryPoint> history;  // evaluation counted within this start
  std::string stop_reason;
  std::exception_ptr error;

  Start(Shared& s, ResponseEvaluator& e, int n) : shared(s), evaluator(e), u(n), c(n), g(n) {}

  // Asks NLopt to stop; until it does (MLSL's local runs only see their own budget) every call
  // returns ratio 0 with a zero gradient without evaluating.
  double stopped(unsigned n, double* grad, const char* reason) {
    if (stop_reason.empty()) stop_reason = reason;
    nlopt_force_stop(opt);
    if (grad) std::fill(grad, grad + n, 0.0);
    return 0.0;
  }

  // ratio(y) = total(√E ŷ) / E, ŷ = y/‖y‖; gradient (I − ŷŷᵀ) ∇total / (√E ‖y‖).
  double evaluate(unsigned n, const double* y, double* grad) {
    if (!stop_reason.empty()) return stopped(n, grad, "");
    if (evaluations >= cap) return stopped(n, grad, "evaluation budget");
    if (shared.deadline && Clock::now() >= *shared.deadline) return stopped(n, grad, "deadline");
    if (shared.failed.load()) return stopped(n, grad, "another start failed");
    if (interrupt_signal() != 0) {
      error = std::make_exception_ptr(Interrupted(interrupt_signal()));
      shared.failed.store(true);
      return stopped(n, grad, "interrupted");
    }
    const Eigen::Map<const Eigen::VectorXd> yv(y, n);
    const double r = yv.norm();
    double ratio = 0.0;
    Response response;
    ++evaluations;
    shared.evaluations.fetch_add(1);
    if (r > 0.0) {
      u = yv / r;
      c = sqrt_energy * u;
      try {
        response = evaluator.evaluate(c, grad ? &g : nullptr);
      } catch (...) {  // kept and rethrown by search_worst_case once every thread has stopped
        error = std::current_exception();
        shared.failed.store(true);
        return stopped(n, grad, "error");
      }
      ratio = response.total() / (sqrt_energy * sqrt_energy);
      if (!std::isfinite(ratio) || (grad && !g.allFinite())) {
        error = std::make_exception_ptr(
            std::runtime_error("worst-case search: " + shared.system.describe() +
                               " returned a non-finite response for c = " + format_vector(c)));
        shared.failed.store(true);
        return stopped(n, grad, "error");
      }
      if (grad) {
        Eigen::Map<Eigen::VectorXd> gv(grad, n);
        gv = (g - u * u.dot(g)) / (sqrt_energy * r);
      }
    } else if (grad) {
      std::fill(grad, grad + n, 0.0);
    }
    if (ratio > best) {
      best = ratio;
      best_c = r > 0.0 ? c : Eigen::VectorXd::Zero(n);
      best_response = response;
      history.push_back({evaluations, ratio});
    }
    shared.report(best);
    return ratio;
  }

  static double objective(unsigned n, const double* y, double* grad, void* data) {
    return static_cast<Start*>(data)->evaluate(n, y, grad);
  }
};

void configure_local(nlopt_opt o, const SearchOptions& options) {
  check(nlopt_set_ftol_rel(o, options.ftol_rel), "set_ftol_rel");
  check(nlopt_set_xtol_rel(o, options.xtol_rel), "set_xtol_rel");
}

struct StartResult {
  StartSummary summary;
  Eigen::VectorXd coefficients;
  Response response;
  std::vector<HistoryPoint> history;
  std::exception_ptr error;
};

long evaluation_share(const SearchOptions& o, int start) {
  if (!o.budget_evaluations) return std::numeric_limits<long>::max();
  const long b = *o.budget_evaluations, s = o.starts;
  return b / s + (start < b % s ? 1 : 0);
}

StartResult run_start(Shared& shared, ResponseEvaluator& evaluator, int index) {
  const SearchOptions& o = shared.options;
  const int n = shared.system.basis().size();
  StartResult result;
  result.summary.seed = start_seed(o.seed, index);
  if (shared.deadline && Clock::now() >= *shared.deadline) {
    result.summary.termination = "deadline (not started)";
    result.summary.time_limited = true;
    return result;
  }
  const Clock::time_point t0 = Clock::now();
  result.summary.ran = true;

  std::mt19937_64 rng(result.summary.seed);
  std::normal_distribution<double> normal;
  std::vector<double> y(n);
  for (double& v : y) v = normal(rng);
  const double norm = Eigen::Map<Eigen::VectorXd>(y.data(), n).norm();
  for (double& v : y) v *= 0.5 / norm;
  nlopt_srand(static_cast<unsigned long>(result.summary.seed));

  const AlgorithmInfo& a = info(o.algorithm);
  Opt opt = make_opt(a.nlopt, n);
  Start start(shared, evaluator, n);
  start.opt = opt.get();
  start.cap = evaluation_share(o, index);
  start.sqrt_energy = std::sqrt(o.energy);
  check(nlopt_set_max_objective(opt.get(), &Start::objective, &start), "set_max_objective");
  check(nlopt_set_lower_bounds1(opt.get(), -1.0), "set_lower_bounds");
  check(nlopt_set_upper_bounds1(opt.get(), 1.0), "set_upper_bounds");
  if (start.cap != std::numeric_limits<long>::max())
    check(nlopt_set_maxeval(opt.get(), static_cast<int>(std::min<long>(start.cap, 1L << 30))),
          "set_maxeval");
  if (o.budget_seconds) {
    // A fair share of the wall-clock budget, cut at the common deadline.
    const double share = *o.budget_seconds * std::min(o.threads, o.starts) / o.starts;
    const double left = std::chrono::duration<double>(*shared.deadline - t0).count();
    check(nlopt_set_maxtime(opt.get(), std::max(1e-3, std::min(share, left))), "set_maxtime");
  }
  if (a.local) {
    configure_local(opt.get(), o);
    check(nlopt_set_initial_step1(opt.get(), 0.25), "set_initial_step");
  }
  if (o.algorithm == Algorithm::kMlsl) {
    Opt local = make_opt(info(o.local_algorithm).nlopt, n);
    configure_local(local.get(), o);
    check(nlopt_set_initial_step1(local.get(), 0.25), "set_initial_step");
    check(nlopt_set_local_optimizer(opt.get(), local.get()), "set_local_optimizer");
  }

  double f = 0.0;
  const nlopt_result r = nlopt_optimize(opt.get(), y.data(), &f);
  result.error = start.error;
  if (!start.error && r != NLOPT_FORCED_STOP && r != NLOPT_ROUNDOFF_LIMITED && r != NLOPT_FAILURE)
    check(r, "optimize");
  result.summary.termination =
      !start.stop_reason.empty() ? start.stop_reason : std::string(nlopt_result_to_string(r));
  result.summary.time_limited = start.stop_reason == "deadline" || r == NLOPT_MAXTIME_REACHED;
  result.summary.evaluations = start.evaluations;
  result.summary.ratio = std::max(start.best, 0.0);
  result.summary.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  result.coefficients = start.best_c;
  result.response = start.best_response;
  result.history = std::move(start.history);
  return result;
}

}  // namespace

Algorithm parse_algorithm(const std::string& name) {
  for (const AlgorithmInfo& i : kAlgorithms)
    if (name == i.name) return i.algorithm;
  throw ConfigError("unknown algorithm '" + name + "' (known: " + known_algorithms() + ")");
}

const char* algorithm_name(Algorithm a) { return info(a).name; }

std::string known_algorithms() {
  std::string s;
  for (const AlgorithmInfo& i : kAlgorithms) s += (s.empty() ? "" : ", ") + std::string(i.name);
  return s;
}

bool is_local(Algorithm a) { return info(a).local; }

bool uses_gradient(Algorithm a) { return info(a).gradient; }

void SearchOptions::validate(const DisturbedSystem& system) const {
  if (!budget_evaluations && !budget_seconds)
    throw ConfigError("budget: expected --budget-evals or --budget-seconds (or both), got neither");
  if (budget_evaluations && *budget_evaluations <= 0)
    throw ConfigError("budget-evals: expected a positive number of evaluations, got " +
                      std::to_string(*budget_evaluations));
  if (budget_seconds && !(*budget_seconds > 0.0 && std::isfinite(*budget_seconds)))
    throw ConfigError("budget-seconds: expected a positive finite time, got " +
                      std::to_string(*budget_seconds));
  if (starts < 1) throw ConfigError("starts: expected at least 1, got " + std::to_string(starts));
  if (budget_evaluations && *budget_evaluations < starts)
    throw ConfigError("budget-evals: expected at least one evaluation per start (" +
                      std::to_string(starts) + " starts), got " +
                      std::to_string(*budget_evaluations));
  check_range("threads", limits::kThreads, threads);
  check_range("starts", limits::kStarts, starts);
  if (!(energy > 0.0 && std::isfinite(energy)))
    throw ConfigError("energy: expected a positive finite disturbance energy, got " +
                      std::to_string(energy));
  if (!(ftol_rel >= 0.0) || !(xtol_rel >= 0.0))
    throw ConfigError("ftol_rel, xtol_rel: expected non-negative tolerances");
  if (!(progress_interval_s > 0.0))
    throw ConfigError("progress interval: expected a positive time, got " +
                      std::to_string(progress_interval_s));
  if (algorithm == Algorithm::kMlsl && !is_local(local_algorithm))
    throw ConfigError(
        "local algorithm: expected a local method for mlsl (bobyqa, cobyla, "
        "nelder-mead, mma, slsqp), got " +
        std::string(algorithm_name(local_algorithm)));
  const Algorithm used = algorithm == Algorithm::kMlsl ? local_algorithm : algorithm;
  if (uses_gradient(used) && !system.has_gradient())
    throw ConfigError(std::string("algorithm: ") + algorithm_name(used) +
                      " needs gradients, which " + system.describe() +
                      " does not provide (use a derivative-free method: bobyqa, cobyla, "
                      "nelder-mead, direct-l, crs2, isres)");
}

double SearchSummary::gain() const { return std::sqrt(ratio); }

std::string SearchSummary::brief_report() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "worst case (%s): gain %.10g (energy ratio %.10g) after %ld evaluations in %zu "
                "starts, %.3g s; best from start %d%s",
                algorithm_name(algorithm), gain(), ratio, evaluations, starts.size(), time_s,
                best_start, time_limited ? "; stopped by the time budget" : "");
  return buf;
}

SearchSummary search_worst_case(const DisturbedSystem& system, const SearchOptions& options) {
  options.validate(system);
  Shared shared(system, options);
  std::vector<StartResult> results(options.starts);
  const int threads = std::min(options.threads, options.starts);
  std::vector<std::unique_ptr<ResponseEvaluator>> evaluators;
  // More threads than starts: the spare ones go to the evaluators (the closed loop's
  // finite-difference gradients), evaluator t getting ⌊threads/starts⌋ (+1 for the first
  // threads mod starts); the result does not depend on it (disturbed_system.h).
  for (int t = 0; t < threads; ++t)
    evaluators.push_back(system.make_evaluator(options.threads / threads +
                                               (t < options.threads % threads ? 1 : 0)));
  const auto worker = [&](ResponseEvaluator& evaluator) {
    for (int i = shared.next_start.fetch_add(1); i < options.starts;
         i = shared.next_start.fetch_add(1)) {
      try {
        results[i] = run_start(shared, evaluator, i);
      } catch (...) {  // rethrown below, after the join
        results[i].error = std::current_exception();
      }
      if (results[i].error) shared.failed.store(true);
    }
  };
  if (threads == 1) {
    worker(*evaluators[0]);
  } else {
    std::vector<std::thread> pool;
    std::exception_ptr refused;  // the system would not start another thread
    for (int t = 0; t < threads && !refused; ++t) {
      try {
        pool.emplace_back(worker, std::ref(*evaluators[t]));
      } catch (const std::system_error& e) {
        refused = std::make_exception_ptr(ConfigError(
            "threads: the system refused to start thread " + std::to_string(t + 1) + " of " +
            std::to_string(threads) + " (" + e.what() + "); use fewer --threads"));
        shared.failed.store(true);
      }
    }
    for (std::thread& t : pool) t.join();
    if (refused) std::rethrow_exception(refused);
  }
  for (const StartResult& r : results)
    if (r.error) std::rethrow_exception(r.error);

  SearchSummary s;
  s.algorithm = options.algorithm;
  s.energy = options.energy;
  double best = -1.0;
  for (int i = 0; i < options.starts; ++i) {
    const StartResult& r = results[i];
    s.starts.push_back(r.summary);
    for (const HistoryPoint& h : r.history)
      if (h.ratio > best) {
        best = h.ratio;
        s.history.push_back({s.evaluations + h.evaluation, h.ratio});
      }
    if (r.summary.ran && r.summary.evaluations > 0 &&
        (s.best_start < 0 || r.summary.ratio > s.ratio)) {
      s.best_start = i;
      s.ratio = r.summary.ratio;
      s.coefficients = r.coefficients;
      s.response = r.response;
    }
    s.evaluations += r.summary.evaluations;
    s.time_limited = s.time_limited || r.summary.time_limited;
  }
  s.time_s = std::chrono::duration<double>(Clock::now() - shared.begin).count();
  if (s.best_start < 0) throw ConfigError("worst-case search: no start ran within the time budget");
  return s;
}

}  // namespace hinfcon::worstcase
