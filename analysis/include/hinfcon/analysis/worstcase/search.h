#pragma once
// The worst-case disturbance search: maximise the energy ratio
//   ratio(c) = [∫₀ᵀ ‖z‖² dt + V(x(T)) − V(x(0))] / ∫₀ᵀ ‖w‖² dt
// over the disturbances w = Σ c_j φ_j of a system's DisturbanceBasis at the fixed energy
// ∫‖w‖² = ‖c‖² = E, with NLopt. Its square root is the empirical L² gain, to compare with the
// prescribed γ (for a linear system, with ‖G‖∞: the ratio from x(0) = 0 never exceeds ‖G‖∞²).
//
// Normalisation: on the sphere. The optimiser's variable y ∈ [−1, 1]^N (a box, which the global
// algorithms and BOBYQA need) is mapped to c = √E y/‖y‖, so every y is feasible and no equality
// constraint is needed; ratio(y) is homogeneous of degree 0 (flat along rays), and its gradient
// is (I − ûûᵀ) ∇(∫‖z‖² + V)(c) / (√E ‖y‖), û = y/‖y‖. y = 0 (DIRECT-L's first point) counts as
// ratio 0.
//
// Multistart and determinism: start i uses the seed splitmix64(seed + (i+1)·0x9E3779B97F4A7C15)
// for its random initial point (0.5 û, û uniform on the sphere) and for NLopt's thread-local
// generator (CRS2, ISRES, MLSL). With an evaluation budget each start gets its fixed share
// (⌊B/S⌋, the first B mod S starts one more), so every start is a pure function of (seed, i);
// the best is the largest ratio, ties to the lowest i, and the history is laid out as if the
// starts ran one after another. The result is therefore bit-identical for any thread count. A
// seconds budget stops starts at a wall-clock deadline and is not reproducible.
//
// Threads: min(threads, starts) workers take the starts in turn, each with its own evaluator
// (DisturbedSystem::make_evaluator). Threads beyond the starts go to the evaluators, which may
// spread one evaluation over them (the closed loop's finite-difference gradient); a derivative-free
// start is sequential, so with fewer starts than threads a BOBYQA search leaves threads idle:
// give at least as many starts as threads.
//
// Each start keeps the best point it evaluated, whatever NLopt returns: a forced stop (budget,
// deadline), NLopt's round-off limit or its generic failure (e.g. SLSQP's subproblem) end the
// start and are named in its termination; invalid arguments are an error.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/analysis/worstcase/disturbed_system.h"

namespace hinfcon::worstcase {

enum class Algorithm {
  kBobyqa,      // local, derivative-free (NLOPT_LN_BOBYQA)
  kCobyla,      // local, derivative-free (NLOPT_LN_COBYLA)
  kNelderMead,  // local, derivative-free (NLOPT_LN_NELDERMEAD)
  kMma,         // local, gradient (NLOPT_LD_MMA)
  kSlsqp,       // local, gradient (NLOPT_LD_SLSQP)
  kDirectL,     // global, derivative-free, deterministic: ignores the start (NLOPT_GN_DIRECT_L)
  kCrs2,        // global, derivative-free (NLOPT_GN_CRS2_LM)
  kIsres,       // global, derivative-free (NLOPT_GN_ISRES)
  kMlsl,        // global multi-level single-linkage around a local method (NLOPT_G_MLSL_LDS)
};
// "bobyqa", "cobyla", "nelder-mead", "mma", "slsqp", "direct-l", "crs2", "isres", "mlsl";
// throws ConfigError "unknown algorithm 'x' (known: …)".
Algorithm parse_algorithm(const std::string& name);
const char* algorithm_name(Algorithm a);
std::string known_algorithms();  // "bobyqa, cobyla, …"
bool is_local(Algorithm a);
bool uses_gradient(Algorithm a);

struct SearchOptions {
  Algorithm algorithm = Algorithm::kBobyqa;
  Algorithm local_algorithm = Algorithm::kBobyqa;  // mlsl only; a local method
  int starts = 4;
  // At least one of the two; both: whichever is reached first. Evaluations count over all starts.
  std::optional<long> budget_evaluations;
  std::optional<double> budget_seconds;
  int threads = 1;
  std::uint64_t seed = 1;
  double energy = 1.0;  // E = ∫‖w‖²; a linear system's ratio does not depend on it
  // Local stopping tests (NLopt's ftol_rel, xtol_rel); a start ends earlier than its budget when
  // they are met.
  double ftol_rel = 1e-12;
  double xtol_rel = 1e-10;
  // A line on stderr at most every progress_interval_s, the first one after that long (so a
  // short search prints nothing).
  bool progress = false;
  double progress_interval_s = 2.0;

  // Throws ConfigError naming the option: "budget: expected --budget-evals or --budget-seconds",
  // "budget-evals: expected a positive number, got -3", "mma needs gradients, which <system>
  // does not provide", ….
  void validate(const DisturbedSystem& system) const;
};

struct StartSummary {
  std::uint64_t seed = 0;
  bool ran = false;  // false: skipped because the deadline had passed
  long evaluations = 0;
  double ratio = 0.0;         // best of this start
  std::string termination;    // NLopt's result, or "deadline", "evaluation budget"
  bool time_limited = false;  // ended by the seconds budget (its share or the deadline)
  double time_s = 0.0;
};

struct HistoryPoint {
  long evaluation = 0;  // 1-based, counted over the starts in order
  double ratio = 0.0;   // best ratio so far
};

struct SearchSummary {
  Eigen::VectorXd coefficients;  // the best c, ‖c‖² = E
  Response response;             // its response
  double energy = 1.0;           // E
  double ratio = 0.0;            // response.total() / E
  int best_start = -1;
  long evaluations = 0;
  std::vector<StartSummary> starts;
  std::vector<HistoryPoint> history;  // one point per improvement of the best
  double time_s = 0.0;
  bool time_limited = false;  // some start was ended (or skipped) by the seconds budget
  Algorithm algorithm = Algorithm::kBobyqa;

  double gain() const;  // √ratio
  std::string brief_report() const;
};

// Runs the search. Throws ConfigError for invalid options, and rethrows the first exception a
// start's evaluation raised (lowest start index), after all threads have stopped.
SearchSummary search_worst_case(const DisturbedSystem& system, const SearchOptions& options);

}  // namespace hinfcon::worstcase
