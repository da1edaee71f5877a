#include "hinfcon/analysis/fit/backlash_fit.h"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon::fit {


namespace {

constexpr int kParams = 3;
using Jet = ceres::Jet<double, kParams>;

// The play (51) along u from clamp(tau0, band at u[0]), for T = double or Jet: the same template
// backlash_step as the actuator model.
template <class T>
void run_play(const T& m, const T& b_r, const T& b_l, const std::vector<double>& u, double tau0,
              std::vector<T>& out) {
  out.resize(u.size());
  T prev(tau0);
  for (std::size_t k = 0; k < u.size(); ++k)
    prev = out[k] = backlash_step(m, b_r, b_l, prev, T(u[k]));
}

// The simulated play output and its derivatives at the parameters last asked for. Every residual
// block of one evaluation asks at the same parameters, so the series is simulated once per
// evaluation (the solver runs single-threaded: Ceres' default num_threads = 1).
class PlaySimulation {
 public:
  PlaySimulation(const std::vector<double>& u, double tau0) : u_(u), tau0_(tau0) {}
  const Jet& at(const double* theta, std::size_t k) {
    if (!valid_ || std::memcmp(theta, last_, sizeof last_) != 0) {
      std::memcpy(last_, theta, sizeof last_);
      run_play(Jet(theta[0], 0), Jet(theta[1], 1), Jet(theta[2], 2), u_, tau0_, out_);
      valid_ = true;
    }
    return out_[k];
  }

 private:
  const std::vector<double>& u_;
  double tau0_;
  double last_[kParams] = {};
  bool valid_ = false;
  std::vector<Jet> out_;
};

// r_k = τ_k − BL(u_0..u_k; θ), θ = [m, b_r, b_l].
class PlayResidual final : public ceres::SizedCostFunction<1, kParams> {
 public:
  PlayResidual(PlaySimulation* sim, std::size_t k, double tau) : sim_(sim), k_(k), tau_(tau) {}
  bool Evaluate(double const* const* theta, double* r, double** jacobians) const override {
    const Jet& y = sim_->at(theta[0], k_);
    r[0] = tau_ - y.a;
    if (jacobians != nullptr && jacobians[0] != nullptr)
      for (int i = 0; i < kParams; ++i) jacobians[0][i] = -y.v[i];
    return true;
  }

 private:
  PlaySimulation* sim_;
  std::size_t k_;
  double tau_;
};

}  // namespace

std::vector<std::string> backlash_parameter_names() { return {"m", "b_r", "b_l"}; }

std::vector<double> simulate_backlash(const BacklashParams& p, const std::vector<double>& u,
                                      double tau0) {
  std::vector<double> out;
  run_play(p.m, p.b_r, p.b_l, u, tau0, out);
  return out;
}

namespace {

// Equal column lengths, more samples than parameters, finite values, strictly increasing time,
// and u rising and falling somewhere (else b_r or b_l cannot be identified).
void check_backlash_series(const BacklashSeries& data, const std::string& what) {
  const std::size_t n = data.t.size();
  if (data.u.size() != n || data.tau.size() != n)
    throw ConfigError(what + ": columns of different lengths: t " + std::to_string(n) + ", u " +
                      std::to_string(data.u.size()) + ", tau " + std::to_string(data.tau.size()));
  if (n <= kParams)
    throw ConfigError(what + ": " + std::to_string(n) + " samples for " + std::to_string(kParams) +
                      " parameters (m, b_r, b_l): at least one more sample than parameters is "
                      "needed");
  detail::check_finite(data.t, what + ", column t");
  detail::check_finite(data.u, what + ", column u");
  detail::check_finite(data.tau, what + ", column tau");
  for (std::size_t k = 1; k < n; ++k)
    if (!(data.t[k] > data.t[k - 1]))
      throw ConfigError(what + ": time stamps must increase strictly, sample " +
                        std::to_string(k + 1) + " has t = " + format_number(data.t[k]) +
                        " after t = " + format_number(data.t[k - 1]));
  double n_up = 0, n_down = 0;
  for (std::size_t k = 1; k < n; ++k) {
    n_up += data.u[k] > data.u[k - 1] ? 1 : 0;
    n_down += data.u[k] < data.u[k - 1] ? 1 : 0;
  }
  if (n_up == 0)
    throw ConfigError(what +
                      ": u never rises, so the right branch is never engaged: b_r cannot "
                      "be identified");
  if (n_down == 0)
    throw ConfigError(what +
                      ": u never falls, so the left branch is never engaged: b_l cannot "
                      "be identified");
}

// Automatic guess (m, b_r, b_l): the slope of a straight line through all samples, then the
// offsets, the medians of u − τ/m over the samples where u rises / falls.
Eigen::VectorXd backlash_guess(const BacklashSeries& data) {
  const std::size_t n = data.t.size();
  const Eigen::Map<const Eigen::VectorXd> u(data.u.data(), static_cast<Eigen::Index>(n)),
      tau(data.tau.data(), static_cast<Eigen::Index>(n));
  const double du2 = (u.array() - u.mean()).square().sum();
  const double slope =
      du2 > 0.0 ? ((u.array() - u.mean()) * (tau.array() - tau.mean())).sum() / du2 : 0.0;
  const double m0 = slope > 0.0 ? slope : 1.0;
  std::vector<double> rising, falling;
  for (std::size_t k = 1; k < n; ++k) {
    if (data.u[k] > data.u[k - 1]) rising.push_back(data.u[k] - data.tau[k] / m0);
    if (data.u[k] < data.u[k - 1]) falling.push_back(data.u[k] - data.tau[k] / m0);
  }
  Eigen::VectorXd init(kParams);
  init << m0, std::max(detail::median(rising), 1e-3), std::min(detail::median(falling), -1e-3);
  return init;
}

// Engaged on a branch: the play output sits on that edge of the band, at two samples at least.
void check_branches_engaged(const BacklashFit& fit, const BacklashSeries& data,
                            const std::string& what) {
  int right = 0, left = 0;
  for (std::size_t k = 0; k < data.u.size(); ++k) {
    right += fit.tau_fit[k] == fit.params.m * (data.u[k] - fit.params.b_r) ? 1 : 0;
    left += fit.tau_fit[k] == fit.params.m * (data.u[k] - fit.params.b_l) ? 1 : 0;
  }
  if (right < 2)
    throw ConfigError(what + ": the fitted play is on the right (rising) branch at " +
                      std::to_string(right) + " sample(s): b_r cannot be identified");
  if (left < 2)
    throw ConfigError(what + ": the fitted play is on the left (falling) branch at " +
                      std::to_string(left) + " sample(s): b_l cannot be identified");
}

}  // namespace

BacklashFit fit_backlash(const BacklashSeries& data, const FitOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const std::string what = "backlash fit";
  const std::vector<std::string> names = backlash_parameter_names();
  check_backlash_series(data, what);
  const std::size_t n = data.t.size();
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd init = backlash_guess(data), lower(kParams), upper(kParams);
  lower << 1e-6, 0.0, -inf;
  upper << inf, inf, 0.0;
  detail::resolve(opt, names, init, lower, upper);

  PlaySimulation sim(data.u, data.tau[0]);
  detail::Problem p;
  double theta[kParams];
  Eigen::Vector3d::Map(theta) = init;
  for (std::size_t k = 0; k < n; ++k)
    p.problem.AddResidualBlock(new PlayResidual(&sim, k, data.tau[k]), p.loss.get(), theta);
  BacklashFit out;
  out.summary = detail::solve(p, theta, names, lower, upper, opt);
  out.params = {theta[0], theta[1], theta[2]};
  out.tau_fit = simulate_backlash(out.params, data.u, data.tau[0]);
  check_branches_engaged(out, data, what);
  detail::check_slope_off_bound(out.summary, 0, what, "slope");
  detail::add_covariance(p, theta, out.summary, what);
  detail::check_slope_significant(out.summary, 0, what, "slope");
  out.summary.time_s = detail::seconds_since(start);
  return out;
}

BacklashSeries synth_backlash(const BacklashParams& truth, const SynthOptions& opt) {
  truth.validate("synthetic backlash");
  opt.validate();
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double amplitude = 2.0 * (truth.b_r - truth.b_l), period = 2.0, span = 3.0 * period;
  BacklashSeries s;
  for (int k = 0; k < opt.samples; ++k) {
    const double t = opt.samples > 1 ? span * k / (opt.samples - 1) : 0.0;
    s.t.push_back(t);
    s.u.push_back(amplitude * std::sin(2.0 * M_PI * t / period));
  }
  s.tau = simulate_backlash(truth, s.u, 0.0);
  for (double& tau : s.tau) tau += opt.noise * noise(rng);
  detail::add_gross_outliers(s.tau, opt.outliers, rng);
  return s;
}

}  // namespace hinfcon::fit
