#pragma once
// Helpers shared by the actuator identifications (not part of the public interface): the fitting
// procedure (bounds, the staged robust solve, residual statistics, the covariance), checks, and
// the outliers of the synthetic data.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <chrono>
#include <memory>
#include <random>
#include <string>

#include "hinfcon/common/error.h"
#include <vector>

#include "hinfcon/analysis/fit/fit_options.h"

namespace hinfcon::fit::detail {

// Wall time since `start`, in s.
double seconds_since(std::chrono::steady_clock::time_point start);

// Calls google::InitGoogleLogging once per program unless somebody already has.
void init_logging();

// A problem whose residual blocks (one residual per sample) all use `loss` (switched between the
// stages of solve) and one parameter block.
struct Problem {
  Problem();
  std::unique_ptr<ceres::LossFunctionWrapper> loss;  // declared first: outlives `problem`
  ceres::Problem problem;
};

// Fits: a least-squares solve; with a robust loss, then the robust solve (at the given scale, or
// at an estimated one, re-estimated once); then the residual statistics. The parameter block
// `params` holds the estimate on return. No covariance yet: see add_covariance.
FitSummary solve(Problem& p, double* params, const std::vector<std::string>& names,
                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, const FitOptions& opt);
// Fills the covariance and standard errors of a solved fit (fit_options.h). Throws ConfigError,
// with `what` naming the data, when the covariance is rank deficient (the data do not determine
// the parameters).
void add_covariance(Problem& p, double* params, FitSummary& summary, const std::string& what);
// Throw ConfigError naming the slope with index i (`label`, e.g. "right slope") as
// unidentifiable when the fit drives it onto its bound (before the covariance), or when it is
// within 3 standard errors of zero (after it).
void check_slope_off_bound(const FitSummary& s, int i, const std::string& what,
                           const std::string& label);
void check_slope_significant(const FitSummary& s, int i, const std::string& what,
                             const std::string& label);

// On entry the fit's automatic initial guess and default bounds; on exit the options' values
// where given. Validates the options against `names`.
void resolve(const FitOptions& opt, const std::vector<std::string>& names, Eigen::VectorXd& init,
             Eigen::VectorXd& lower, Eigen::VectorXd& upper);

// Median of a copy of v (v non-empty).
double median(std::vector<double> v);
// Throws ConfigError unless every value is finite; `what` names the data and column.
void check_finite(const std::vector<double>& v, const std::string& what);

// Adds the one-sided gross error +U(0.2, 1) · (max τ − min τ) to round(fraction · N) samples
// chosen at random.
void add_gross_outliers(std::vector<double>& tau, double fraction, std::mt19937_64& rng);

}  // namespace hinfcon::fit::detail
