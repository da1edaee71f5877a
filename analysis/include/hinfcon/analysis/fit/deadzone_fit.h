#pragma once
// Identification of the dead-zone (47) of one joint, θ = (m_r, b_r, m_l, b_l), from (u, τ)
// samples by (robust) nonlinear least squares in Ceres, residual r = τ − DZ(u; θ).
#include <string>
#include <vector>

#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/analysis/fit/data.h"
#include "hinfcon/analysis/fit/fit_options.h"

namespace hinfcon::fit {

struct DeadzoneFit {
  int joint = 1;
  DeadzoneParams params;  // the estimate
  FitSummary summary;
};

// {"m_r", "b_r", "m_l", "b_l"}: the order of FitOptions::init/lower/upper and of the summary.
std::vector<std::string> deadzone_parameter_names();

// Default bounds: m_r, m_l ≥ 1e-6, b_r ≥ 0, b_l ≤ 0. Automatic initial guess: a straight line
// through the outer half of the samples on each side (u > 0 and u < 0), slope clamped positive.
// Throws ConfigError, and returns no fit, when the data cannot determine the parameters: no
// more samples than parameters (the standard errors need one degree of freedom), non-finite
// values, no sample with u > 0 (or u < 0), fewer than two samples beyond a fitted breakpoint,
// or a slope driven onto its bound or within 3 standard errors of zero; the message names the
// slope that is unidentifiable.
DeadzoneFit fit_deadzone(const DeadzoneSamples& data, const FitOptions& opt = {});

// Samples with u uniform on [b_l − w, b_r + w], w = b_r − b_l, τ = DZ(u) + N(0, noise²); a
// fraction `outliers` of the samples (chosen at random) gets a one-sided gross error
// +U(0.2, 1) · (max τ − min τ), like sensor spikes — one-sided so that it biases a
// least-squares fit. Deterministic for a given seed.
DeadzoneSamples synth_deadzone(const DeadzoneParams& truth, int joint, const SynthOptions& opt);

}  // namespace hinfcon::fit
