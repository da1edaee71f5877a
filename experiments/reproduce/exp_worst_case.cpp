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
  StopTally stops;
  RunSpec rerun;
  RunSpec existence;  // the existence finding's disturbance rerun (when stops.found)
  std::string command;
};

std::string inequality_of(const std::string& law) { return law == "hinf1" ? "(96)" : "(107)"; }

Searched search_law(const SearchPlan& p, const Variant& v, const std::string& law, int threads,
                    Objective objective = Objective::kCommonScale) {
  ClosedLoopSubject subj;
  subj.objective = objective;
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
  Searched r{search_worst_case(sys, o), 0, {}, RunSpec{v, law, "deadzone"}, RunSpec{v, law, "deadzone"}, ""};
  r.failed = sys.failed_runs();
  r.stops = sys.stops();
  r.rerun.disturbance = sys.disturbance(r.result.coefficients);
  if (r.stops.found) r.existence.disturbance = parse_disturbance_spec(r.stops.disturbance);
  r.command = "hinfcon worst-case --scenario planar2-wall --controller " + law +
              " --actuator deadzone --channels torque --T " + fmt(p.T) +
              " --algorithm bobyqa --basis pwc --K " + std::to_string(p.K) + " --energy " +
              fmt(p.energy) + " --starts " + std::to_string(p.starts) + " --seed " +
              std::to_string(p.seed) + " --budget-evals " + std::to_string(p.budget);
  return r;
}

// The torque channel's incremental gain against the d channel's γ, searched (the gain plots'
// measure, worst case instead of one sine): a lower bound on the channel's L² gain that can
// refute the Remark after (96)/(107).
void judge_gain_search(const Searched& w, Output& out) {
  const std::string& law = w.rerun.controller;
  const double gamma = law == "hinf1" ? w.rerun.variant.scenario.controller.gamma_hinf1[2]
                                      : w.rerun.variant.scenario.controller.gamma_hinf2[1];
  out.section.claims.push_back(bound_claim(
      {"incremental L2 gain of the torque channel, worst case of a budgeted search, <= the d "
       "channel's gamma (" + law + ")",
       law == "hinf1" ? "Remark after (96)" : "Remark after (107)", "worst-case"},
      "(gain/gamma)^2 of the worst torque found over " + std::to_string(w.result.evaluations) +
          " simulations (gain " + fmt(std::sqrt(w.result.ratio) * gamma) + " against gamma " +
          fmt(gamma) + "; " + w.rerun.disturbance.spec() + ")",
      w.result.ratio, Bound::kAtMost, 1.0 + gain::kInequalityTol, "",
      "a found input's gain is a lower bound on the channel's L2 gain: above gamma it refutes the "
      "Remark"));
  out.answers.text("verdict.gain_" + law, verdict_text(out.section.claims.back().verdict));
  out.answers.number("gain_ratio." + law, w.result.ratio, 2);
}

// The slack terms of ρ: the output energy Y − Π against each γ_i² W_i of the rerun.
std::string slack_text(const gain::ClosedLoopGain& g) {
  std::string t = "Y - Pi = " + fmt(g.output_energy - g.cross_power) + " J against";
  for (const auto& c : g.channels)
    t += " gamma^2 W(" + c.name + ") = " + fmt(c.gamma * c.gamma * c.energy) + " J";
  return t;
}

// The law's table row (with its worst case rerun), claims and answers: (96)/(107) under the
// search, scored on the existing horizon of every run (paper claim), and the existence of the
// closed loop under every disturbance of the searched energy (paper claim: Theorems 3, 4 claim
// a uniformly bounded solution), decided on the existence finding's disturbance run again.
void judge_law(const Searched& w, const RunResult& rerun, const RunResult& existence, Output& out) {
  Section& s = out.section;
  const std::string& law = w.rerun.controller;
  const SearchSummary& r = w.result;
  const Trajectory& tr = rerun.traj;
  double c_rerun = NAN, maxD = NAN;
  std::string slack = "the rerun has no horizon";
  if (tr.rows.size() >= 2) {
    const gain::ClosedLoopGain g = gain::evaluate_gain(tr, *design_of(w.rerun), w.rerun.disturbance,
                                                       nullptr, gain::Horizon::kExisting);
    c_rerun = g.scale;
    maxD = series_of(tr, Signal::kDissipationResidual).y.back();
    slack = slack_text(g) + (tr.stopped_early ? " (on [0, " + fmt(tr.rows.back()[0]) + "] s)" : "");
  }
  const StopTally& st = w.stops;
  s.table.push_back({law, fmt(r.ratio), fmt(std::sqrt(r.ratio)), std::to_string(r.evaluations),
                     std::to_string(st.folds) + " / " + std::to_string(st.no_solution) + " / " +
                         std::to_string(st.other),
                     fmt(c_rerun), fmt(maxD), slack, w.rerun.disturbance.spec(), w.command});
  const std::string ineq = inequality_of(law);
  const std::string theorem = law == "hinf1" ? "Theorem 3" : "Theorem 4";
  s.claims.push_back(bound_claim(
      {"integrated inequality " + ineq + " on the existing solution under the worst-case torque "
       "disturbance of a budgeted search (" + law + ")",
       theorem + ", " + ineq, "worst-case"},
      "best rho over " + std::to_string(r.evaluations) + " simulations (" +
          std::to_string(st.scored_truncated) + " stopped runs scored on their existing "
          "horizon; worst case rerun: D(T) = " + fmt(maxD) + " J, " + slack + ")",
      r.ratio, Bound::kAtMost, 1.0 + gain::kInequalityTol, "",
      "rho <= 1 is (96)/(107) with the prescribed gammas; the gamma2^2 int|Phi1~|^2 term "
      "usually dominates the right side (the slack shown)"));
  out.answers.text("verdict." + law, verdict_text(s.claims.back().verdict));
  const ClaimText exist{"the continuous-time closed loop of " + law + " exists under every "
                        "torque disturbance of the searched energy (" + law + ")",
                        theorem + "; paper/NOTES.md (force loop)", "worst-case"};
  if (st.found)
    s.claims.push_back(existence_claim(exist, {{"disturbance " + w.existence.disturbance.spec(),
                                                &existence.traj}}));
  else if (st.other > 0)
    s.claims.push_back(inconclusive(exist, std::to_string(st.other) + " of " +
                                               std::to_string(r.evaluations) +
                                               " simulations stopped without a certified fold",
                                    "uncertified stops do not decide existence"));
  else
    s.claims.push_back(existence_claim(exist, {{"worst case", &tr}}));
  s.claims.back().measured += "; stops over the search: " + std::to_string(st.folds) +
                              " certified folds, " + std::to_string(st.no_solution) +
                              " without a solution at t = 0, " + std::to_string(st.other) + " other";
  out.answers.text("verdict.exists_" + law, verdict_text(s.claims.back().verdict));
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
      "energy counted in the d channel). (96)/(107) are claimed for any finite t on an existing "
      "solution, so a run the disturbance makes fold at t_f is scored on [0, t_f). Verdict rules: "
      "the inequality holds under the search when the best rho <= 1; the closed loop exists under "
      "every searched disturbance unless a run stopped at a certified fold or without a solution "
      "at t = 0 (that disturbance, the earliest such stop, is run again and shown). The worst "
      "case found is simulated again on its own: its D(T), c and the slack terms of rho (which "
      "gamma_i^2 W_i carries the right side) are in the table and D(t) in the figure. A second "
      "search of the same budget maximises the torque channel's incremental gain over the d "
      "channel's gamma (the gain plots' measure, worst case instead of one sine); verdict rule: "
      "(gain/gamma)^2 <= 1.";
  s.table = {{"controller", "best rho", "c = sqrt(rho)", "simulations",
              "stops: folds / no solution at t = 0 / other", "rerun: c", "rerun: D(T)",
              "rerun: slack of rho", "worst disturbance", "command"}};
  std::vector<Searched> searched;
  std::vector<RunSpec> reruns;  // the worst cases, then the existence findings' disturbances
  for (const std::string& law : laws) {
    searched.push_back(search_law(p, v, law, ctx.threads));
    reruns.push_back(searched.back().rerun);
  }
  for (const Searched& w : searched) reruns.push_back(w.existence);
  write_variants(reruns, ctx.report_dir, "worst-case");
  const std::vector<RunResult> runs = run_all(reruns, ctx.threads);
  for (std::size_t j = 0; j < laws.size(); ++j) {
    judge_law(searched[j], runs[j], runs[laws.size() + j], out);
    judge_gain_search(search_law(p, v, laws[j], ctx.threads, Objective::kIncrementalGain), out);
  }
  s.figures.push_back(worst_case_figure(searched, runs));
  s.scenarios = scenario_refs(reruns);
  return out;
}

}  // namespace hinfcon::cli::reproduce
