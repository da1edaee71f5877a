#include "hinfcon/analysis/fit/deadzone_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon::fit {


namespace {

constexpr int kParams = 4;

// r = τ − DZ(u; θ) (47), θ = [m_r, b_r, m_l, b_l].
struct DeadzoneResidual {
  double u, tau;
  template <class T>
  bool operator()(const T* theta, T* r) const {
    r[0] = T(tau) - deadzone(theta[0], theta[1], theta[2], theta[3], T(u));
    return true;
  }
};

// Least-squares line τ = α + β u through the samples with u in the outer half of one side, as
// (slope, breakpoint) = (β, −α/β); falls back to slope 1 when the line is not increasing.
Eigen::Vector2d side_guess(const DeadzoneSamples& d, double sign) {
  std::vector<double> side;
  for (double u : d.u)
    if (sign * u > 0.0) side.push_back(sign * u);
  const double cut = detail::median(side);
  double n = 0, su = 0, st = 0, suu = 0, sut = 0;
  for (std::size_t k = 0; k < d.u.size(); ++k)
    if (sign * d.u[k] >= cut) {
      n += 1;
      su += d.u[k];
      st += d.tau[k];
      suu += d.u[k] * d.u[k];
      sut += d.u[k] * d.tau[k];
    }
  const double det = n * suu - su * su;
  const double slope = det > 0.0 ? (n * sut - su * st) / det : 0.0;
  if (!(slope > 0.0)) return {1.0, 0.5 * sign * cut};
  const double intercept = (st - slope * su) / n;
  return {slope, -intercept / slope};
}

}  // namespace

std::vector<std::string> deadzone_parameter_names() { return {"m_r", "b_r", "m_l", "b_l"}; }

DeadzoneFit fit_deadzone(const DeadzoneSamples& data, const FitOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const std::string what = "dead-zone fit, joint " + std::to_string(data.joint);
  const std::vector<std::string> names = deadzone_parameter_names();
  if (data.u.size() != data.tau.size())
    throw ConfigError(what + ": " + std::to_string(data.u.size()) + " values of u but " +
                      std::to_string(data.tau.size()) + " of tau");
  if (data.u.size() <= kParams)
    throw ConfigError(what + ": " + std::to_string(data.u.size()) + " samples for " +
                      std::to_string(kParams) +
                      " parameters (m_r, b_r, m_l, b_l): at least one more sample than "
                      "parameters is needed");
  detail::check_finite(data.u, what + ", column u");
  detail::check_finite(data.tau, what + ", column tau");
  const auto beyond = [&](double sign, double breakpoint) {
    return std::count_if(data.u.begin(), data.u.end(),
                         [&](double u) { return sign * (u - breakpoint) > 0.0; });
  };
  // (47) has b_l < 0 < b_r, so a sample on the right branch has u > 0 and one on the left u < 0.
  if (beyond(1.0, 0.0) == 0)
    throw ConfigError(what +
                      ": no sample has u > 0, so none lies beyond the right breakpoint "
                      "b_r > 0: the right slope m_r cannot be identified");
  if (beyond(-1.0, 0.0) == 0)
    throw ConfigError(what +
                      ": no sample has u < 0, so none lies beyond the left breakpoint "
                      "b_l < 0: the left slope m_l cannot be identified");

  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d right = side_guess(data, 1.0), left = side_guess(data, -1.0);
  Eigen::VectorXd init(kParams), lower(kParams), upper(kParams);
  init << right[0], right[1], left[0], left[1];
  lower << 1e-6, 0.0, 1e-6, -inf;
  upper << inf, inf, inf, 0.0;
  detail::resolve(opt, names, init, lower, upper);

  detail::Problem p;
  double theta[kParams];
  Eigen::Vector4d::Map(theta) = init;
  for (std::size_t k = 0; k < data.u.size(); ++k)
    p.problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeadzoneResidual, 1, kParams>(
                                   new DeadzoneResidual{data.u[k], data.tau[k]}),
                               p.loss.get(), theta);
  DeadzoneFit out;
  out.joint = data.joint;
  out.summary = detail::solve(p, theta, names, lower, upper, opt);
  out.params = {theta[0], theta[1], theta[2], theta[3]};
  // Each branch of (47) is a line in (u, τ): two samples beyond its breakpoint at the least.
  const auto right_count = beyond(1.0, out.params.b_r), left_count = beyond(-1.0, out.params.b_l);
  if (right_count < 2)
    throw ConfigError(what + ": only " + std::to_string(right_count) +
                      " sample(s) beyond the fitted right breakpoint b_r = " + format_number(out.params.b_r) +
                      ": the right slope m_r cannot be identified");
  if (left_count < 2)
    throw ConfigError(what + ": only " + std::to_string(left_count) +
                      " sample(s) beyond the fitted left breakpoint b_l = " + format_number(out.params.b_l) +
                      ": the left slope m_l cannot be identified");
  detail::check_slope_off_bound(out.summary, 0, what, "right slope");
  detail::check_slope_off_bound(out.summary, 2, what, "left slope");
  detail::add_covariance(p, theta, out.summary, what);
  detail::check_slope_significant(out.summary, 0, what, "right slope");
  detail::check_slope_significant(out.summary, 2, what, "left slope");
  out.summary.time_s = detail::seconds_since(start);
  return out;
}

DeadzoneSamples synth_deadzone(const DeadzoneParams& truth, int joint, const SynthOptions& opt) {
  truth.validate("synthetic dead-zone");
  opt.validate();
  std::mt19937_64 rng(opt.seed);
  const double w = truth.b_r - truth.b_l;
  std::uniform_real_distribution<double> command(truth.b_l - w, truth.b_r + w);
  std::normal_distribution<double> noise(0.0, 1.0);
  DeadzoneSamples d;
  d.joint = joint;
  for (int k = 0; k < opt.samples; ++k) {
    d.u.push_back(command(rng));
    d.tau.push_back(deadzone(truth, d.u.back()) + opt.noise * noise(rng));
  }
  detail::add_gross_outliers(d.tau, opt.outliers, rng);
  return d;
}

}  // namespace hinfcon::fit
