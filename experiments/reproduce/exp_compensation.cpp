// Section V: the adaptive inverse of the input nonlinearity, u = N̂⁻¹(τ_d) ((53) dead-zone, (59)
// backlash) with the tuning law (77), against the Section III law driving the same plant with
// u = τ_d (no inverse). The claim is that compensation improves tracking and force control; it
// is measured as the RMS of ‖θ̃‖ and |λ − λ_d| over the last quarter of the horizon, on several
// cases (compensation_claim judges the spread of the ratios).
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

// The cases compared: the true actuator's breakpoints scaled (a narrower and a wider dead-zone or
// backlash than the scenario's) and a second start, so that the verdict rests on a spread and not
// on one run. The Φ̂1 projection box is widened to ±100 Φ1 on both sides, so that neither law
// projects Φ̂1 ((37) has no projection; (76) then never acts): the laws differ by the inverse
// alone.
struct Case {
  std::string id, label;
  double breakpoint_scale = 1.0, y0 = 0.10;
};
const std::vector<Case> kCases = {{"ref", "scenario's actuator, y(0) = 0.1 m", 1.0, 0.10},
                                  {"b0p5", "breakpoints x 0.5", 0.5, 0.10},
                                  {"b1p5", "breakpoints x 1.5", 1.5, 0.10},
                                  {"y0", "y(0) = 0 m", 1.0, 0.0},
                                  {"b1p5y0", "breakpoints x 1.5, y(0) = 0 m", 1.5, 0.0}};

Variant case_variant(const Case& c, const std::string& actuator, double T) {
  const std::string tt = reports::fmt(T);
  return make_variant(
      "planar2-wall", "planar2-wall-" + actuator + "-" + c.id + "-T" + tt, c.label,
      [T, c, actuator](toml::table& t) {
        set_value(t, "numerics", "T", T);
        set_array(t, "controller", "phi1_box_scale", {-100.0, 100.0});
        set_value(t, "start", "path_parameter", c.y0);
        toml::table* act = t["actuator"][actuator].as_table();
        for (const char* key : {"b_r", "b_l"}) {
          toml::array scaled;
          for (const auto& v : *(*act)[key].as_array())
            scaled.push_back(v.value_or(0.0) * c.breakpoint_scale);
          act->insert_or_assign(key, std::move(scaled));
        }
      },
      c.label + ", Phi1 box +-100 Phi1 (no projection on either side), T = " + tt + " s");
}

Output compensation(const Context& ctx, const std::string& actuator, const std::string& name,
                    const std::string& equation) {
  using namespace reports;
  const double T = ctx.quick ? 10.0 : 20.0;
  const std::string tt = fmt(T);
  std::vector<RunSpec> specs;
  for (const Case& c : kCases) {
    const Variant v = case_variant(c, actuator, T);
    specs.push_back({v, "adaptive", actuator});
    specs.push_back({v, "adaptive-inverse", actuator});
  }
  write_variants(specs, ctx.report_dir, name);
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);
  const Trajectory& without = runs[0].traj;
  const Trajectory& with = runs[1].traj;

  Output out;
  Section& s = out.section;
  s.title = "Compensation of the " + actuator + ": adaptive inverse against none";
  s.summary =
      "planar2-wall with the " + actuator + " plant, T = " + tt + " s, " +
      std::to_string(kCases.size()) + " cases (the true breakpoints of the scenario scaled by "
      "0.5 and 1.5, and the start y(0) = 0), the Phi1 projection box widened to +-100 Phi1 so "
      "that neither law projects Phi1^. Without compensation: the Section III adaptive law drives "
      "the actuator with u = tau_d. With compensation: the Section V law, u = N^-1(tau_d) " +
      equation + " with the adaptive inverse parameters (77), starting from m^ = 1, (m b)^ = 0. "
      "Verdict rule (per figure, over the cases): the ratio with/without of the RMS over the last "
      "quarter; holds when every ratio is < 1 and the mean + 2 SE < 1, fails when the mean is "
      ">= 1, inconclusive otherwise.";
  const double t_tail = 0.75 * T;
  const ClaimText th{"adaptive " + actuator + " inverse lowers the tracking error",
                     "Section V, " + equation + ", (77)", name};
  const ClaimText fo{"adaptive " + actuator + " inverse lowers the force error",
                     "Section V, " + equation + ", (77)", name};
  s.table = {{"case", "run", "RMS ||theta~|| last quarter (rad)", "RMS |lambda - lambda_d| (N)",
              "ratios with/without", "command"}};
  std::vector<double> r_theta, r_lambda;
  std::string stopped;
  for (std::size_t k = 0; k < kCases.size(); ++k) {
    const RunResult& a = runs[2 * k];
    const RunResult& b = runs[2 * k + 1];
    if (a.traj.stopped_early || b.traj.stopped_early) {
      stopped += (stopped.empty() ? "" : "; ") + kCases[k].label + ": " +
                 stop_text(a.traj.stopped_early ? a.traj : b.traj);
      continue;
    }
    const double e0 = rms_from(norm_of(a.traj, Signal::kThetaError), t_tail);
    const double e1 = rms_from(norm_of(b.traj, Signal::kThetaError), t_tail);
    const double l0 = rms_from(lambda_error(a.traj), t_tail);
    const double l1 = rms_from(lambda_error(b.traj), t_tail);
    r_theta.push_back(e1 / e0);
    r_lambda.push_back(l1 / l0);
    s.table.push_back({kCases[k].label, "adaptive", fmt(e0), fmt(l0), "", run_command(a.spec)});
    s.table.push_back({kCases[k].label, "adaptive-inverse", fmt(e1), fmt(l1),
                       fmt(e1 / e0) + ", " + fmt(l1 / l0), run_command(b.spec)});
    out.answers.number("theta_err_ratio." + kCases[k].id, e1 / e0, 3);
    out.answers.number("lambda_err_ratio." + kCases[k].id, l1 / l0, 3);
  }
  if (r_theta.empty()) {
    s.claims.push_back(inconclusive(th, "every case stopped: " + stopped, "no case to compare"));
    s.claims.push_back(inconclusive(fo, "every case stopped: " + stopped, "no case to compare"));
  } else {
    s.claims.push_back(compensation_claim(th, "RMS ||theta~||", r_theta));
    s.claims.push_back(compensation_claim(fo, "RMS |lambda - lambda_d|", r_lambda));
    if (!stopped.empty())
      for (std::size_t i = s.claims.size() - 2; i < s.claims.size(); ++i)
        s.claims[i].measured += "; stopped (left out): " + stopped;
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
              "bottom) on the " + actuator + " plant of the first case (the scenario's actuator), "
              "without compensation (adaptive, u = tau_d) "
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
