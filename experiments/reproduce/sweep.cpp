#include "sweep.h"

#include <cmath>
#include <cstdio>

#include "hinfcon/reports/claims.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

std::string value_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// File-name-safe form of a value: 0.5 → "0p5".
std::string value_id(double v) {
  std::string s = value_text(v);
  for (char& c : s)
    if (c == '.') c = 'p';
  return s;
}

// One run per value of every sweep; `first` gets the index of each sweep's first run.
std::vector<RunSpec> plan_runs(const SweepSetup& setup, double T, std::vector<std::size_t>& first) {
  std::vector<RunSpec> specs;
  for (const Sweep& sw : setup.sweeps) {
    first.push_back(specs.size());
    for (double v : sw.values) {
      const std::string label = sw.id + " = " + value_text(v);
      const auto apply = sw.apply;
      Variant var = make_variant(
          "planar2-wall", "planar2-wall-" + setup.controller + "-" + sw.id + "-" + value_id(v),
          label,
          [apply, v, T](toml::table& t) {
            apply(t, v);
            set_value(t, "numerics", "T", T);
          },
          label + ", T = " + value_text(T) + " s");
      specs.push_back(RunSpec{var, setup.controller, setup.actuator});
    }
  }
  return specs;
}

// The tail RMS of the runs of one sweep that reached T, against the swept setting x.
struct SweepPoints {
  std::vector<double> xs, rs, ths;  // x, RMS ‖(θ̃, μ)‖, RMS ‖θ̃‖
  std::string excluded;             // the runs that stopped
};

// RMS of λ − λ_d over t ≥ t_tail.
double lambda_error_rms(const Trajectory& tr, double t_tail) {
  reports::Series le;
  const int cl = tr.column(Signal::kLambda, 0), cd = tr.column(Signal::kLambdaDesired, 0);
  for (const auto& row : tr.rows) {
    le.t.push_back(row[0]);
    le.y.push_back(row[cl] - row[cd]);
  }
  return rms_from(le, t_tail);
}

// One table row and the answers of every run of sweep `sw` (runs from index `first`).
SweepPoints measure_sweep(const Sweep& sw, const std::vector<RunResult>& runs, std::size_t first,
                          double t_tail, Output& out) {
  Section& s = out.section;
  SweepPoints p;
  for (std::size_t k = 0; k < sw.values.size(); ++k) {
    const RunResult& r = runs[first + k];
    const Trajectory& tr = r.traj;
    const double x = sw.x_of(sw.values[k]);
    if (tr.stopped_early) {
      // The kind of the stop (sim/stop.h), not its message, labels the excluded run.
      p.excluded += (p.excluded.empty() ? "" : "; ") + r.spec.variant.label + ": " + stop_text(tr);
      s.table.push_back({sw.id, value_text(sw.values[k]), fmt(x), stop_text(tr), "", "",
                         run_command(r.spec)});
      out.answers.text("stopped." + sw.id + "_" + value_id(sw.values[k]), name_of(tr.stop.kind));
      continue;
    }
    const double res = rms_from(stacked_norm(tr, {Signal::kThetaError, Signal::kMu}), t_tail);
    const double th = rms_from(norm_of(tr, Signal::kThetaError), t_tail);
    const double lr = lambda_error_rms(tr, t_tail);
    p.xs.push_back(x);
    p.rs.push_back(res);
    p.ths.push_back(th);
    s.table.push_back({sw.id, value_text(sw.values[k]), fmt(x), fmt(res), fmt(th), fmt(lr),
                       run_command(r.spec)});
    out.answers.number("residual." + sw.id + "_" + value_id(sw.values[k]), res, 4);
    out.answers.number("theta_err." + sw.id + "_" + value_id(sw.values[k]), th, 4);
  }
  return p;
}

// The sweep's two claims (log-log slope against the claimed exponent) and their answers; the
// fits in `fit_r`, `fit_t`. Returns false when fewer than 3 runs completed (no fit).
bool claim_sweep(const Sweep& sw, const std::string& experiment, const SweepPoints& p,
                 LogLogFit& fit_r, LogLogFit& fit_t, Output& out) {
  Section& s = out.section;
  // Two readings of the claim: the stacked norm the theorems name, and the tracking part alone
  // (mu is a filtered force error, in N m, and dominates the stacked norm when it is larger).
  const std::string note = p.excluded.empty() ? "" : "; excluded: " + p.excluded;
  const ClaimText stacked{sw.claim + ": ||(theta~, mu)||", sw.reference, experiment};
  const ClaimText tracking{sw.claim + ": ||theta~|| alone", sw.reference, experiment};
  const bool enough = p.xs.size() >= 3;
  if (enough) {
    fit_r = fit_loglog(p.xs, p.rs);
    fit_t = fit_loglog(p.xs, p.ths);
    s.claims.push_back(scaling_claim(stacked, fit_r, sw.claimed, sw.x_name));
    s.claims.back().measured += note;
    s.claims.push_back(scaling_claim(tracking, fit_t, sw.claimed, sw.x_name));
    s.claims.back().measured += note;
    out.answers.number("slope." + sw.id, fit_r.slope, 3);
    out.answers.number("slope_theta." + sw.id, fit_t.slope, 3);
  } else {
    for (const ClaimText& t : {stacked, tracking})
      s.claims.push_back(boolean_claim(t, false, "fewer than 3 runs completed" + note,
                                       "the sweep cannot be fitted"));
  }
  out.answers.text("verdict." + sw.id, verdict_text(s.claims[s.claims.size() - 2].verdict));
  out.answers.text("verdict_theta." + sw.id, verdict_text(s.claims.back().verdict));
  return enough;
}

// The gnuplot panel of sweep number `w`: both RMS against x, their fits and the claimed slope.
std::string sweep_panel(const Sweep& sw, std::size_t w, const SweepPoints& p,
                        const LogLogFit& fit_r, const LogLogFit& fit_t) {
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 0; k < p.xs.size(); ++k) rows.push_back({p.xs[k], p.rs[k], p.ths[k]});
  const std::string blk = "p" + std::to_string(w);
  auto line = [](double intercept, double slope) {
    char b[128];
    std::snprintf(b, sizeof b, "10**(%.12g) * x**(%.12g)", intercept, slope);
    return std::string(b);
  };
  // The claimed exponent drawn through the geometric mean of the tracking points.
  double lx = 0.0, ly = 0.0;
  for (std::size_t k = 0; k < p.xs.size(); ++k) {
    lx += std::log10(p.xs[k]) / static_cast<double>(p.xs.size());
    ly += std::log10(p.ths[k]) / static_cast<double>(p.xs.size());
  }
  char slopes[160];
  std::snprintf(slopes, sizeof slopes, "%.2f", fit_r.slope);
  const std::string sr = slopes;
  std::snprintf(slopes, sizeof slopes, "%.2f", fit_t.slope);
  const std::string st = slopes;
  return data_block(blk, rows) + "set xlabel '" + sw.axis + "'\n" + "plot $" + blk +
         " u 1:2 w p pt 7 ps 1.2 lc 1 t '‖(θ − θ_d, μ)‖', " + line(fit_r.intercept, fit_r.slope) +
         " w l lw 1.5 lc 1 t 'fit: slope " + sr + "', $" + blk +
         " u 1:3 w p pt 5 ps 1.2 lc 2 t '‖θ − θ_d‖ (rad)', " +
         line(fit_t.intercept, fit_t.slope) + " w l lw 1.5 lc 2 t 'fit: slope " + st + "', " +
         line(ly - sw.claimed * lx, sw.claimed) + " w l dt 2 lw 1.5 lc 8 t 'claimed slope " +
         value_text(sw.claimed) + "'\n";
}

}  // namespace

Output run_sweeps(const Context& ctx, const SweepSetup& setup) {
  const double T = ctx.quick ? 10.0 : 20.0;
  std::vector<std::size_t> first;  // index of each sweep's first run
  std::vector<RunSpec> specs = plan_runs(setup, T, first);
  write_variants(specs, ctx.report_dir, setup.experiment);
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);

  Output out;
  Section& s = out.section;
  s.table.push_back({"sweep", "setting", "x", "RMS ||(theta~, mu)||",
                     "RMS ||theta~|| (rad)", "RMS |lambda - lambda_d| (N)", "run"});
  const double t_tail = 0.75 * T;
  std::string script = "set logscale xy\nset format y '10^{%L}'\nset grid\n"
                       "set ylabel 'RMS over the last quarter'\nset key below font ',9'\n"
                       "set multiplot layout 1," +
                       std::to_string(setup.sweeps.size()) + "\n";
  for (std::size_t w = 0; w < setup.sweeps.size(); ++w) {
    const Sweep& sw = setup.sweeps[w];
    const SweepPoints p = measure_sweep(sw, runs, first[w], t_tail, out);
    LogLogFit fit_r, fit_t;
    if (claim_sweep(sw, setup.experiment, p, fit_r, fit_t, out))
      script += sweep_panel(sw, w, p, fit_r, fit_t);
  }
  script += "unset multiplot\n";
  Figure f;
  f.name = setup.experiment + "-residual";
  f.caption = "Residual region of " + setup.controller + " on the " + setup.actuator +
              " plant: RMS over the last quarter of a " + value_text(T) + " s run of "
              "||(theta~, mu)|| (circles; mu in N m) and of ||theta~|| alone (squares, rad) "
              "against each swept setting (log-log), with least-squares lines and the claimed "
              "exponent (dashed, through the tracking points). Runs that stopped (a fold of the "
              "force loop) are listed in the table and left out of the fits.";
  f.script = script;
  f.width = 420 * static_cast<int>(setup.sweeps.size());
  f.height = 440;
  s.figures.push_back(f);
  s.scenarios = scenario_refs(specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
