#pragma once
// Identification of the backlash (51) of one joint, θ = (m, b_r, b_l), from a time series
// (t, u, τ). The hysteresis is simulated, not ignored: the model output is the play operator
// (backlash_step) run along the recorded u series, started from the first measured torque
// clamped into the band at u(0). Its derivatives with respect to θ come from running the same
// template code on ceres::Jet.
#include <string>
#include <vector>

#include "hinfcon/actuator/backlash.h"
#include "hinfcon/analysis/fit/data.h"
#include "hinfcon/analysis/fit/fit_options.h"

namespace hinfcon::fit {

struct BacklashFit {
  BacklashParams params;  // the estimate
  FitSummary summary;
  std::vector<double> tau_fit;  // the simulated play output at the estimate, per sample
};

// {"m", "b_r", "b_l"}: the order of FitOptions::init/lower/upper and of the summary.
std::vector<std::string> backlash_parameter_names();

// The play operator output along u, from τ(0) = clamp(tau0, m(u0 − b_r), m(u0 − b_l)).
std::vector<double> simulate_backlash(const BacklashParams& p, const std::vector<double>& u,
                                      double tau0);

// Default bounds: m ≥ 1e-6, b_r ≥ 0, b_l ≤ 0. Automatic initial guess: m from a straight line
// through all samples, b_r and b_l the medians of u − τ/m over the samples where u rises and
// falls. Throws ConfigError, and returns no fit, for no more samples than parameters,
// non-finite values, time stamps that do not increase strictly, a u series that never rises or
// never falls, a fitted play engaged on a branch at fewer than two samples (the message names
// b_r or b_l as unidentifiable), or a slope m on its bound or within 3 standard errors of zero.
BacklashFit fit_backlash(const BacklashSeries& data, const FitOptions& opt = {});

// A reversing sinusoid u = A sin(2π t / 2 s) with A = 2 (b_r − b_l), three periods sampled
// uniformly, τ = BL(u) from τ(0) = 0 plus N(0, noise²) noise, and a fraction `outliers` of the
// samples with a one-sided gross error +U(0.2, 1) · (max τ − min τ). Deterministic for a seed.
BacklashSeries synth_backlash(const BacklashParams& truth, const SynthOptions& opt);

}  // namespace hinfcon::fit
