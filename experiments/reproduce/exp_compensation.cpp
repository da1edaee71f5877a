// Section V: the adaptive inverse of the input nonlinearity, u = N̂⁻¹(τ_d) ((53) dead-zone, (59)
// backlash) with the tuning law (77), against the Section III law driving the same plant with
// u = τ_d (no inverse). The claim is that compensation improves tracking and force control; it
// is measured as the RMS of ‖θ̃‖ and |λ − λ_d| over the last quarter of the horizon.
#include <cmath>

#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

reports::Series lambda_error(const Trajectory& tr) {
  reports::Series s;
  const int a = tr.column(Signal::kLambda, 0), b = tr.column(Signal::kLambdaDesired, 0);
  for (const auto& r : tr.rows) {
    s.t.push_back(r[0]);
    s.y.push_back(r[a] - r[b]);
  }
  return s;
}

Output compensation(const Context& ctx, const std::string& actuator, const std::string& name,
                    const std::string& equation) {
  using namespace reports;
  const double T = ctx.quick ? 10.0 : 20.0;
  const std::string tt = fmt(T);
  const Variant base = make_variant(
      "planar2-wall", "planar2-wall-T" + tt, "T = " + tt + " s",
      [T](toml::table& t) { set_value(t, "numerics", "T", T); });
  std::vector<RunSpec> specs{{base, "adaptive", actuator}, {base, "adaptive-inverse", actuator}};
  write_variants(specs, ctx.report_dir, name);
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);
  const Trajectory& without = runs[0].traj;
  const Trajectory& with = runs[1].traj;

  Output out;
  Section& s = out.section;
  s.title = "Compensation of the " + actuator + ": adaptive inverse against none";
  s.summary =
      "planar2-wall with the " + actuator + " plant (true parameters of the scenario), T = " + tt +
      " s. Without compensation: the Section III adaptive law drives the actuator with u = tau_d. "
      "With compensation: the Section V law, u = N^-1(tau_d) " + equation +
      " with the adaptive inverse parameters (77), starting from m^ = 1, (m b)^ = 0. Verdict "
      "rule: the RMS over the last quarter of the horizon is smaller with the inverse (ratio < 1), "
      "for the tracking error and for the force error.";
  const double t_tail = 0.75 * T;
  const ClaimText th{"adaptive " + actuator + " inverse lowers the tracking error",
                     "Section V, " + equation + ", (77)", name};
  const ClaimText fo{"adaptive " + actuator + " inverse lowers the force error",
                     "Section V, " + equation + ", (77)", name};
  if (without.stopped_early || with.stopped_early) {
    const std::string why = without.stopped_early ? "without inverse: " + without.stop_message
                                                  : "with inverse: " + with.stop_message;
    s.claims.push_back(boolean_claim(th, false, "run stopped", why));
    s.claims.push_back(boolean_claim(fo, false, "run stopped", why));
  } else {
    const double e0 = rms_from(norm_of(without, Signal::kThetaError), t_tail);
    const double e1 = rms_from(norm_of(with, Signal::kThetaError), t_tail);
    const double l0 = rms_from(lambda_error(without), t_tail);
    const double l1 = rms_from(lambda_error(with), t_tail);
    s.claims.push_back(improvement_claim(th, "RMS ||theta~||", e1, e0, "rad"));
    s.claims.push_back(improvement_claim(fo, "RMS |lambda - lambda_d|", l1, l0, "N"));
    out.answers.number("theta_err_rms.without", e0, 4);
    out.answers.number("theta_err_rms.with", e1, 4);
    out.answers.number("lambda_err_rms.without", l0, 4);
    out.answers.number("lambda_err_rms.with", l1, 4);
  }
  for (const Claim& c : s.claims)
    out.answers.text("verdict." + std::string(&c == &s.claims.front() ? "theta" : "lambda"),
                     verdict_text(c.verdict));

  std::vector<std::vector<double>> cols(4);
  const Series a0 = norm_of(without, Signal::kThetaError), a1 = norm_of(with, Signal::kThetaError);
  const Series b0 = lambda_error(without), b1 = lambda_error(with);
  const std::size_t n = std::min(a0.t.size(), a1.t.size());
  std::vector<double> t(a0.t.begin(), a0.t.begin() + static_cast<std::ptrdiff_t>(n));
  for (std::size_t k = 0; k < n; ++k) {
    cols[0].push_back(log_safe(a0.y[k]));
    cols[1].push_back(log_safe(a1.y[k]));
    cols[2].push_back(log_safe(b0.y[k]));
    cols[3].push_back(log_safe(b1.y[k]));
  }
  Figure f;
  f.name = name;
  f.caption = "Tracking error ||theta~|| (rad, top) and force error |lambda - lambda_d| (N, "
              "bottom) on the " + actuator + " plant, without compensation (adaptive, u = tau_d) "
              "and with the adaptive inverse (adaptive-inverse), logarithmic axes.";
  f.script = data_block("d", thinned(t, cols, 1000)) +
             "set multiplot layout 2,1\nset grid\nset logscale y\nset format y '10^{%L}'\n"
             "set key outside right top\nset xlabel 't (s)'\n"
             "set ylabel '‖θ − θ_d‖ (rad)'\n"
             "plot $d u 1:2 w l lw 1.3 t 'no inverse', $d u 1:3 w l lw 1.3 t 'adaptive inverse'\n"
             "set ylabel '|λ − λ_d| (N)'\n"
             "plot $d u 1:4 w l lw 1.3 t 'no inverse', $d u 1:5 w l lw 1.3 t 'adaptive inverse'\n"
             "unset multiplot\n";
  f.width = 1000;
  f.height = 700;
  s.figures.push_back(f);
  s.scenarios = scenario_refs(specs);
  s.table = {{"run", "RMS ||theta~|| last quarter (rad)", "RMS |lambda - lambda_d| (N)", "command"}};
  for (const RunResult& r : runs)
    if (!r.traj.stopped_early)
      s.table.push_back({r.spec.controller, fmt(rms_from(norm_of(r.traj, Signal::kThetaError), t_tail)),
                         fmt(rms_from(lambda_error(r.traj), t_tail)), run_command(r.spec)});
  return out;
}

}  // namespace

Output run_compensation_deadzone(const Context& ctx) {
  return compensation(ctx, "deadzone", "compensation-deadzone", "(53)");
}

Output run_compensation_backlash(const Context& ctx) {
  return compensation(ctx, "backlash", "compensation-backlash", "(59)");
}

}  // namespace hinfcon::cli::reproduce
