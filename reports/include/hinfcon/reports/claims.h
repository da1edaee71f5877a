#pragma once
// Verdict rules: each turns measured data into a Claim whose verdict is computed, never written
// down. The experiments of `hinfcon reproduce` call them; tests feed them failing data.
#include <string>
#include <vector>

#include "hinfcon/reports/report.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::reports {

// What a rule needs to fill in besides the verdict.
struct ClaimText {
  std::string claim, reference, experiment;
};

// ---- measures of a trajectory ----

// A signal's time series (component k of a vector signal).
struct Series {
  std::vector<double> t, y;
};
Series series_of(const Trajectory& tr, Signal s, int k = 0);
// Euclidean norm over the components of a signal (throws ConfigError if the run has none).
Series norm_of(const Trajectory& tr, Signal s);
// √(Σ_k ‖s_k‖²) over several signals at each sample:
// ‖(θ̃ᵀ, μᵀ)‖ = stacked_norm({Signal::kThetaError, Signal::kMu}).
Series stacked_norm(const Trajectory& tr, const std::vector<Signal>& signals);
// RMS of y over t ≥ t_from (samples; throws ConfigError if there is none).
double rms_from(const Series& s, double t_from);
// Maximum of |y| over t ≥ t_from.
double max_abs_from(const Series& s, double t_from);
// Maximum of y and the time at which it is attained.
struct Extremum {
  double value = 0.0, t = 0.0;
};
Extremum maximum(const Series& s);

// Least-squares line log10 y = intercept + slope log10 x, with the standard error of the slope
// (zero for two points). Throws ConfigError for fewer than two points or a non-positive value.
struct LogLogFit {
  double slope = 0.0, intercept = 0.0, slope_se = 0.0;
  int points = 0;
};
LogLogFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y);

// ---- rules ----

// "→ 0" (45) seen on a finite horizon: the envelope of |y| (its maximum over consecutive windows
// of `window` seconds from t_from to the end) is fitted as a power of time, env ∝ t^slope, on
// log–log axes. Holds when the envelope decreases significantly, slope + 2 SE < 0, and by at least
// 20 % from the first window to the last; a persistent error (a flat envelope) fails. Measured:
// the slope and the envelopes of the first and last windows.
struct Envelope {
  std::vector<double> t, y;  // window centres and maxima
};
Envelope window_envelope(const Series& s, double t_from, double window);
Claim decay_claim(const ClaimText& text, const Series& s, double t_from, double window);

// A residual region that scales like x^p (Theorems 2–4): with the fit of log residual against
// log x, the claim r ≤ c x^p holds for large x when the measured slope is at most p within two
// standard errors (slope ≤ p + 2 SE); a flatter decay (or a growth faster than x^p, for p > 0)
// fails. `x_name` names the swept quantity in the measured text.
Claim scaling_claim(const ClaimText& text, const LogLogFit& fit, double p, const std::string& x_name);

// A run along which a dissipation inequality ((42), (79), (96), (107)) is checked: D(t) =
// S(t) − S(0) + ∫w must stay ≤ 0 up to the integration error, which the same run measures as the
// energy balance E(t) (an identity).
struct CheckedRun {
  std::string label;
  const Trajectory* traj = nullptr;
};
// Holds when, for every run, max_t D(t) ≤ max(10 max_t |E(t)|, 1e-10). Runs without the columns
// dissipation_residual and energy_balance throw ConfigError.
Claim dissipation_claim(const ClaimText& text, const std::vector<CheckedRun>& runs);

// The energy balance E(t) = S(t) − S(0) − ∫Ṡ is an identity: it holds at integration-error level
// when, for every run, max|E| ≤ 100 rtol max(1, max S), and tightening the tolerances of a run by
// `tighten` (the same run repeated) lowers max|E| by at least √tighten.
Claim energy_balance_claim(const ClaimText& text, const std::vector<CheckedRun>& runs, double rtol,
                           const CheckedRun& loose, const CheckedRun& tight, double tighten);

// `better` beats `worse`: holds when better < worse (a ratio below 1). Measured: both and the
// ratio, with `unit`.
Claim improvement_claim(const ClaimText& text, const std::string& what, double better,
                        double worse, const std::string& unit);

// For verdicts that depend on a yes/no measurement (a fold found, a condition met): holds when
// `holds` is true; `measured` and `reason` are given by the caller.
Claim boolean_claim(const ClaimText& text, bool holds, const std::string& measured,
                    const std::string& reason);

// A claim this build cannot test: verdict "not applicable" with the reason.
Claim not_applicable(const ClaimText& text, const std::string& reason);
// A claim tested on data that cannot decide it: verdict "inconclusive", with what was measured
// and why it does not decide.
Claim inconclusive(const ClaimText& text, const std::string& measured, const std::string& reason);

// Numbers for the measured column: 3 significant digits, "%.3g".
std::string fmt(double v);

}  // namespace hinfcon::reports
