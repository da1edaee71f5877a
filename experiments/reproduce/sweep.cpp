#include "sweep.h"

#include <cmath>
#include <cstdio>

#include "hinfcon/analysis/conditions/theorem_conditions.h"
#include "hinfcon/reports/claims.h"
#include "hinfcon/reports/residual.h"
#include "hinfcon/scenario/build.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

// A transient tail is run again over this many times the horizon (issue 16: "otherwise lengthen
// the horizon or report inconclusive: still transient"); a choice that keeps the quick mode's
// cost at a few seconds.
constexpr double kExtension = 4.0;

std::string value_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

RunSpec point_spec(const SweepSetup& setup, const Sweep& sw, double v, double T) {
  const std::string label = sw.id + " = " + value_text(v);
  const auto apply = sw.apply;
  Variant var = make_variant(
      "planar2-wall",
      "planar2-wall-" + setup.controller + "-" + sw.id + "-" + file_id(v) + "-T" + file_id(T),
      label,
      [apply, v, T](toml::table& t) {
        apply(t, v);
        set_value(t, "numerics", "T", T);
      },
      label + ", T = " + value_text(T) + " s");
  return RunSpec{var, setup.controller, setup.actuator};
}

// One run per value of every sweep; `first` gets the index of each sweep's first run.
std::vector<RunSpec> plan_runs(const SweepSetup& setup, double T, std::vector<std::size_t>& first) {
  std::vector<RunSpec> specs;
  for (const Sweep& sw : setup.sweeps) {
    first.push_back(specs.size());
    for (double v : sw.values) specs.push_back(point_spec(setup, sw, v, T));
  }
  return specs;
}

// The residual inequality of the run's law and settings (reports/residual.h).
ResidualForm residual_form(const RunSpec& r) {
  const ControllerSpec& c = r.variant.scenario.controller;
  ResidualForm f;
  f.alpha = c.alpha;
  if (r.controller == "adaptive-inverse") {
    f.law = ResidualForm::Law::kSectionV;
    f.lambda_K = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c.K).eigenvalues().minCoeff();
  } else {
    f.law = ResidualForm::Law::kHinf;
    f.gamma_d = r.controller == "hinf1" ? c.gamma_hinf1[2] : c.gamma_hinf2[1];
    f.Gamma1_inverse = c.Gamma1.inverse();
  }
  return f;
}

// What one point measured on its tail.
struct Point {
  double x = 0.0;
  TailBalance balance;
  double sigma = 0.0, mu = 0.0, d = 0.0, theta = 0.0;  // tail RMS
  double T = 0.0;
  std::size_t run = 0;  // index into the runs (the extended run when there is one)
};

bool stationary(const TailBalance& b) { return std::abs(b.release) <= kStationaryRatio * b.dterm; }

Point measure_point(const Sweep& sw, double v, const RunResult& r) {
  const Trajectory& tr = r.traj;
  const double T = r.spec.variant.scenario.numerics.T;
  const double t0 = 0.75 * T;
  Point p;
  p.x = v;
  p.T = T;
  p.balance = tail_balance(tr, residual_form(r.spec), t0, sw.id + " = " + value_text(v));
  p.sigma = rms_from(norm_of(tr, Signal::kSigma), t0);
  p.mu = rms_from(norm_of(tr, Signal::kMu), t0);
  p.d = rms_from(norm_of(tr, Signal::kD), t0);
  p.theta = rms_from(norm_of(tr, Signal::kThetaError), t0);
  return p;
}

// "exponents against x: sigma −0.8 (implied −1), mu −0.45 (implied −0.5), d −0.13; the paper
// states −1 for ||(theta~, mu)||" from the points (at least 3).
std::string exponents_text(const Sweep& sw, const std::vector<Point>& pts, Output& out) {
  if (pts.size() < 3) return "; fewer than 3 points: no exponents";
  std::vector<double> x, s, m, d;
  for (const Point& p : pts) {
    x.push_back(p.x);
    s.push_back(p.sigma);
    m.push_back(p.mu);
    d.push_back(p.d);
  }
  const LogLogFit fs = fit_loglog(x, s), fm = fit_loglog(x, m), fd = fit_loglog(x, d);
  out.answers.number("exponent_sigma." + sw.id, fs.slope, 2);
  out.answers.number("exponent_mu." + sw.id, fm.slope, 2);
  auto implied = [](double e) { return std::isnan(e) ? std::string("none") : fmt(e); };
  return "; measured exponents against " + sw.x_name + ": sigma " + fmt(fs.slope) +
         " (the inequality implies " + implied(sw.implied_sigma) + "), mu " + fmt(fm.slope) +
         " (implies " + implied(sw.implied_mu) + "), d " + fmt(fd.slope) + "; the paper states " +
         (std::isnan(sw.stated) ? std::string("none") : fmt(sw.stated)) +
         " for ||(theta~, mu)||. " + sw.implied_note;
}

// The sweep's claim and answers from its points (runs that reached T), and the table rows.
void claim_sweep(const Sweep& sw, const std::string& experiment, const std::vector<Point>& pts,
                 const std::vector<RunResult>& runs, const std::string& excluded, Output& out) {
  Section& s = out.section;
  std::vector<TailBalance> balances;
  for (const Point& p : pts) {
    balances.push_back(p.balance);
    const std::string key = sw.id + "_" + file_id(p.x);
    s.table.push_back({sw.id, value_text(p.x), fmt(p.T), fmt(p.sigma), fmt(p.mu), fmt(p.d),
                       fmt(p.theta), fmt(p.balance.lhs), fmt(p.balance.release),
                       fmt(p.balance.dterm), stationary(p.balance) ? "yes" : "no",
                       run_command(runs[p.run].spec)});
    out.answers.number("sigma_rms." + key, p.sigma, 3);
    out.answers.number("mu_rms." + key, p.mu, 3);
    out.answers.text("stationary." + key, stationary(p.balance) ? "yes" : "no");
  }
  std::string description = exponents_text(sw, pts, out);
  if (!excluded.empty()) description += "; stopped (left out): " + excluded;
  s.claims.push_back(residual_region_claim({sw.claim, sw.reference, experiment}, balances,
                                           description));
  out.answers.text("verdict." + sw.id, verdict_text(s.claims.back().verdict));
}

// The gnuplot panel of sweep number `w`: tail RMS of ‖σ‖, ‖μ‖, ‖d‖ against x with the exponents
// the inequality implies (dashed, through the geometric mean of the σ and μ points).
std::string sweep_panel(const Sweep& sw, std::size_t w, const std::vector<Point>& pts) {
  std::vector<std::vector<double>> rows;
  double lx = 0.0, ls = 0.0, lm = 0.0;
  const double n = static_cast<double>(pts.size());
  for (const Point& p : pts) {
    rows.push_back({p.x, p.sigma, p.mu, p.d});
    lx += std::log10(p.x) / n;
    ls += std::log10(p.sigma) / n;
    lm += std::log10(p.mu) / n;
  }
  const std::string blk = "p" + std::to_string(w);
  auto line = [&](double through, double e, const char* colour, const char* what) {
    if (std::isnan(e)) return std::string();
    char b[256];
    std::snprintf(b, sizeof b,
                  ", 10**(%.12g) * x**(%.12g) w l dt 2 lw 1.3 lc %s t 'implied by the "
                  "inequality: %s ~ x^{%g}'",
                  through - e * lx, e, colour, what, e);
    return std::string(b);
  };
  return data_block(blk, rows) + "set xlabel '" + sw.axis + "'\nplot $" + blk +
         " u 1:2 w lp pt 7 ps 1.2 lc 1 t '‖σ‖', $" + blk + " u 1:3 w lp pt 5 ps 1.2 lc 2 t '‖μ‖', $" +
         blk + " u 1:4 w lp pt 9 ps 1.2 lc 3 t '‖d‖ (N m)'" + line(ls, sw.implied_sigma, "1", "σ") +
         line(lm, sw.implied_mu, "2", "μ") + "\n";
}

// Condition 3) of Theorem 1 along every completed run, with the estimates the law produced:
// min over the samples of λ_min((1+α)I + κM̂(θ(t); Φ̂1(t))) (issue 16: a paper claim, the
// hypothesis of the theorems evaluated where they are applied).
void condition3_along_runs(const std::string& experiment, const std::vector<RunResult>& runs,
                           Output& out) {
  double worst = INFINITY;
  std::string where;
  long samples = 0;
  for (const RunResult& r : runs) {
    if (r.traj.stopped_early || r.traj.rows.empty()) continue;
    const Scenario& sc = r.spec.variant.scenario;
    const ScenarioSetup setup = build_setup(sc);
    const Trajectory& tr = r.traj;
    const int n = tr.columns.size(Signal::kTheta), p = tr.columns.size(Signal::kPhi1Hat);
    const int cq = tr.column(Signal::kTheta), cp = tr.column(Signal::kPhi1Hat);
    Vec q(n);
    ParamVec phi(p);
    for (const auto& row : tr.rows) {
      for (int k = 0; k < n; ++k) q[k] = row[cq + k];
      for (int k = 0; k < p; ++k) phi[k] = row[cp + k];
      const double l = conditions::condition3_at(*setup.robot, q, phi, sc.controller.alpha,
                                                 sc.controller.kappa);
      ++samples;
      if (l < worst) {
        worst = l;
        where = r.spec.variant.label + ", t = " + fmt(row[0]) + " s";
      }
    }
  }
  out.section.claims.push_back(bound_claim(
      {"condition 3): (1+alpha)I + kappa M^(theta(t); Phi1^(t)) non-singular along every run of "
       "this experiment",
       "Theorem 1, 3)", experiment},
      "min lambda_min over " + std::to_string(samples) + " samples (at " + where + ")",
      samples > 0 ? worst : NAN, Bound::kAbove, 0.0, "",
      "the theorems' hypothesis with the estimates the law produced"));
  out.answers.number("condition3.min_lambda", worst, 3);
  out.answers.text("verdict.condition3", verdict_text(out.section.claims.back().verdict));
}

// Runs the transient points again over kExtension × T; `runs` grows by those runs and the
// points refer to them.
void extend_transient(const SweepSetup& setup, const std::vector<Sweep*>& of,
                      std::vector<Point*>& pts, std::vector<RunSpec>& specs,
                      std::vector<RunResult>& runs, const Context& ctx) {
  std::vector<RunSpec> more;
  std::vector<std::size_t> which;
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (!stationary(pts[k]->balance)) {
      more.push_back(point_spec(setup, *of[k], pts[k]->x, kExtension * pts[k]->T));
      which.push_back(k);
    }
  if (more.empty()) return;
  // runs.txt lists every run of the experiment: written again with the extended ones
  const std::size_t before = specs.size();
  specs.insert(specs.end(), more.begin(), more.end());
  write_variants(specs, ctx.report_dir, setup.experiment);
  for (std::size_t i = 0; i < more.size(); ++i) more[i] = specs[before + i];
  std::vector<RunResult> done = run_all(more, ctx.threads);
  for (std::size_t i = 0; i < done.size(); ++i) {
    runs.push_back(std::move(done[i]));
    if (runs.back().traj.stopped_early) continue;  // keep the shorter run's figures
    const std::size_t k = which[i];
    *pts[k] = measure_point(*of[k], pts[k]->x, runs.back());
    pts[k]->run = runs.size() - 1;
  }
}

}  // namespace

Output run_sweeps(const Context& ctx, const SweepSetup& setup) {
  const double T = ctx.quick ? 10.0 : 20.0;
  std::vector<std::size_t> first;  // index of each sweep's first run
  std::vector<RunSpec> specs = plan_runs(setup, T, first);
  write_variants(specs, ctx.report_dir, setup.experiment);
  std::vector<RunResult> runs = run_all(specs, ctx.threads);

  Output out;
  Section& s = out.section;
  s.table.push_back({"sweep", "setting", "T (s)", "RMS ||sigma||", "RMS ||mu||",
                     "RMS ||d|| (N m)", "RMS ||theta~|| (rad)", "int l (J)", "released (J)",
                     "int delta (J)", "stationary", "run"});
  // every point that reached T, per sweep; the stopped ones named
  std::vector<std::vector<Point>> points(setup.sweeps.size());
  std::vector<std::string> excluded(setup.sweeps.size());
  for (std::size_t w = 0; w < setup.sweeps.size(); ++w)
    for (std::size_t k = 0; k < setup.sweeps[w].values.size(); ++k) {
      const RunResult& r = runs[first[w] + k];
      const double v = setup.sweeps[w].values[k];
      if (r.traj.stopped_early) {
        excluded[w] += (excluded[w].empty() ? "" : "; ") + r.spec.variant.label + ": " + stop_text(r.traj);
        out.answers.text("stopped." + setup.sweeps[w].id + "_" + file_id(v), name_of(r.traj.stop.kind));
        continue;
      }
      points[w].push_back(measure_point(setup.sweeps[w], v, r));
      points[w].back().run = first[w] + k;
    }
  std::vector<Point*> all;
  std::vector<Sweep*> of;
  std::vector<Sweep> sweeps = setup.sweeps;
  for (std::size_t w = 0; w < sweeps.size(); ++w)
    for (Point& p : points[w]) {
      all.push_back(&p);
      of.push_back(&sweeps[w]);
    }
  extend_transient(setup, of, all, specs, runs, ctx);

  std::string script = "set logscale xy\nset format y '10^{%L}'\nset grid\n"
                       "set ylabel 'RMS over the last quarter'\nset key below font ',9'\n"
                       "set multiplot layout 1," + std::to_string(sweeps.size()) + "\n";
  for (std::size_t w = 0; w < sweeps.size(); ++w) {
    claim_sweep(sweeps[w], setup.experiment, points[w], runs, excluded[w], out);
    if (!points[w].empty()) script += sweep_panel(sweeps[w], w, points[w]);
  }
  script += "unset multiplot\n";
  condition3_along_runs(setup.experiment, runs, out);
  Figure f;
  f.name = setup.experiment + "-residual";
  f.caption = "Residual of " + setup.controller + " on the " + setup.actuator + " plant: RMS over "
              "the last quarter of the run (T = " + value_text(T) + " s, or " +
              value_text(kExtension * T) + " s where the shorter tail was still transient) of "
              "||sigma|| (rad/s), ||mu|| and the inverse residual ||d|| (N m) against each swept "
              "setting (log-log), with the exponents the residual inequality implies for sigma "
              "and mu at a fixed ||d|| (dashed). Runs that stopped are listed in the claims and "
              "left out.";
  f.script = script;
  f.width = 420 * static_cast<int>(sweeps.size());
  f.height = 440;
  s.figures.push_back(f);
  s.scenarios = scenario_refs(specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
