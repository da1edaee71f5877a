#pragma once
// What `hinfcon worst-case` writes: the best disturbance as CSV, the result as JSON (ratio, gain,
// bound, whether it is exceeded, a reproduction command, evaluations, starts, history) and the
// convergence history as a figure.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "hinfcon/analysis/worstcase/disturbance_basis.h"
#include "hinfcon/analysis/worstcase/search.h"

namespace hinfcon::worstcase {

struct ReportContext {
  std::string system;  // DisturbedSystem::describe()
  DisturbanceBasis basis;
  SearchOptions options;
  int threads = 1;
  std::optional<double> bound;  // the γ the gain is held against (linear: ‖G‖∞)
  std::string bound_name;       // how the bound was obtained
  double exceed_tol = 1e-9;     // exceeded when gain > bound (1 + exceed_tol)
  std::string command;          // a command line that reproduces the search
};

// gain > bound (1 + exceed_tol); false without a bound.
bool bound_exceeded(const SearchSummary& s, const ReportContext& context);

// "t,w1,…,wm": pwc as two rows per interval (its start and its end, so a line plot draws the
// steps), fourier on a uniform grid of at least 20 points per period of the highest harmonic.
std::string disturbance_csv(const DisturbanceBasis& basis, const Eigen::VectorXd& c);

std::string worst_case_json(const SearchSummary& s, const ReportContext& context);

// The best gain so far against the evaluation count, with the bound as a line; .svg or .png.
// Throws ConfigError naming the path when gnuplot writes nothing.
void write_history_figure(const std::string& path, const SearchSummary& s,
                          const ReportContext& context);

}  // namespace hinfcon::worstcase
