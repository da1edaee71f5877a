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

namespace {

using namespace reports;
using namespace hinfcon::worstcase;

// The settings of the search, the same for both laws.
struct SearchPlan {
  double T = 2.0;
  int K = 0;  // pwc intervals per joint
  int starts = 0;
  long budget = 0;
  double energy = 10.0;  // (N m)^2 s: about a 2 N m torque for 2 s (the test's size)
  std::uint64_t seed = 7;
};

// One law's search: its summary, how many of its simulations stopped early, the rerun of the
// worst case found and the command that repeats the search.
struct Searched {
  SearchSummary result;
  long failed = 0;
  RunSpec rerun;
  std::string command;
};

std::string inequality_of(const std::string& law) { return law == "hinf1" ? "(96)" : "(107)"; }

Searched search_law(const SearchPlan& p, const Variant& v, const std::string& law, int threads) {
  ClosedLoopSubject subj;
  subj.scenario = v.scenario;
  subj.controller = parse_kind<ControllerKind>(law, "controller");
  subj.actuator = ActuatorKind::kDeadzone;
  subj.channels = {ExoChannel::kTorque};
  DisturbanceBasis b;
  b.kind = BasisKind::kPiecewiseConstant;
  b.terms = p.K;
  b.horizon = p.T;
  const ClosedLoopResponse sys(subj, b);
  SearchOptions o;
  o.algorithm = Algorithm::kBobyqa;
  o.starts = p.starts;
  o.budget_evaluations = p.budget;
  o.threads = threads;
  o.seed = p.seed;
  o.energy = p.energy;
  o.validate(sys);
  Searched r{search_worst_case(sys, o), 0, RunSpec{v, law, "deadzone"}, ""};
  r.failed = sys.failed_runs();
  r.rerun.disturbance = sys.disturbance(r.result.coefficients);
  r.command = "hinfcon worst-case --scenario planar2-wall --controller " + law +
              " --actuator deadzone --channels torque --T " + fmt(p.T) +
              " --algorithm bobyqa --basis pwc --K " + std::to_string(p.K) + " --energy " +
              fmt(p.energy) + " --starts " + std::to_string(p.starts) + " --seed " +
              std::to_string(p.seed) + " --budget-evals " + std::to_string(p.budget);
  return r;
}

// The law's table row (with its worst case rerun), claim and answers.
void judge_law(const Searched& w, const RunResult& rerun, Output& out) {
  Section& s = out.section;
  const std::string& law = w.rerun.controller;
  const SearchSummary& r = w.result;
  const Trajectory& tr = rerun.traj;
  double c_rerun = NAN, maxD = NAN;
  if (!tr.stopped_early) {
    const gain::ClosedLoopGain g =
        gain::evaluate_gain(tr, *design_of(w.rerun), w.rerun.disturbance, nullptr);
    c_rerun = g.scale;
    (void)g.max_residual;  // max over t includes D(0) = 0; D(T) is the integrated inequality
    maxD = series_of(tr, Signal::kDissipationResidual).y.back();
  }
  s.table.push_back({law, fmt(r.ratio), fmt(std::sqrt(r.ratio)), std::to_string(r.evaluations),
                     std::to_string(w.failed), fmt(c_rerun), fmt(maxD), w.rerun.disturbance.spec(),
                     w.command});
  const bool ok = r.ratio <= 1.0;
  const std::string ineq = inequality_of(law);
  const std::string measured =
      "best rho " + fmt(r.ratio) + " (c = " + fmt(std::sqrt(r.ratio)) + ") over " +
      std::to_string(r.evaluations) + " simulations" +
      (w.failed ? ", " + std::to_string(w.failed) +
                      " of them stopped early (the force loop folded: no continuous-time "
                      "solution, counted as rho = 0)"
                : std::string()) +
      "; worst case rerun: D(T) = " + fmt(maxD) + " J";
  s.claims.push_back(boolean_claim(
      {"integrated inequality " + ineq + " (D <= 0 at T) under the worst-case torque "
       "disturbance of a budgeted search (" + law + ")",
       law == "hinf1" ? "Theorem 3, (96)" : "Theorem 4, (107)", "worst-case"},
      ok, measured,
      ok ? "no disturbance found with rho > 1" : "the search found a disturbance with rho > 1"));
  out.answers.text("verdict." + law, verdict_text(s.claims.back().verdict));
  out.answers.number("rho." + law, r.ratio, 3);
  out.answers.number("evaluations." + law, static_cast<double>(r.evaluations), 3);
}

// The best ρ against the simulations of each search, and D(t) of each worst case rerun.
Figure worst_case_figure(const std::vector<Searched>& searched,
                         const std::vector<RunResult>& runs) {
  std::string script = "set multiplot layout 2,1\nset grid\nset key outside right top\n";
  std::string hist_plot = "plot 1 w l dt 2 lc rgb 'black' t 'bound rho = 1'", d_plot = "plot ";
  for (std::size_t j = 0; j < searched.size(); ++j) {
    const SearchSummary& r = searched[j].result;
    const std::string& law = searched[j].rerun.controller;
    const std::string ineq = inequality_of(law);
    const Trajectory& tr = runs[j].traj;
    std::vector<std::vector<double>> hist;
    for (const HistoryPoint& h : r.history) hist.push_back({double(h.evaluation), h.ratio});
    hist.push_back({double(r.evaluations), r.ratio});
    const std::string hb = "h" + std::to_string(j), db = "d" + std::to_string(j);
    script += data_block(hb, hist);
    hist_plot += ", $" + hb + " u 1:2 w steps lw 1.5 t '" + law + " " + ineq + "'";
    if (!tr.stopped_early) {
      const Series d = series_of(tr, Signal::kDissipationResidual);
      script += data_block(db, thinned(d.t, {d.y}, 600));
      d_plot += std::string(j ? ", " : "") + "$" + db + " u 1:2 w l lw 1.3 t '" + law + " " +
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
  return f;
}

}  // namespace

Output run_worst_case(const Context& ctx) {
  SearchPlan p;
  p.K = ctx.quick ? 3 : 5;
  p.starts = ctx.quick ? 2 : 4;
  p.budget = ctx.quick ? 12 : 48;
  const double T = p.T;
  const std::vector<std::string> laws = {"hinf1", "hinf2"};
  const Variant v = make_variant("planar2-wall", "planar2-wall-T2", "T = 2 s",
                                 [T](toml::table& t) { set_value(t, "numerics", "T", T); });

  Output out;
  Section& s = out.section;
  s.title = "The integrated inequalities (96), (107) under the worst-case disturbance";
  s.summary =
      "hinf1 and hinf2 on the dead-zone plant, planar2-wall, T = " + fmt(T) + " s. A closed-loop "
      "worst-case search (BOBYQA, " + std::to_string(p.starts) + " starts, " +
      std::to_string(p.budget) + " simulations, seed " + std::to_string(p.seed) + ") over the "
      "actuator-torque channel: piecewise-constant w on " + std::to_string(p.K) + " intervals per "
      "joint, energy int|w|^2 = " + fmt(p.energy) + " (N m)^2 s. It maximises rho = (Y - Pi)/sum "
      "gamma_i^2 W_i, the common gamma scale squared of the integrated inequality (the exogenous "
      "energy counted in the d channel). Verdict rule: the inequality holds under the search when "
      "the best rho <= 1 (a run that stops early, e.g. because the disturbance makes the force loop "
      "fold, counts as rho = 0 and is reported: the verdict covers the disturbances under which "
      "the closed loop exists). The worst "
      "case found is simulated again on its own: its D(T) and c are in the table and D(t) "
      "in the figure.";
  s.table = {{"controller", "best rho", "c = sqrt(rho)", "simulations", "stopped early",
              "rerun: c", "rerun: D(T)", "worst disturbance", "command"}};
  std::vector<Searched> searched;
  std::vector<RunSpec> reruns;
  for (const std::string& law : laws) {
    searched.push_back(search_law(p, v, law, ctx.threads));
    reruns.push_back(searched.back().rerun);
  }
  write_variants(reruns, ctx.report_dir, "worst-case");
  const std::vector<RunResult> runs = run_all(reruns, ctx.threads);
  for (std::size_t j = 0; j < laws.size(); ++j) judge_law(searched[j], runs[j], out);
  s.figures.push_back(worst_case_figure(searched, runs));
  s.scenarios = scenario_refs(reruns);
  return out;
}

}  // namespace hinfcon::cli::reproduce
