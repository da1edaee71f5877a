// (96), (107) under the worst-case disturbance: a budgeted closed-loop search
// (analysis/worstcase/closed_loop_response.h, `hinfcon worst-case --scenario S --controller C`)
// over the actuator-torque channel, piecewise-constant basis, for hinf1 and hinf2 on the
// dead-zone plant. The search maximises ρ = (Y − Π)/Σγ_i²W_i, the common γ scale squared of the
// integrated inequality; the bound is ρ ≤ 1. The found worst case is run again on its own, and
// its D(t) (the inequality at every t ≤ T) is drawn.
#include <cmath>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/analysis/worstcase/closed_loop_response.h"
#include "hinfcon/analysis/worstcase/search.h"
#include "hinfcon/reports/claims.h"
#include "hinfcon/scenario/scenario_file.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

Output run_worst_case(const Context& ctx) {
  using namespace reports;
  using namespace hinfcon::worstcase;
  const double T = 2.0;
  const int K = ctx.quick ? 3 : 5;  // pwc intervals per joint
  const int starts = ctx.quick ? 2 : 4;
  const long budget = ctx.quick ? 12 : 48;
  const double energy = 10.0;  // (N m)^2 s: about a 2 N m torque for 2 s (the test's size)
  const std::uint64_t seed = 7;
  const std::vector<std::string> laws = {"hinf1", "hinf2"};
  const Variant v = make_variant("planar2-wall", "planar2-wall-T2", "T = 2 s",
                                 [T](toml::table& t) { set_value(t, "numerics", "T", T); });

  Output out;
  Section& s = out.section;
  s.title = "The integrated inequalities (96), (107) under the worst-case disturbance";
  s.summary =
      "hinf1 and hinf2 on the dead-zone plant, planar2-wall, T = " + fmt(T) + " s. A closed-loop "
      "worst-case search (BOBYQA, " + std::to_string(starts) + " starts, " +
      std::to_string(budget) + " simulations, seed " + std::to_string(seed) + ") over the "
      "actuator-torque channel: piecewise-constant w on " + std::to_string(K) + " intervals per "
      "joint, energy int|w|^2 = " + fmt(energy) + " (N m)^2 s. It maximises rho = (Y - Pi)/sum "
      "gamma_i^2 W_i, the common gamma scale squared of the integrated inequality (the exogenous "
      "energy counted in the d channel). Verdict rule: the inequality holds under the search when "
      "the best rho <= 1 (a run that stops early, e.g. because the disturbance makes the force loop "
      "fold, counts as rho = 0 and is reported: the verdict covers the disturbances under which "
      "the closed loop exists). The worst "
      "case found is simulated again on its own: its D(T) and c are in the table and D(t) "
      "in the figure.";
  s.table = {{"controller", "best rho", "c = sqrt(rho)", "simulations", "stopped early",
              "rerun: c", "rerun: D(T)", "worst disturbance", "command"}};
  std::vector<RunSpec> reruns;
  std::vector<SearchSummary> results;
  std::vector<long> failed;
  std::vector<std::string> commands;
  for (const std::string& law : laws) {
    ClosedLoopSubject subj;
    subj.scenario = v.scenario;
    subj.controller = parse_kind<ControllerKind>(law, "controller");
    subj.actuator = ActuatorKind::kDeadzone;
    subj.channels = {ExoChannel::kTorque};
    DisturbanceBasis b;
    b.kind = BasisKind::kPiecewiseConstant;
    b.terms = K;
    b.horizon = T;
    const ClosedLoopResponse sys(subj, b);
    SearchOptions o;
    o.algorithm = Algorithm::kBobyqa;
    o.starts = starts;
    o.budget_evaluations = budget;
    o.threads = ctx.threads;
    o.seed = seed;
    o.energy = energy;
    o.validate(sys);
    results.push_back(search_worst_case(sys, o));
    failed.push_back(sys.failed_runs());
    RunSpec r{v, law, "deadzone"};
    r.disturbance = sys.disturbance(results.back().coefficients);
    reruns.push_back(r);
    commands.push_back("hinfcon worst-case --scenario planar2-wall --controller " + law +
                       " --actuator deadzone --channels torque --T " + fmt(T) +
                       " --algorithm bobyqa --basis pwc --K " + std::to_string(K) + " --energy " +
                       fmt(energy) + " --starts " + std::to_string(starts) + " --seed " +
                       std::to_string(seed) + " --budget-evals " + std::to_string(budget));
  }
  write_variants(reruns, ctx.report_dir, "worst-case");
  const std::vector<RunResult> runs = run_all(reruns, ctx.threads);

  std::string script = "set multiplot layout 2,1\nset grid\nset key outside right top\n";
  std::string hist_plot = "plot 1 w l dt 2 lc rgb 'black' t 'bound rho = 1'", d_plot = "plot ";
  for (std::size_t j = 0; j < laws.size(); ++j) {
    const SearchSummary& r = results[j];
    const Trajectory& tr = runs[j].traj;
    double c_rerun = NAN, maxD = NAN;
    if (!tr.stopped_early) {
      const gain::ClosedLoopGain g =
          gain::evaluate_gain(tr, *design_of(reruns[j]), reruns[j].disturbance, nullptr);
      c_rerun = g.scale;
      (void)g.max_residual;  // max over t includes D(0) = 0; D(T) is the integrated inequality
      maxD = series_of(tr, Signal::kDissipationResidual).y.back();
    }
    s.table.push_back({laws[j], fmt(r.ratio), fmt(std::sqrt(r.ratio)),
                       std::to_string(r.evaluations), std::to_string(failed[j]), fmt(c_rerun),
                       fmt(maxD), reruns[j].disturbance.spec(), commands[j]});
    const bool ok = r.ratio <= 1.0;
    const std::string ineq = laws[j] == "hinf1" ? "(96)" : "(107)";
    const std::string measured =
        "best rho " + fmt(r.ratio) + " (c = " + fmt(std::sqrt(r.ratio)) + ") over " +
        std::to_string(r.evaluations) + " simulations" +
        (failed[j] ? ", " + std::to_string(failed[j]) +
                         " of them stopped early (the force loop folded: no continuous-time "
                         "solution, counted as rho = 0)"
                   : std::string()) +
        "; worst case rerun: D(T) = " + fmt(maxD) + " J";
    s.claims.push_back(boolean_claim(
        {"integrated inequality " + ineq + " (D <= 0 at T) under the worst-case torque "
         "disturbance of a budgeted search (" + laws[j] + ")",
         laws[j] == "hinf1" ? "Theorem 3, (96)" : "Theorem 4, (107)", "worst-case"},
        ok, measured,
        ok ? "no disturbance found with rho > 1" : "the search found a disturbance with rho > 1"));
    out.answers.text("verdict." + laws[j], verdict_text(s.claims.back().verdict));
    out.answers.number("rho." + laws[j], r.ratio, 3);
    out.answers.number("evaluations." + laws[j], static_cast<double>(r.evaluations), 3);

    std::vector<std::vector<double>> hist;
    for (const HistoryPoint& h : r.history) hist.push_back({double(h.evaluation), h.ratio});
    hist.push_back({double(r.evaluations), r.ratio});
    const std::string hb = "h" + std::to_string(j), db = "d" + std::to_string(j);
    script += data_block(hb, hist);
    hist_plot += ", $" + hb + " u 1:2 w steps lw 1.5 t '" + laws[j] + " " + ineq + "'";
    if (!tr.stopped_early) {
      const Series d = series_of(tr, Signal::kDissipationResidual);
      script += data_block(db, thinned(d.t, {d.y}, 600));
      d_plot += std::string(j ? ", " : "") + "$" + db + " u 1:2 w l lw 1.3 t '" + laws[j] + " " +
                ineq + "'";
    }
  }
  script += "set xlabel 'simulation (evaluation of the search)'\n"
            "set ylabel 'best rho = c^2 so far'\nset logscale y\nset format y '10^{%L}'\n"
            "set yrange [*:3]\n" +
            hist_plot + "\nunset logscale y\nset yrange [*:*]\nset format y '%g'\nset xlabel 't (s)'\n"
            "set ylabel 'D(t) (J), worst case'\nset xzeroaxis lt -1\n" +
            (d_plot == "plot " ? std::string("plot 0 t ''") : d_plot) + "\nunset multiplot\n";
  Figure f;
  f.name = "worst-case";
  f.caption =
      "Top: the best ratio rho = c^2 (dimensionless: output energy over the gamma-weighted "
      "disturbance energy of (96)/(107)) found so far against the number of closed-loop "
      "simulations of the search, on a log axis; the dashed line is the bound rho = 1. Bottom: "
      "the dissipation residual D(t) (J) of the worst case found, simulated again on its own "
      "(the inequality holds where D <= 0).";
  f.script = script;
  f.width = 900;
  f.height = 760;
  s.figures.push_back(f);
  s.scenarios = scenario_refs(reruns);
  return out;
}

}  // namespace hinfcon::cli::reproduce
