#pragma once
// What the actuator identifications (deadzone_fit.h, backlash_fit.h) take and report: a robust
// loss with its scale, an initial guess and bounds; estimates with standard errors from
// ceres::Covariance, residual statistics and the solver's termination report.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace hinfcon::fit {

enum class Loss { kNone, kHuber, kCauchy };
// "none" | "huber" | "cauchy"; throws ConfigError for anything else.
Loss parse_loss(const std::string& name);
const char* loss_name(Loss loss);

struct FitOptions {
  Loss loss = Loss::kNone;
  // Scale a of the robust loss in residual units (N m): Huber is quadratic for |r| ≤ a and linear
  // beyond, Cauchy is a² log(1 + r²/a²). 0 means estimated: a = k σ̂, σ̂ = 1.4826 · MAD of the
  // residuals of a preliminary fit, k = 1.345 (Huber) or 2.3849 (Cauchy), the constants that give
  // 95 % efficiency for Gaussian noise; the fit is then repeated once with σ̂ re-estimated.
  // Huber bounds the pull of a gross error but does not remove it: a fraction ε of one-sided
  // outliers still shifts the fit by about ε·a in τ, which shows as several standard errors once
  // N ≳ 1e4. Cauchy (redescending) all but ignores them.
  double loss_scale = 0.0;
  // Physical parameters in the order of the fit's names; empty means automatic (see each fit).
  // Infinite bounds are allowed. For the dead-zone they apply to every joint.
  std::vector<double> init, lower, upper;
  int max_iterations = 200;

  // Throws ConfigError naming the bad option, e.g. "init: expected 4 values (m_r, b_r, m_l, b_l),
  // got 3", or "init: b_r = -1 lies outside its bounds [0, inf]".
  void validate(const std::vector<std::string>& names) const;
};

struct ResidualStats {
  double rms = 0.0, mean = 0.0, max_abs = 0.0;
  double robust_sigma = 0.0;  // 1.4826 · median |r − median r|: σ for Gaussian noise
  int beyond_3_sigma = 0;     // samples with |r − median r| > 3 robust_sigma (likely outliers)
};

struct FitSummary {
  std::vector<std::string> names;
  Eigen::VectorXd initial, estimate, lower, upper;
  // Standard errors and covariance of the estimate: for the M-estimator with loss ρ,
  //   Cov = [Σψ(r)²/(N − p)] / [Σψ'(r)/N]² · (JᵀJ)⁻¹,   ψ = ∂(½ρ(r²))/∂r,
  // (Huber 1981, §7.6) with (JᵀJ)⁻¹ from ceres::Covariance on the unweighted residuals; for the
  // trivial loss this is the usual s²(JᵀJ)⁻¹, s² = Σr²/(N − p).
  Eigen::VectorXd std_error;
  Eigen::MatrixXd covariance;
  std::vector<bool> at_bound;  // estimate on a bound: its standard error is not meaningful
  Loss loss = Loss::kNone;
  double loss_scale = 0.0;    // the scale used (given or estimated); 0 for the trivial loss
  Eigen::VectorXd residuals;  // measured − model at the estimate, one per sample
  ResidualStats stats;
  bool converged = false;
  std::string termination;  // Ceres' termination type of the final solve
  std::string brief_report, full_report;
  int iterations = 0;                           // all solves (preliminary ones included)
  double initial_cost = 0.0, final_cost = 0.0;  // ½ Σ ρ(r²) of the final solve
  double time_s = 0.0;  // wall time of the whole fit: set-up, solves, checks, covariance

  int samples() const { return static_cast<int>(residuals.size()); }
};

}  // namespace hinfcon::fit
