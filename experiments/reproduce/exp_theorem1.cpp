// Theorem 1, (45): under the Section III adaptive law (35)–(37) on the ideal actuator, θ̃, σ and
// μ converge to zero and λ to λ_d. One long run of planar2-wall (adaptive, ideal); each signal's
// decay is measured by decay_claim (its envelope over each period of the path, fitted as a power
// of t) and shown on log–log axes.
#include <cmath>

#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

// λ − λ_d over the constraints, as a norm.
reports::Series lambda_error(const Trajectory& tr) {
  reports::Series s;
  std::vector<int> a, b;
  for (int i = 0; i < tr.columns.size(Signal::kLambdaDesired); ++i) {
    a.push_back(tr.column(Signal::kLambda, i));
    b.push_back(tr.column(Signal::kLambdaDesired, i));
  }
  for (const auto& r : tr.rows) {
    double sum = 0.0;
    for (std::size_t j = 0; j < a.size(); ++j) sum += std::pow(r[a[j]] - r[b[j]], 2);
    s.t.push_back(r[0]);
    s.y.push_back(std::sqrt(sum));
  }
  return s;
}

// Maxima of |y| over windows whose edges grow geometrically from 0.01 s (2 % per window), for a
// logarithmic time axis: dense early, one point per window later, no aliasing of the oscillation.
std::vector<std::vector<double>> log_envelopes(const std::vector<reports::Series>& s) {
  std::vector<std::vector<double>> rows;
  const std::vector<double>& t = s.front().t;
  std::size_t k = 0;
  while (k < t.size() && t[k] < 0.01) ++k;
  for (double a = 0.01; k < t.size(); a *= 1.02) {
    const double b = a * 1.02;
    std::vector<double> row{0.0};
    std::vector<double> m(s.size(), -1.0);
    double tmax = a;
    std::size_t j = k;
    for (; j < t.size() && t[j] < b; ++j) {
      for (std::size_t c = 0; c < s.size(); ++c) m[c] = std::max(m[c], std::abs(s[c].y[j]));
      tmax = t[j];
    }
    if (j == k) continue;  // no sample in this window
    row[0] = std::sqrt(a * std::max(tmax, a));
    for (double v : m) row.push_back(log_safe(v));
    rows.push_back(row);
    k = j;
  }
  return rows;
}

}  // namespace

Output run_theorem1(const Context& ctx) {
  using namespace reports;
  // A long horizon: the estimates adapt slowly (Gamma1 = 2 I), and so does the convergence.
  const double T = ctx.quick ? 60.0 : 200.0;
  // The decay is judged from t_from, 10 s after the lambda_d step, on one envelope point per
  // period of the desired path (2 s).
  constexpr double kFrom = 20.0, kWindow = 2.0;
  std::vector<RunSpec> specs{
      {make_variant("planar2-wall", "planar2-wall-T" + fmt(T), "T = " + fmt(T) + " s",
                    [T](toml::table& t) { set_value(t, "numerics", "T", T); }),
       "adaptive", "ideal"}};
  write_variants(specs, ctx.report_dir, "theorem1");
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);
  const Trajectory& tr = runs[0].traj;

  const Series e = norm_of(tr, Signal::kThetaError), sg = norm_of(tr, Signal::kSigma), mu = norm_of(tr, Signal::kMu),
               le = lambda_error(tr), pe = norm_of(tr, Signal::kPhi1Error);
  Output out;
  Section& s = out.section;
  s.title = "Theorem 1: convergence of the adaptive law on the ideal actuator";
  s.summary =
      "The Section III adaptive law (35)-(37) on planar2-wall with tau = u (no input "
      "nonlinearity), over a long horizon T = " + fmt(T) + " s (the reference task otherwise: "
      "y_d = 0.25 sin(pi t), lambda_d from -5 N to -8 N at t = 10 s). Theorem 1 claims theta~, "
      "sigma, mu -> 0 (45); lambda -> lambda_d follows from mu -> 0 through (29). On a finite "
      "horizon convergence shows as a decreasing envelope. Verdict rule (decay_claim): the "
      "maxima over each " + fmt(kWindow) + " s period from t = " + fmt(kFrom) + " s, fitted as "
      "a power of t, decrease significantly (slope + 2 SE < 0) and by at least 20 %. The "
      "parameter error ||Phi1~|| is shown for reference: Theorem 1 claims only that it stays "
      "bounded (parameter convergence would need persistent excitation).";
  const ClaimText base{"", "Theorem 1, (45)", "theorem1"};
  auto with = [&](const std::string& claim) {
    ClaimText t = base;
    t.claim = claim;
    return t;
  };
  const std::vector<std::pair<std::string, const Series*>> claims = {
      {"theta~ -> 0 (adaptive, ideal actuator)", &e},
      {"sigma -> 0", &sg},
      {"mu -> 0", &mu},
      {"lambda -> lambda_d", &le}};
  for (const auto& [text, series] : claims) {
    ClaimText t = with(text);
    if (series == &le) t.reference = "Theorem 1, (29), (45)";
    if (tr.stopped_early)
      s.claims.push_back(inconclusive(t, "run stopped: " + stop_text(tr),
                                      "(45) is about an existing solution; the run has none to "
                                      "the horizon (its existence is judged in force-loop)"));
    else
      s.claims.push_back(decay_claim(t, *series, kFrom, kWindow));
  }

  Figure f;
  f.name = "theorem1-decay";
  f.caption =
      "Adaptive law (Section III) on the ideal actuator, T = " + fmt(T) + " s: envelopes (maxima "
      "over windows 2 % wide in t) of the tracking error theta~ (rad), the sliding variable "
      "sigma (30), the force filter state mu (29) (N m), the multiplier error lambda - lambda_d "
      "(N) and the parameter error Phi1~, on log-log axes. lambda_d steps from -5 N to -8 N at "
      "t = 10 s; the verdicts fit the envelopes from t = " + fmt(kFrom) + " s (dotted line).";
  f.height = 600;
  f.script = data_block("d", log_envelopes({e, sg, mu, le, pe})) +
             "set xlabel 't (s)'\nset ylabel 'envelope of the norm (SI units)'\n"
             "set logscale xy\nset format y '10^{%L}'\nset format x '10^{%L}'\nset grid\n"
             "set key outside below font ',10'\nset arrow from " + fmt(kFrom) +
             ", graph 0 to " + fmt(kFrom) + ", graph 1 nohead dt 3\n"
             "plot $d u 1:2 w l lw 1.5 t '‖θ − θ_d‖ (rad)', "
             "$d u 1:3 w l lw 1.5 t '‖σ‖ (rad/s ⊕ N m, (30))', $d u 1:4 w l lw 1.5 t '‖μ‖ (N m)', "
             "$d u 1:5 w l lw 1.5 t '|λ − λ_d| (N)', "
             "$d u 1:6 w l lw 1.5 dt 2 t 'parameter error ‖Φ_1 estimate − Φ_1‖'\n";
  s.figures.push_back(f);
  s.scenarios = scenario_refs(specs);

  AnswerFile& a = out.answers;
  for (const Claim& c : s.claims)
    a.text("verdict." + std::string(&c - &s.claims.front() == 0   ? "theta_err"
                                    : &c - &s.claims.front() == 1 ? "sigma"
                                    : &c - &s.claims.front() == 2 ? "mu"
                                                                  : "lambda_err"),
           verdict_text(c.verdict));
  if (!tr.stopped_early) {
    const std::vector<std::pair<std::string, const Series*>> named = {
        {"theta_err", &e}, {"sigma", &sg}, {"mu", &mu}, {"lambda_err", &le}};
    for (const auto& [key, series] : named) {
      const Envelope env = window_envelope(*series, kFrom, kWindow);
      a.number("envelope_slope." + key, fit_loglog(env.t, env.y).slope, 3);
      a.number("envelope_final." + key, env.y.back(), 3);
    }
    a.number("phi1_err_final", pe.y.back(), 3);
  }
  return out;
}

}  // namespace hinfcon::cli::reproduce
