// (42), (79), (96), (107): along every closed-loop run the dissipation residual
//   D(t) = S(t) − S(0) + ∫₀ᵗ w,  w the supply deficit of the design's inequality,
// must stay ≤ 0 up to integration error, and the energy balance E(t) = S(t) − S(0) − ∫Ṡ_pred,
// an identity, must stay at integration-error level (paper/NOTES.md). Every controller runs on
// the actuator its section assumes (Section III: ideal; V–VII: dead-zone and backlash with the
// adaptive inverse); one run is repeated with tolerances 10× tighter to show that E is
// integration error (one decade: below rtol 1e-9 the hinf2 run's E falls much more slowly and
// unevenly, measured 5.0e-10 at rtol 1e-9, 3.8e-10 at 3e-10, 4.7e-10 at 1e-10, 1.2e-10 at 3e-11,
// T = 10 s, with the code before this rule was set as well: 3.3e-10 at 1e-10, 9.8e-11 at 3e-11).
#include <cmath>
#include <cstdio>

#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

struct Case {
  std::string controller, actuator, inequality;
  bool in_claim = true;  // false: shown for contrast, outside the section's assumptions
  // The inequality holds with equality ((42) for Section III on the ideal actuator: V̇1 is exactly
  // −σᵀKσ − (1+α)‖μ‖²), so D is integration error only.
  bool equality = false;
};

// |D| of an equality case at rtol 1e-8: integration error, measured 1e-10 to 3e-9 (the energy
// balance's level, paper/NOTES.md), so 1e-8 as in issue 5's acceptance.
constexpr double kZeroBound = 1e-8;

const std::vector<Case> kCases = {
    {"adaptive", "ideal", "(42)", true, true},
    {"adaptive", "deadzone", "(42)", false},
    {"adaptive-inverse", "deadzone", "(79)"},
    {"adaptive-inverse", "backlash", "(79)"},
    {"hinf1", "deadzone", "(96)"},
    {"hinf1", "backlash", "(96)"},
    {"hinf2", "deadzone", "(107)"},
    {"hinf2", "backlash", "(107)"},
};

constexpr double kTighten = 10.0;

// The runs of kCases on one variant (horizon T), then hinf2 on the dead-zone with tolerances
// / kTighten, last.
std::vector<RunSpec> plan_runs(double T, const std::string& tt) {
  const Variant base = make_variant(
      "planar2-wall", std::string("planar2-wall-T") + tt, std::string("T = ") + tt + " s",
      [T](toml::table& t) { set_value(t, "numerics", "T", T); });
  std::vector<RunSpec> specs;
  for (const Case& c : kCases) specs.push_back(RunSpec{base, c.controller, c.actuator});
  const Scenario& sc = base.scenario;
  const double rtol = sc.numerics.rtol, atol = sc.numerics.atol;
  const Variant tight = make_variant(
      "planar2-wall", std::string("planar2-wall-T") + tt + "-tight",
      std::string("T = ") + tt + " s, tolerances / 10",
      [T, rtol, atol](toml::table& t) {
        set_value(t, "numerics", "T", T);
        set_value(t, "numerics", "rtol", rtol / kTighten);
        set_value(t, "numerics", "atol", atol / kTighten);
      });
  specs.push_back(RunSpec{tight, "hinf2", "deadzone"});
  return specs;
}

// One table row and the answers of every run; returns the runs of the claims, and in `stopped`
// the runs that stopped early.
std::vector<CheckedRun> tabulate_runs(const std::vector<RunResult>& runs, std::string& stopped,
                                      Output& out) {
  Section& s = out.section;
  std::vector<CheckedRun> all;
  for (std::size_t k = 0; k < kCases.size(); ++k) {
    const Trajectory& tr = runs[k].traj;
    const std::string label = kCases[k].controller + "/" + kCases[k].actuator;
    if (tr.stopped_early) stopped += (stopped.empty() ? "" : "; ") + label + ": " + stop_text(tr);
    const Series d = series_of(tr, Signal::kDissipationResidual);
    const Extremum dmax = maximum(d);
    double dmin = 0.0;
    for (double v : d.y) dmin = std::min(dmin, v);
    s.table.push_back({kCases[k].controller, kCases[k].actuator,
                       kCases[k].inequality + (kCases[k].in_claim ? "" : " (outside assumptions)"),
                       fmt(dmax.value), fmt(dmax.t), fmt(dmin), fmt(tr.max_abs(Signal::kEnergyBalance)),
                       fmt(tr.max_abs(Signal::kStorage)), run_command(runs[k].spec)});
    const std::string key = kCases[k].controller + "_" + kCases[k].actuator;
    if (kCases[k].equality)  // D ≡ 0 in exact arithmetic: its minimum is integration error
      out.answers.below("min_D." + key, dmin, kZeroBound);
    else
      out.answers.number("min_D." + key, dmin, 4);
    out.answers.order("max_abs_E." + key, tr.max_abs(Signal::kEnergyBalance));
    if (kCases[k].in_claim) all.push_back({label, &tr});
  }
  const RunResult& tight_run = runs.back();
  s.table.push_back({"hinf2", "deadzone", "(107), tolerances / 10",
                     fmt(maximum(series_of(tight_run.traj, Signal::kDissipationResidual)).value), "", "",
                     fmt(tight_run.traj.max_abs(Signal::kEnergyBalance)),
                     fmt(tight_run.traj.max_abs(Signal::kStorage)), run_command(tight_run.spec)});
  return all;
}

// One claim per inequality, D <= 0 on its runs, and the energy balance's claim.
void add_claims(const std::vector<RunResult>& runs, const std::vector<CheckedRun>& all,
                const std::string& stopped, double rtol, Output& out) {
  Section& s = out.section;
  const std::vector<std::string> ineqs = {"(42)", "(79)", "(96)", "(107)"};
  const std::vector<std::string> claims_text = {
      "V1' = -sigma'K sigma - (1+alpha)|mu|^2: D <= 0 (adaptive, ideal actuator)",
      "V2' <= -(1+alpha)|mu|^2 - lambda_min(K)/2 |sigma|^2 + |d|^2/(2 lambda_min(K)): D <= 0 "
      "(adaptive-inverse)",
      "dissipation inequality (96) of the Section VI law: D <= 0 (hinf1)",
      "dissipation inequality (107) of the Section VII law: D <= 0 (hinf2)"};
  const std::vector<std::string> refs = {"(42)", "Theorem 2, (79)", "Theorem 3, (96)",
                                         "Theorem 4, (107)"};
  for (std::size_t i = 0; i < ineqs.size(); ++i) {
    std::vector<CheckedRun> group;
    for (std::size_t k = 0; k < kCases.size(); ++k)
      if (kCases[k].in_claim && kCases[k].inequality == ineqs[i])
        group.push_back({kCases[k].controller + "/" + kCases[k].actuator, &runs[k].traj});
    // D <= 0 follows from the energy identity by completing squares (paper/NOTES.md): an
    // implementation check of the accounting, not evidence about the paper.
    const ClaimText text{claims_text[i], refs[i], "dissipation", ClaimKind::kImplementation};
    s.claims.push_back(stopped.empty() ? dissipation_claim(text, group)
                                       : inconclusive(text, "runs stopped: " + stopped,
                                                      "no complete run to check D on"));
    out.answers.text("verdict." + ineqs[i].substr(1, ineqs[i].size() - 2),
                     verdict_text(s.claims.back().verdict));
  }
  const ClaimText energy{"energy balance E(t) = S(t) - S(0) - integral of S'_pred at integration-"
                         "error level",
                         "closed loop of (69), (72); (40), (41), (73), (80)", "dissipation",
                         ClaimKind::kImplementation};
  std::size_t loose = 0;
  while (!(kCases[loose].controller == "hinf2" && kCases[loose].actuator == "deadzone")) ++loose;
  const RunResult& tight_run = runs.back();
  s.claims.push_back(energy_balance_claim(energy, all, rtol, {"hinf2/deadzone", &runs[loose].traj},
                                          {"tight", &tight_run.traj}, kTighten));
  out.answers.text("verdict.energy_balance", verdict_text(s.claims.back().verdict));
  out.answers.order("energy_balance.tight", tight_run.traj.max_abs(Signal::kEnergyBalance));
}

// D(t)/max|D| per run (the sign is what matters) and |E(t)| on a log axis.
Figure dissipation_figure(const std::vector<RunResult>& runs) {
  std::string script = "set multiplot layout 2,1\nset grid\nset key outside right top\n"
                       "set xlabel 't (s)'\nset ylabel 'D(t) / max_t |D(t)|'\n";
  std::string plot_d = "plot ", plot_e = "plot ";
  for (std::size_t k = 0; k < kCases.size(); ++k) {
    const Trajectory& tr = runs[k].traj;
    const Series d = series_of(tr, Signal::kDissipationResidual);
    const Series e = series_of(tr, Signal::kEnergyBalance);
    double scale = 0.0;
    for (double v : d.y) scale = std::max(scale, std::abs(v));
    if (scale == 0.0) scale = 1.0;
    std::vector<std::vector<double>> cols(2);
    for (std::size_t i = 0; i < d.t.size(); ++i) {
      cols[0].push_back(d.y[i] / scale);
      cols[1].push_back(log_safe(e.y[i], 1e-16));
    }
    const std::string blk = "r" + std::to_string(k);
    script += data_block(blk, thinned(d.t, cols, 600));
    const std::string title = kCases[k].controller + ", " + kCases[k].actuator + " " +
                              kCases[k].inequality + (kCases[k].in_claim ? "" : " *");
    const std::string style = kCases[k].in_claim ? " w l lw 1.3" : " w l lw 1.3 dt 2";
    plot_d += std::string(k ? ", " : "") + "$" + blk + " u 1:2" + style + " t '" + title + "'";
    plot_e += std::string(k ? ", " : "") + "$" + blk + " u 1:3" + style + " t '" + title + "'";
  }
  script += plot_d + "\nset logscale y\nset format y '10^{%L}'\nset ylabel '|E(t)|'\n" + plot_e +
            "\nunset multiplot\n";
  Figure f;
  f.name = "dissipation";
  f.caption =
      "Top: the dissipation residual D(t) of each run, scaled by its largest magnitude (the "
      "inequality holds where the curve stays at or below 0). Bottom: the energy balance |E(t)| "
      "(storage units, J). * adaptive without inverse on the dead-zone: outside Section III's "
      "assumptions.";
  f.script = script;
  f.width = 1000;
  f.height = 760;
  return f;
}

}  // namespace

Output run_dissipation(const Context& ctx) {
  const double T = ctx.quick ? 10.0 : 20.0;
  char tt[32];
  std::snprintf(tt, sizeof tt, "%g", T);
  std::vector<RunSpec> specs = plan_runs(T, tt);
  const double rtol = specs.front().variant.scenario.numerics.rtol;
  write_variants(specs, ctx.report_dir, "dissipation");
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);

  Output out;
  Section& s = out.section;
  s.title = "Dissipation inequalities and the energy balance along every run";
  s.summary =
      "Each controller on the plant its section assumes, planar2-wall, T = " + std::string(tt) +
      " s, rtol " + fmt(rtol) + ". D(t) = S(t) - S(0) + integral of the supply deficit w of the "
      "design's inequality ((42): V1, w = sigma'K sigma + (1+alpha)|mu|^2; (79): V2; (96), (107): "
      "V3, w = q + v'Rv - sum gamma_i^2 |w_i|^2) must stay <= 0. Verdict rule: max D <= "
      "max(10 max|E|, 1e-10), with the same run's energy balance E as its integration error. The "
      "energy balance E(t) = S(t) - S(0) - integral of the predicted rate is an identity. Verdict "
      "rule: max|E| <= 100 rtol max(1, max S) on every run, and the hinf2 dead-zone run repeated "
      "with tolerances / 10 lowers it by at least sqrt(10) = 3.2x (one decade: below rtol 1e-9 "
      "E falls much more slowly and unevenly on that run). Adaptive without an inverse on the "
      "dead-zone is outside Section III's assumptions (tau = u) and is shown for contrast only.";
  s.table.push_back({"controller", "actuator", "inequality", "max D", "t at max D (s)", "min D",
                     "max|E|", "max S", "run"});
  std::string stopped;
  const std::vector<CheckedRun> all = tabulate_runs(runs, stopped, out);
  add_claims(runs, all, stopped, rtol, out);
  // Under the worst-case search and the gain plots: experiments worst-case and gain-plots.
  s.figures.push_back(dissipation_figure(runs));
  s.scenarios = scenario_refs(specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
