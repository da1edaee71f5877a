// The force loop against the time modes (modes/; paper/NOTES.md, force loop):
//  1. the large-error starts of force-loop, y(0) = 0.20 and 0.30 m, in the continuous mode, the
//     sampled mode (Ts = 1 ms, sample_force = solved: sample-and-hold of the continuous law) and
//     the sensor mode (first-order force sensor, the scenario's 2π·100 rad/s): which run through;
//  2. how small Ts must be for (107) to hold within 1 %: hinf2 on the dead-zone from the
//     reference start, Ts swept; the measure is the relative change of the common γ scale c of
//     (107) (analysis/gain/closed_loop_gain.h) against the continuous run, δ = |c(Ts)/c_cont − 1|;
//  3. the causal sampled loop (sample_force = held): a short run, its growth factor per sample
//     against the loop slope it is predicted from (|1 − slope|, modes/sampled.h).
#include <cmath>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

// The "within 1 %" of the issue (issue 8: "how small Ts must be for (107) to hold within 1 %").
constexpr double kWithin = 0.01;
// "at about |1 - slope| per sample": the first growth factor (the linearised iteration, before
// the error grows large enough for the loop's nonlinearity to take over) within 10 % of the
// prediction of modes/sampled.h; a tolerance chosen here, not from the paper.
constexpr double kGrowthTol = 0.10;

// The runs of the three parts, in one list for run_all.
struct Plan {
  double T1 = 0.0, T2 = 0.0;                          // parts 1 and 2: horizons
  std::vector<double> Ts;                             // part 2: the swept periods
  double T3 = 0.01, Ts3 = 1e-3, rate3 = 10000.0;      // part 3: ten output rows per sample period
  std::vector<RunSpec> specs;
  std::size_t first_sweep = 0, held_index = 0;        // part 2's continuous run, part 3's run
};

// 1. The large-error starts in the three modes.
void plan_mode_runs(Plan& p) {
  const std::vector<double> starts = {0.20, 0.30};
  const std::vector<std::string> laws = {"hinf1", "hinf2"};
  struct ModeCase {
    std::string mode, label;
  };
  const std::vector<ModeCase> modes = {
      {"continuous", "continuous"}, {"sampled", "sampled Ts = 1 ms"}, {"sensor", "sensor"}};
  const double T1 = p.T1;
  for (double y0 : starts)
    for (const ModeCase& m : modes) {
      const Variant v = make_variant(
          "planar2-wall", "planar2-wall-y0-" + file_id(y0) + "-" + m.mode,
          "y(0) = " + fmt(y0) + " m, " + m.label,
          [T1, y0, m](toml::table& t) {
            set_value(t, "numerics", "T", T1);
            set_value(t, "start", "path_parameter", y0);
            set_text(t, "numerics", "mode", m.mode);
            if (m.mode == "sampled") set_value(t, "numerics", "Ts", 1e-3);
          },
          "y(0) = " + fmt(y0) + " m, mode " + m.label + ", T = " + fmt(T1) + " s");
      for (const std::string& law : laws) {
        RunSpec r{v, law, "deadzone"};
        r.failure_is_stop = true;
        p.specs.push_back(r);
      }
    }
}

// 2. The Ts sweep for (107), after its continuous run; 3. the causal sampled loop.
void plan_sweep_and_held_runs(Plan& p) {
  const double T2 = p.T2;
  p.first_sweep = p.specs.size();
  p.specs.push_back(RunSpec{make_variant("planar2-wall", "planar2-wall-T" + file_id(T2),
                                         "continuous, T = " + fmt(T2) + " s",
                                         [T2](toml::table& t) { set_value(t, "numerics", "T", T2); }),
                            "hinf2", "deadzone"});
  for (double ts : p.Ts)
    p.specs.push_back(RunSpec{
        make_variant("planar2-wall", "planar2-wall-T" + file_id(T2) + "-Ts" + file_id(ts * 1e3),
                     "sampled Ts = " + fmt(ts * 1e3) + " ms, T = " + fmt(T2) + " s",
                     [T2, ts](toml::table& t) {
                       set_value(t, "numerics", "T", T2);
                       set_text(t, "numerics", "mode", "sampled");
                       set_value(t, "numerics", "Ts", ts);
                     }),
        "hinf2", "deadzone"});
  p.held_index = p.specs.size();
  p.specs.push_back(RunSpec{
      make_variant("planar2-wall", "planar2-wall-held", "sampled Ts = 1 ms, sample_force = held",
                   [&p](toml::table& t) {
                     set_value(t, "numerics", "T", p.T3);
                     set_value(t, "numerics", "output_rate", p.rate3);
                     set_text(t, "numerics", "mode", "sampled");
                     set_value(t, "numerics", "Ts", p.Ts3);
                     set_text(t, "numerics", "sample_force", "held");
                   }),
      "hinf2", "deadzone"});
}

Plan plan_runs(const Context& ctx) {
  Plan p;
  p.T1 = ctx.quick ? 0.5 : 1.0;
  p.T2 = ctx.quick ? 2.0 : 5.0;
  p.Ts = ctx.quick ? std::vector<double>{0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3}
                   : std::vector<double>{0.125e-3, 0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3,
                                         16e-3};
  plan_mode_runs(p);
  plan_sweep_and_held_runs(p);
  return p;
}

std::string section_summary(const Plan& p) {
  return "hinf1 and hinf2 on the dead-zone plant from the large initial errors y(0) = 0.20 and "
      "0.30 m (T = " + fmt(p.T1) + " s) in the continuous mode (the loop solved at every "
      "evaluation), the sampled mode (Ts = 1 ms, zero-order hold, the loop solved at each sample: "
      "sample_force = solved) and the sensor mode (first-order force sensor, omega_s = 2 pi 100 "
      "rad/s, the loop broken). Verdict rules (implementation checks: the paper has no time "
      "modes): the sampled mode inherits each continuous fold within one sample period, and the "
      "sensor mode has no fold of the force loop. Then hinf2 from the reference start over T = " + fmt(p.T2) + " s, sampled with Ts "
      "from " + fmt(p.Ts.front() * 1e3) + " to " + fmt(p.Ts.back() * 1e3) + " ms against the "
      "continuous run: delta(Ts) = |c(Ts)/c_cont - 1|, c the common gamma scale of (107) "
      "(sqrt((Y - Pi)/sum gamma_i^2 W_i), hinfcon gain). Verdict rule: (107) holds within 1 % for "
      "small Ts when delta <= 0.01 at the smallest Ts and delta decreases with Ts (log-log slope > "
      "0); the measured figure is the largest swept Ts within 1 % and the crossing Ts* "
      "interpolated on log-log axes. Last, the causal sampled loop (sample_force = held, Ts = 1 "
      "ms, T = " + fmt(p.T3) + " s): its growth factor per sample, |dlambda_(k+1)/dlambda_k| for the "
      "change of the multiplier over each sample period, against |1 - slope| predicted from the "
      "loop slope at t = 0 of the continuous run. Verdict rule: it diverges as predicted when the "
      "run stops before T or its last growth factor exceeds 1, and the first growth factor is "
      "within 10 % of |1 - slope|.";
}

// 1. Which of the large-error runs reach T. Two implementation checks (paper/NOTES.md, force
// loop; the paper has no time modes): the solved sampled mode solves the continuous loop at every
// sample, so it inherits each continuous fold within one sample period; the sensor mode breaks
// the loop, so it has no fold of it (what its closed loop does instead is reported).
void judge_modes(const Plan& p, const std::vector<RunResult>& runs, Output& out) {
  Section& s = out.section;
  for (std::size_t k = 0; k < p.first_sweep; ++k) {
    const RunResult& r = runs[k];
    const Trajectory& tr = r.traj;
    const double reached = tr.stopped_early ? tr.stop_time : p.T1;
    s.table.push_back({r.spec.variant.label, r.spec.controller, fmt(reached), "", "",
                       stop_text(tr), run_command(r.spec)});
    const std::string mode = name_of(r.spec.variant.scenario.numerics.mode);
    const std::string key = mode + "." + r.spec.controller + "_" +
                            fmt(r.spec.variant.scenario.start.path_parameter.value_or(NAN));
    out.answers.number("reached_t." + key, reached, 3);
    out.answers.text("stop." + key, tr.stopped_early ? name_of(tr.stop.kind) : "none");
  }
  // plan_mode_runs: for each start, the modes continuous, sampled, sensor, each with both laws
  constexpr std::size_t kLaws = 2, kModes = 3;
  const double Ts = 1e-3;
  int pairs = 0, not_inherited = 0, sensor_folds = 0;
  std::string inherit_text, sensor_text;
  for (std::size_t k = 0; k < p.first_sweep; k += kLaws * kModes)
    for (std::size_t j = 0; j < kLaws; ++j) {
      const RunResult& c = runs[k + j];
      const RunResult& sm = runs[k + kLaws + j];
      const RunResult& se = runs[k + 2 * kLaws + j];
      const std::string what = c.spec.controller + " y(0) = " +
                               fmt(c.spec.variant.scenario.start.path_parameter.value_or(NAN)) + " m";
      if (c.traj.stopped_early && is_fold(c.traj.stop.kind)) {
        ++pairs;
        const bool same = sm.traj.stopped_early && is_fold(sm.traj.stop.kind) &&
                          std::abs(sm.traj.stop_time - c.traj.stop_time) <= Ts;
        if (!same) ++not_inherited;
        inherit_text += (inherit_text.empty() ? "" : "; ") + what + ": continuous " +
                        stop_text(c.traj) + ", sampled " + stop_text(sm.traj);
      }
      if (se.traj.stopped_early) {
        if (is_fold(se.traj.stop.kind)) ++sensor_folds;
        sensor_text += (sensor_text.empty() ? "" : "; ") + what + ": " + stop_text(se.traj);
      }
    }
  s.claims.push_back(bound_claim(
      {"the solved sampled mode (Ts = 1 ms) inherits the continuous fold: it stops at a fold "
       "within one sample period of the continuous one",
       "paper/NOTES.md (force loop); modes/sampled.h", "time-modes", ClaimKind::kImplementation},
      "starts where the continuous loop folds and the sampled mode does not (of " +
          std::to_string(pairs) + "; " + (inherit_text.empty() ? "none folds" : inherit_text) + ")",
      pairs > 0 ? not_inherited : NAN, Bound::kAtMost, 0.0, "",
      "the sampled mode solves the same loop at every sample"));
  out.answers.text("verdict.sampled_inherits", verdict_text(s.claims.back().verdict));
  s.claims.push_back(bound_claim(
      {"the force-sensor mode breaks the algebraic loop: no fold of the force loop",
       "paper/NOTES.md (force loop); modes/sensor.h", "time-modes", ClaimKind::kImplementation},
      "sensor runs that stop at a fold (of " + std::to_string(p.first_sweep / kModes) + "; " +
          (sensor_text.empty() ? "every sensor run reaches T" : "stops: " + sensor_text) + ")",
      sensor_folds, Bound::kAtMost, 0.0, "",
      "with a first-order sensor the force is a state; a run may still diverge, which is then "
      "what the closed loop does from that start, not a fold"));
  out.answers.text("verdict.sensor_no_fold", verdict_text(s.claims.back().verdict));
}

// Ts* with delta = 1 %: interpolated on log–log axes between the bracketing points.
double crossing_period(const std::vector<double>& xs, const std::vector<double>& deltas) {
  double crossing = NAN;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i)
    if (deltas[i] <= kWithin && deltas[i + 1] > kWithin) {
      const double a = std::log(deltas[i]), b = std::log(deltas[i + 1]);
      crossing = std::exp(std::log(xs[i]) + (std::log(kWithin) - a) / (b - a) *
                                                (std::log(xs[i + 1]) - std::log(xs[i])));
    }
  return crossing;
}

// The sweep's claim from δ(Ts) of the runs that reached T.
void claim_sweep(const std::vector<double>& xs, const std::vector<double>& deltas,
                 double largest_ok, double c_cont, const std::string& sweep_stop, Output& out) {
  Section& s = out.section;
  // the figure: δ at the smallest Ts, or 1 (100 %) when δ does not fall as Ts → 0; NaN (no
  // evidence) with fewer than two runs
  double figure = NAN;
  std::string measured;
  if (deltas.size() >= 2) {
    const LogLogFit fit = fit_loglog(xs, deltas);
    figure = fit.slope > 0.0 ? deltas.front() : 1.0;
    const double crossing = crossing_period(xs, deltas);
    measured = "largest swept Ts with |c/c_cont - 1| <= 1 %: " +
               (std::isnan(largest_ok) ? std::string("none") : fmt(largest_ok * 1e3) + " ms") +
               (std::isnan(crossing) ? std::string() : " (crossing Ts* = " +
                                                           fmt(crossing * 1e3) + " ms)") +
               "; log-log slope " + fmt(fit.slope) + " +- " + fmt(fit.slope_se) +
               "; c_cont = " + fmt(c_cont);
    out.answers.number("delta_slope", fit.slope, 3);
  } else {
    measured = "fewer than two sampled runs reached T";
  }
  if (!sweep_stop.empty()) measured += "; " + sweep_stop;
  // Convergence of the sampled mode to the continuous one: a consistency check of the modes.
  s.claims.push_back(bound_claim(
      {"(107) holds within 1 % in the sampled mode for small enough Ts (how small Ts must be)",
       "(107); paper/NOTES.md (force loop)", "time-modes", ClaimKind::kImplementation},
      "delta = |c/c_cont - 1| at the smallest Ts (" + measured + ")",
      figure, Bound::kAtMost, kWithin, "",
      "within 1 %, and delta decreasing as Ts -> 0 (a rise with Ts counts as 100 %)"));
  out.answers.text("verdict.Ts_107", verdict_text(s.claims.back().verdict));
  out.answers.number("Ts_within_1pct_ms", std::isnan(largest_ok) ? -1.0 : largest_ok * 1e3, 3);
}

// 2. δ(Ts) against the continuous run; returns the figure's rows (Ts in ms, δ, max D).
std::vector<std::vector<double>> judge_sweep(const Plan& p, const std::vector<RunResult>& runs,
                                             Output& out) {
  Section& s = out.section;
  const RunResult& continuous = runs[p.first_sweep];
  const gain::ClosedLoopGain cont =
      gain::evaluate_gain(continuous.traj, *design_of(continuous.spec), DisturbanceSpec{}, nullptr);
  s.table.push_back({continuous.spec.variant.label, "hinf2", fmt(p.T2), fmt(cont.scale),
                     fmt(cont.max_residual), "none", run_command(continuous.spec)});
  out.answers.number("c.continuous", cont.scale, 4);
  std::vector<double> xs, deltas;
  std::vector<std::vector<double>> rows;
  double largest_ok = NAN;
  std::string sweep_stop;
  for (std::size_t i = 0; i < p.Ts.size(); ++i) {
    const RunResult& r = runs[p.first_sweep + 1 + i];
    const Trajectory& tr = r.traj;
    const double ts = p.Ts[i];
    if (tr.stopped_early) {
      sweep_stop += (sweep_stop.empty() ? "" : "; ") + std::string("Ts = ") + fmt(ts * 1e3) +
                    " ms stops at t = " + fmt(tr.stop_time) + " s";
      s.table.push_back({r.spec.variant.label, "hinf2", fmt(tr.stop_time), "", "",
                         stop_text(tr), run_command(r.spec)});
      rows.push_back({ts * 1e3, NAN, NAN});
      continue;
    }
    const gain::ClosedLoopGain g =
        gain::evaluate_gain(tr, *design_of(r.spec), DisturbanceSpec{}, nullptr);
    const double delta = std::abs(g.scale / cont.scale - 1.0);
    s.table.push_back({r.spec.variant.label, "hinf2", fmt(p.T2), fmt(g.scale), fmt(g.max_residual),
                       "none", run_command(r.spec)});
    out.answers.number("delta_c.Ts_" + fmt(ts * 1e3) + "ms", delta, 3);
    xs.push_back(ts);
    deltas.push_back(delta);
    rows.push_back({ts * 1e3, log_safe(delta, 1e-12), log_safe(g.max_residual, 1e-16)});
    if (delta <= kWithin && (std::isnan(largest_ok) || ts > largest_ok)) largest_ok = ts;
  }
  claim_sweep(xs, deltas, largest_ok, cont.scale, sweep_stop, out);
  return rows;
}

// λ of the held run at the middle of each sample period (the held input acts over it).
std::vector<double> mid_period_lambda(const Trajectory& ht, double Ts3) {
  std::vector<double> lam_mid;
  const Series l = series_of(ht, Signal::kLambda, 0);
  for (int k = 0;; ++k) {
    const double tm = (k + 0.5) * Ts3;
    std::size_t best = l.t.size();
    for (std::size_t i = 0; i < l.t.size(); ++i)
      if (std::abs(l.t[i] - tm) < 0.25 * Ts3) best = i;
    if (best == l.t.size()) break;
    lam_mid.push_back(l.y[best]);
  }
  return lam_mid;
}

// 3. The held loop's growth per sample against |1 - slope|; returns the figure's rows (k, |Δλ|).
std::vector<std::vector<double>> judge_held(const Plan& p, const std::vector<RunResult>& runs,
                                            Output& out) {
  Section& s = out.section;
  const RunResult& held = runs[p.held_index];
  const Trajectory& ht = held.traj;
  double slope0 = NAN;
  {
    const Series sl = series_of(runs[p.first_sweep].traj, Signal::kLoopSlope);
    if (!sl.y.empty()) slope0 = sl.y.front();
  }
  const std::vector<double> lam_mid = mid_period_lambda(ht, p.Ts3);
  std::vector<std::vector<double>> held_rows;
  std::vector<double> growth;
  for (std::size_t k = 2; k < lam_mid.size(); ++k) {
    const double a = lam_mid[k - 1] - lam_mid[k - 2], b = lam_mid[k] - lam_mid[k - 1];
    if (a != 0.0) growth.push_back(std::abs(b / a));
    held_rows.push_back({static_cast<double>(k), log_safe(b, 1e-14)});
  }
  const double predicted = std::abs(1.0 - slope0);
  std::string g_text;
  for (std::size_t i = 0; i < growth.size(); ++i) g_text += (i ? ", " : "") + fmt(growth[i]);
  const std::string measured =
      std::string(ht.stopped_early ? "stops at t = " + fmt(ht.stop_time) + " s"
                                   : "runs to T = " + fmt(p.T3) + " s") +
      " (" + std::to_string(lam_mid.size()) + " sample periods); growth factors per sample " +
      (g_text.empty() ? std::string("n/a") : g_text) + "; predicted |1 - slope| = " +
      fmt(std::abs(1.0 - slope0)) + " from the loop slope " + fmt(slope0) + " at t = 0";
  s.table.push_back({held.spec.variant.label, "hinf2", fmt(ht.stopped_early ? ht.stop_time : p.T3),
                     "", "", stop_text(ht),
                     run_command(held.spec)});
  const bool blew_up = ht.stopped_early || (!growth.empty() && growth.back() > 1.0);
  s.claims.push_back(bound_claim(
      {"the causal sampled loop (force measured under the held input) diverges with rigid "
       "contact, at about |1 - slope| per sample",
       "paper/NOTES.md (force loop); modes/sampled.h", "time-modes", ClaimKind::kImplementation},
      "|first growth factor / |1 - slope| - 1| (" + measured + ")",
      growth.empty() ? NAN : (blew_up ? std::abs(growth.front() / predicted - 1.0) : 1.0),
      Bound::kAtMost, kGrowthTol, "",
      "the run blows up within a few samples (stays bounded: counted as 100 %) at the predicted "
      "rate, to 10 %"));
  out.answers.text("verdict.held_diverges", verdict_text(s.claims.back().verdict));
  if (!growth.empty()) out.answers.number("held.first_growth", growth.front(), 2);
  out.answers.number("held.slope0", slope0, 3);
  return held_rows;
}

// δ and max D against Ts (log axes), and the held loop's |Δλ| per sample.
Figure time_modes_figure(const Plan& p, const std::vector<std::vector<double>>& rows,
                         const std::vector<std::vector<double>>& held_rows) {
  Figure f;
  f.name = "time-modes";
  f.caption =
      "Top: hinf2 on the dead-zone, sampled mode against the continuous run (T = " + fmt(p.T2) +
      " s): delta(Ts) = |c(Ts)/c_cont - 1|, the relative change of the common gamma scale c of "
      "(107) (the factor on the gammas at which the integrated inequality is tight on the run; "
      "dimensionless; max_t D(t) of each run is in the table), against the period Ts (ms); the dashed line is the 1 % of the claim. Bottom: the causal sampled loop "
      "(sample_force = held, Ts = 1 ms): |lambda_k - lambda_(k-1)| (N), the change of the contact "
      "multiplier over sample period k, on a log axis.";
  f.script = data_block("d", rows) + data_block("h", held_rows) +
             "set multiplot layout 2,1\nset grid\nset key outside right top\n"
             "set logscale xy\nset format y '10^{%L}'\nset xlabel 'Ts (ms)'\n"
             "set ylabel 'delta(Ts) = |c(Ts)/c_{cont} - 1|'\n"
             "plot $d u 1:2 w lp lw 1.3 pt 7 t '|c(Ts)/c_{cont} - 1|', " + fmt(kWithin) +
             " w l dt 2 lc rgb 'black' t '1 %'\n"
             "unset logscale x\nset format x '%g'\nset xlabel 'sample period k'\n"
             "set ylabel '|lambda_k - lambda_{k-1}| (N)'\n"
             "plot $h u 1:2 w lp lw 1.3 pt 7 t 'sample_force = held' noenhanced\n"
             "unset multiplot\n";
  f.width = 900;
  f.height = 760;
  return f;
}

}  // namespace

Output run_time_modes(const Context& ctx) {
  Plan p = plan_runs(ctx);  // write_variants records where each scenario file went
  write_variants(p.specs, ctx.report_dir, "time-modes");
  const std::vector<RunResult> runs = run_all(p.specs, ctx.threads);

  Output out;
  Section& s = out.section;
  s.title = "The force loop against the time modes: sampled data, force sensor, and Ts for (107)";
  s.summary = section_summary(p);
  s.table = {{"run", "controller", "reached t (s)", "c (107)/(96)", "max D", "stop", "command"}};
  judge_modes(p, runs, out);
  const std::vector<std::vector<double>> rows = judge_sweep(p, runs, out);
  const std::vector<std::vector<double>> held_rows = judge_held(p, runs, out);
  s.figures.push_back(time_modes_figure(p, rows, held_rows));
  s.scenarios = scenario_refs(p.specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
