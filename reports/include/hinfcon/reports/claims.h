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
  ClaimKind kind = ClaimKind::kPaper;  // what kind of check it is (report.h)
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

// ---- generic bounds ----

// An upper or a lower bound on one measured figure.
enum class Bound { kAtMost, kAbove };
// Holds when value ≤ bound (kAtMost) or value > bound (kAbove), fails otherwise, and is
// inconclusive when the value is not finite (NaN: no evidence, e.g. nothing was measured): a
// bound never holds on non-finite or empty evidence. `what` names the figure, `why` says where
// the bound comes from.
Claim bound_claim(const ClaimText& text, const std::string& what, double value, Bound sense,
                  double bound, const std::string& unit, const std::string& why);

// ---- existence of the continuous-time closed loop ----

// Holds when no run stopped early; fails on the first run (in order) that stopped at a fold of
// the force loop or with no solution at the start *certified* by the interval enclosures
// (sim/stop.h): no continuous-time solution exists from there; inconclusive when runs stopped
// only for other reasons (an uncertified fold, a solver failure, a divergence, a singular
// partition), which do not decide existence. Measured: the first stop and the last run that
// went through.
Claim existence_claim(const ClaimText& text, const std::vector<CheckedRun>& runs);

// ---- residual regions (Theorems 2–4) ----

// The integrated form of a residual-region inequality on a tail [t0, t1] of one run. (79), (94)
// and their Section VII analogue all read  Ṡ ≤ −ℓ(σ, μ) + δ(d)  with ℓ ≥ 0 the region's quadratic
// form and δ the d term, so
//   ∫ℓ ≤ S(t0) − S(t1) + ∫δ          (lhs ≤ release + dterm).
// The tail is *stationary* when the storage it releases is small against the d term,
// |release| ≤ kStationaryRatio · dterm: the inequality then bounds the tail's mean of ℓ by
// (1 + kStationaryRatio) times the mean d term, the residual region in the mean-square sense.
// Otherwise the tail is still the transient (the adaptation releasing energy) and the run cannot
// show the region.
struct TailBalance {
  std::string label;
  double t0 = 0.0, t1 = 0.0;
  double lhs = 0.0;      // ∫ℓ
  double dterm = 0.0;    // ∫δ
  double release = 0.0;  // S(t0) − S(t1)
};
// The release may be at most a quarter of the d term: then ∫ℓ ≤ 1.25 ∫δ, which keeps the mean
// region within a factor √1.25 ≈ 1.12 of the d-term bound. A choice (issue 16), not a theorem.
inline constexpr double kStationaryRatio = 0.25;
// ∫ℓ comes from the recorded samples by the trapezoidal rule while ∫δ and S are the
// integrator's own: 1 % of the terms' size covers the quadrature error of kinked signals on the
// 100 Hz output grid (measured for ∫‖d‖² over t = 15–20 s of the 20 s reference runs on the
// dead-zone, against the integrator's own: 0.67 % adaptive-inverse, 0.18 % hinf1, 0.15 % hinf2;
// d is the kinked signal, σ and μ are smooth).
inline constexpr double kQuadratureTol = 1e-2;
// Fails when lhs > release + dterm + kQuadratureTol (lhs + |release| + dterm) on any point (the
// integrated inequality holds on every window, stationary or not); holds when it holds on every
// point and every tail is stationary; otherwise "inconclusive: still transient" with the figures.
// `description` (the measured exponents against those the inequality implies) is appended to the
// measured text.
Claim residual_region_claim(const ClaimText& text, const std::vector<TailBalance>& points,
                            const std::string& description);

// ---- comparisons over several cases ----

// An adaptive inverse against no inverse on several cases (seeds, scenarios): the ratios
// better/worse of a figure. Fails when their mean is ≥ 1 (no improvement on average); holds when
// every ratio is < 1 and the mean plus two standard errors is < 1 (an improvement beyond the
// spread of the cases); otherwise inconclusive (mixed, or within the spread). Needs at least two
// cases (inconclusive with one: no spread).
Claim compensation_claim(const ClaimText& text, const std::string& what,
                         const std::vector<double>& ratios);

// A claim this build cannot test: verdict "not applicable" with the reason.
Claim not_applicable(const ClaimText& text, const std::string& reason);
// A claim tested on data that cannot decide it: verdict "inconclusive", with what was measured
// and why it does not decide.
Claim inconclusive(const ClaimText& text, const std::string& measured, const std::string& reason);

// Numbers for the measured column: 3 significant digits, "%.3g".
std::string fmt(double v);

}  // namespace hinfcon::reports
