#include <glog/logging.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon::fit {

Loss parse_loss(const std::string& name) {
  if (name == "none") return Loss::kNone;
  if (name == "huber") return Loss::kHuber;
  if (name == "cauchy") return Loss::kCauchy;
  throw ConfigError("loss: expected none, huber or cauchy, got '" + name + "'");
}

const char* loss_name(Loss loss) {
  switch (loss) {
    case Loss::kHuber:
      return "huber";
    case Loss::kCauchy:
      return "cauchy";
    case Loss::kNone:
      break;
  }
  return "none";
}

namespace {


std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void check_count(const char* option, const std::vector<double>& v,
                 const std::vector<std::string>& names) {
  if (!v.empty() && v.size() != names.size())
    throw ConfigError(std::string(option) + ": expected " + std::to_string(names.size()) +
                      " values (" + joined(names) + "), got " + std::to_string(v.size()));
}

}  // namespace

void FitOptions::validate(const std::vector<std::string>& names) const {
  check_count("init", init, names);
  check_count("lower", lower, names);
  check_count("upper", upper, names);
  for (std::size_t i = 0; i < init.size(); ++i)
    if (!std::isfinite(init[i]))
      throw ConfigError("init: " + names[i] + " must be finite, got " + format_number(init[i]));
  for (std::size_t i = 0; i < lower.size() && i < upper.size(); ++i)
    if (!(lower[i] < upper[i]))
      throw ConfigError("lower/upper: " + names[i] + " needs lower < upper, got [" + format_number(lower[i]) +
                        ", " + format_number(upper[i]) + "]");
  if (loss == Loss::kNone && loss_scale != 0.0)
    throw ConfigError("loss-scale: only meaningful with a robust loss (huber or cauchy)");
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale))
    throw ConfigError("loss-scale: must be positive (or 0 to estimate it), got " + format_number(loss_scale));
  if (max_iterations < 1)
    throw ConfigError("max-iterations: must be at least 1, got " + std::to_string(max_iterations));
}

namespace detail {

void init_logging() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (google::IsGoogleLoggingInitialized()) return;
    // No log files, and no Ceres chatter on stderr: Ceres reports every failure through its
    // return values and summaries, which the fits turn into messages.
    FLAGS_logtostderr = true;
    FLAGS_minloglevel = google::GLOG_FATAL;
    google::InitGoogleLogging("hinfcon");
  });
}

Problem::Problem()
    : loss(std::make_unique<ceres::LossFunctionWrapper>(nullptr, ceres::TAKE_OWNERSHIP)),
      problem([] {
        ceres::Problem::Options o;
        o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
        return o;
      }()) {}

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

void check_finite(const std::vector<double>& v, const std::string& what) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      throw ConfigError(what + ": sample " + std::to_string(k + 1) + " is not finite (" +
                        format_number(v[k]) + ")");
}

void resolve(const FitOptions& opt, const std::vector<std::string>& names, Eigen::VectorXd& init,
             Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  opt.validate(names);
  const auto take = [](const std::vector<double>& given, Eigen::VectorXd& v) {
    if (!given.empty()) v = Eigen::Map<const Eigen::VectorXd>(given.data(), v.size());
  };
  take(opt.lower, lower);
  take(opt.upper, upper);
  for (Eigen::Index i = 0; i < lower.size(); ++i)
    if (!(lower[i] < upper[i]))
      throw ConfigError("lower/upper: " + names[static_cast<std::size_t>(i)] +
                        " needs lower < upper, got [" + format_number(lower[i]) + ", " + format_number(upper[i]) + "]");
  if (!opt.init.empty()) {
    take(opt.init, init);
    for (Eigen::Index i = 0; i < init.size(); ++i)
      if (init[i] < lower[i] || init[i] > upper[i])
        throw ConfigError("init: " + names[static_cast<std::size_t>(i)] + " = " + format_number(init[i]) +
                          " lies outside its bounds [" + format_number(lower[i]) + ", " + format_number(upper[i]) +
                          "]");
  } else {
    init = init.cwiseMax(lower).cwiseMin(upper);  // an automatic guess is moved inside
  }
}

namespace {

// Residuals without the loss, at the current parameter values.
Eigen::VectorXd residuals_of(ceres::Problem& problem) {
  ceres::Problem::EvaluateOptions eval;
  eval.apply_loss_function = false;
  std::vector<double> r;
  problem.Evaluate(eval, nullptr, &r, nullptr, nullptr);
  return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
}

double robust_sigma(const Eigen::VectorXd& r) {
  std::vector<double> v(r.data(), r.data() + r.size());
  const double med = median(v);
  for (double& x : v) x = std::abs(x - med);
  return 1.4826 * median(v);  // MAD → σ for Gaussian residuals
}

ResidualStats stats_of(const Eigen::VectorXd& r) {
  ResidualStats s;
  s.rms = std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));
  s.mean = r.mean();
  s.max_abs = r.cwiseAbs().maxCoeff();
  s.robust_sigma = robust_sigma(r);
  const double med = median(std::vector<double>(r.data(), r.data() + r.size()));
  for (Eigen::Index k = 0; k < r.size(); ++k)
    s.beyond_3_sigma += std::abs(r[k] - med) > 3.0 * s.robust_sigma ? 1 : 0;
  return s;
}

ceres::LossFunction* make_loss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kHuber:
      return new ceres::HuberLoss(scale);
    case Loss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case Loss::kNone:
      break;
  }
  return nullptr;
}

// The 95 %-efficiency tuning constants for Gaussian noise, in units of σ.
double efficiency_constant(Loss loss) { return loss == Loss::kHuber ? 1.345 : 2.3849; }

const char* termination_name(ceres::TerminationType t) {
  switch (t) {
    case ceres::CONVERGENCE:
      return "CONVERGENCE";
    case ceres::NO_CONVERGENCE:
      return "NO_CONVERGENCE";
    case ceres::FAILURE:
      return "FAILURE";
    case ceres::USER_SUCCESS:
      return "USER_SUCCESS";
    case ceres::USER_FAILURE:
      return "USER_FAILURE";
  }
  return "UNKNOWN";
}

}  // namespace

FitSummary solve(Problem& p, double* params, const std::vector<std::string>& names,
                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                 const FitOptions& opt) {
  init_logging();
  const int n = static_cast<int>(names.size());
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(lower[i])) p.problem.SetParameterLowerBound(params, i, lower[i]);
    if (std::isfinite(upper[i])) p.problem.SetParameterUpperBound(params, i, upper[i]);
  }
  FitSummary out;
  out.names = names;
  out.initial = Eigen::Map<const Eigen::VectorXd>(params, n);
  out.lower = lower;
  out.upper = upper;
  out.loss = opt.loss;

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  // Tight tolerances: with N samples, one standard error moves the cost by about 1/N relative,
  // so Ceres' default function tolerance (1e-6) would stop short for N ≳ 1e5.
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto run = [&](Loss loss, double scale) {
    p.loss->Reset(make_loss(loss, scale), ceres::TAKE_OWNERSHIP);
    ceres::Solve(so, &p.problem, &summary);
    out.iterations += static_cast<int>(summary.iterations.size());
  };

  run(Loss::kNone, 0.0);
  if (opt.loss != Loss::kNone) {
    const bool estimate = opt.loss_scale == 0.0;
    const double k = efficiency_constant(opt.loss);
    // A scale of zero would make every residual an outlier; the floor keeps a perfect fit usable.
    const auto scale_now = [&] {
      return std::max(k * robust_sigma(residuals_of(p.problem)), 1e-12);
    };
    out.loss_scale = estimate ? scale_now() : opt.loss_scale;
    run(opt.loss, out.loss_scale);
    if (estimate) {
      out.loss_scale = scale_now();
      run(opt.loss, out.loss_scale);
    }
  }
  out.estimate = Eigen::Map<const Eigen::VectorXd>(params, n);
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.termination = termination_name(summary.termination_type);
  out.brief_report = summary.BriefReport();
  out.full_report = summary.FullReport();
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.residuals = residuals_of(p.problem);
  out.stats = stats_of(out.residuals);
  out.at_bound.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double tol = 1e-9 * (1.0 + std::abs(out.estimate[i]));
    out.at_bound[static_cast<std::size_t>(i)] =
        std::abs(out.estimate[i] - lower[i]) <= tol || std::abs(out.estimate[i] - upper[i]) <= tol;
  }

  return out;
}

void add_covariance(Problem& p, double* params, FitSummary& out, const std::string& what) {
  const int n = static_cast<int>(out.names.size());
  // (JᵀJ)⁻¹ on the unweighted residuals, then the M-estimator factor (fit_options.h).
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.apply_loss_function = false;
  ceres::Covariance covariance(co);
  const std::vector<std::pair<const double*, const double*>> block{{params, params}};
  if (!covariance.Compute(block, &p.problem))
    throw ConfigError(what + ": the data do not determine " + joined(out.names) +
                      " (the Jacobian is rank deficient at the estimate)");
  out.covariance.resize(n, n);
  covariance.GetCovarianceBlock(params, params, out.covariance.data());  // row-major, symmetric
  double sum_psi2 = 0.0, sum_dpsi = 0.0;
  for (Eigen::Index k = 0; k < out.residuals.size(); ++k) {
    const double r = out.residuals[k], s = r * r;
    double rho[3];
    p.loss->Evaluate(s, rho);
    sum_psi2 += rho[1] * rho[1] * s;        // ψ = ρ'(r²) r
    sum_dpsi += rho[1] + 2.0 * s * rho[2];  // ψ' = ρ'(r²) + 2 r² ρ''(r²)
  }
  const double samples = static_cast<double>(out.residuals.size());
  assert(samples > n);  // the fits refuse fewer samples than parameters + 1
  if (!(sum_dpsi > 0.0))
    throw ConfigError(what +
                      ": no standard errors: the robust loss rejects nearly every sample "
                      "(scale " +
                      format_number(out.loss_scale) + " N m); raise --loss-scale");
  const double factor = (sum_psi2 / (samples - n)) / std::pow(sum_dpsi / samples, 2);
  out.covariance *= factor;
  out.std_error = out.covariance.diagonal().cwiseSqrt();
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void check_slope_off_bound(const FitSummary& s, int i, const std::string& what,
                           const std::string& label) {
  const std::string& name = s.names[static_cast<std::size_t>(i)];
  if (s.at_bound[static_cast<std::size_t>(i)])
    throw ConfigError(what + ": the " + label + " " + name + " cannot be identified: the fit " +
                      "drives it onto its bound " + name + " = " + format_number(s.estimate[i]));
}

void check_slope_significant(const FitSummary& s, int i, const std::string& what,
                             const std::string& label) {
  const std::string& name = s.names[static_cast<std::size_t>(i)];
  const double m = s.estimate[i], se = s.std_error[i];
  if (!(m > 3.0 * se))
    throw ConfigError(what + ": the " + label + " " + name + " cannot be identified: " + name +
                      " = " + format_number(m) + " +- " + format_number(se) +
                      " is not distinguishable from zero (the samples it rests on are noise)");
}

}  // namespace detail
}  // namespace hinfcon::fit
