// (88), (91): the Section VI weight q(x) = ¼σᵀK_Rσ + (1+α)(1 − (1+α)/(2γ1²))‖μ‖² is a positive
// function only when γ1² > (1+α)/2. Two measurements: the minimum of the implemented q over the
// unit sphere of x = (σ, μ), as a function of γ1, whose sign change is compared with (91); and the
// reference hinf1 run (γ1 = 1.5) repeated with γ1 = 0.9 (γ1² = 0.81 ≤ 1, --allow-violation), with
// q and the dissipation residual of (96) along both runs; and the HJI checker (analysis/hji) at
// sampled states of its default box, for both values of γ1.
#include <algorithm>
#include <cmath>

#include "hinfcon/analysis/hji/hji_check.h"
#include "hinfcon/control/section6_hinf1.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/reports/claims.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

using namespace reports;

// min over ‖(σ, μ)‖ = 1 of q(x) as the Section VI design computes it (88), for one γ1: x sweeps
// σ = cos a · e_i, μ = sin a · e_j over a ∈ [0, π/2] (q is a sum of a form in σ and one in μ, so
// coordinate directions and their mixtures are enough for a diagonal K_R).
double min_q_on_sphere(const Scenario& sc, int n, int p, double gamma1) {
  const Eigen::VectorXd& g = sc.controller.gamma_hinf1;
  const auto design = make_hinf1_design(sc.controller.K_R, sc.controller.alpha,
                                        Eigen::Vector3d(gamma1, g[1], g[2]), true);
  const Regressor Omega1 = Regressor::Zero(p, n);
  Stabilizer<double> st;
  double m = INFINITY;
  constexpr int kSteps = 90;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k <= kSteps; ++k) {
        const double a = 0.5 * 3.141592653589793 * k / kSteps;
        Vec sigma = Vec::Zero(n), mu = Vec::Zero(n);
        sigma[i] = std::cos(a);
        mu[j] = std::sin(a);
        design->stabilizer(sigma, mu, Omega1, st);
        m = std::min(m, st.q);
      }
  return m;
}

// min over the unit sphere of q against γ1² from 0.25 to 2, and the γ1² where it changes sign
// (bisection, when [0.25, 2] brackets it).
struct ThresholdScan {
  std::vector<std::vector<double>> scan;  // (γ1², min q)
  bool bracket = false;
  double measured = NAN;
};

ThresholdScan scan_threshold(const Scenario& sc) {
  ThresholdScan r;
  const int dof = static_cast<int>(sc.controller.K_R.rows());
  const int np = static_cast<int>(sc.controller.phi1_hat0.size());
  for (int k = 0; k <= 60; ++k) {
    const double g2 = 0.25 + 1.75 * k / 60.0;  // γ1² from 0.25 to 2
    r.scan.push_back({g2, min_q_on_sphere(sc, dof, np, std::sqrt(g2))});
  }
  double lo = 0.25, hi = 2.0;  // min q < 0 at lo, > 0 at hi
  r.bracket = min_q_on_sphere(sc, dof, np, std::sqrt(lo)) < 0.0 &&
              min_q_on_sphere(sc, dof, np, std::sqrt(hi)) > 0.0;
  if (r.bracket)
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (min_q_on_sphere(sc, dof, np, std::sqrt(mid)) < 0.0 ? lo : hi) = mid;
    }
  r.measured = 0.5 * (lo + hi);
  return r;
}

// q and D along the two runs, one table row each.
void tabulate_runs(const std::vector<RunResult>& runs, double T, Output& out) {
  Section& s = out.section;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Trajectory& tr = runs[k].traj;
    const Series q = series_of(tr, Signal::kQ);
    const double min_q = *std::min_element(q.y.begin(), q.y.end());
    const double frac = static_cast<double>(std::count_if(q.y.begin(), q.y.end(),
                                                          [](double v) { return v < 0.0; })) /
                        static_cast<double>(q.y.size());
    s.table.push_back({runs[k].spec.variant.label, fmt(min_q), fmt(frac),
                       fmt(maximum(series_of(tr, Signal::kDissipationResidual)).value),
                       fmt(rms_from(norm_of(tr, Signal::kThetaError), 0.75 * T)),
                       run_command(runs[k].spec)});
    const std::string key = k == 0 ? "nominal" : "violating";
    out.answers.number("min_q." + key, min_q, 4);
  }
}

// (a): the sign change of min q at the bound of (91).
void claim_threshold(const ThresholdScan& scan, double threshold, Output& out) {
  Section& s = out.section;
  // It re-evaluates the implemented q of (88): an implementation check, not evidence about
  // the paper.
  const ClaimText fn{"q(x) of (88) is a positive function exactly when gamma1^2 > (1+alpha)/2",
                     "(88), (91)", "violation91", ClaimKind::kImplementation};
  s.claims.push_back(bound_claim(
      fn,
      scan.bracket ? "|gamma1^2 at the sign change of min over |x| = 1 of q - (91)'s " +
                         fmt(threshold) + "| (found at " + fmt(scan.measured) + ")"
                   : "sign change of min q for gamma1^2 in [0.25, 2] (none found)",
      scan.bracket ? std::abs(scan.measured - threshold) : NAN, Bound::kAtMost, 1e-9, "",
      "the bisection's tolerance"));
  out.answers.number("q_sign_change_gamma1_sq", scan.measured, 6);
  out.answers.text("verdict.q_function", verdict_text(s.claims.back().verdict));
}

// (b), (c): the HJI checker (analysis/hji) at Halton points of its default state box, for both
// values of γ1.
void check_hji(const Context& ctx, const std::vector<RunResult>& runs, Output& out) {
  Section& s = out.section;
  const long samples = ctx.quick ? 500 : 4000;
  constexpr double kHjiTol = 1e-9;  // W, the checker's default tolerance
  std::vector<hji::SampleSummary> hs;
  for (const RunResult& r : runs) {
    const Scenario& sc = r.spec.variant.scenario;
    const ScenarioSetup setup = build_setup(sc);
    const hji::HjiProblem pr = hji::make_problem(sc, setup, ControllerKind::kHinf1);
    hs.push_back(hji::check_samples(pr, hji::default_box(sc, pr), samples));
  }
  for (std::size_t k = 0; k < hs.size(); ++k)
    s.table.push_back({runs[k].spec.variant.label + ": max LHS of (85)", fmt(hs[k].hji.value),
                       "min eig of q's matrix", fmt(-hs[k].q_neg.value), "",
                       "hinfcon check hji --controller hinf1 --no-run --samples " +
                           std::to_string(samples) + " --scenario " +
                           (runs[k].spec.variant.file.empty() ? runs[k].spec.variant.scenario.name
                                                              : runs[k].spec.variant.file)});
  // The left side of (85) with (88), (89) is -(1+alpha)^2/(4 gamma1^2)||sigma + mu||^2 for any
  // gamma1 (paper/NOTES.md): the check can fail only through a bug (implementation check).
  s.claims.push_back(bound_claim(
      {"with (91) violated the HJI inequality (85) itself still holds (HJI checker, sampled "
       "states)",
       "(85)-(87), (91)", "violation91", ClaimKind::kImplementation},
      "max LHS of (85) over " + std::to_string(hs[1].count) + " states (gamma1 = 0.9; " +
          fmt(hs[0].hji.value) + " W with gamma1 = 1.5)",
      hs[1].count > 0 ? hs[1].hji.value : NAN, Bound::kAtMost, kHjiTol, "W",
      "(88), (89) satisfy (87) with equality whatever gamma1, so only the positivity of q needs "
      "(91)"));
  out.answers.number("hji_max.violating", hs[1].hji.value, 3);
  out.answers.text("verdict.hji", verdict_text(s.claims.back().verdict));
  std::string direction;
  for (Eigen::Index i = 0; i < hs[1].q_direction.size(); ++i)
    direction += (i ? ", " : "") + fmt(hs[1].q_direction[i]);
  // Negative with (91) violated and positive with it, as one bound: min(−λ_violating, λ_nominal)
  // > 0 (it re-evaluates the implemented q: an implementation check).
  const double lam_bad = -hs[1].q_neg.value, lam_good = -hs[0].q_neg.value;
  s.claims.push_back(bound_claim(
      {"with (91) violated the HJI checker finds states where q(x) is not positive (and none "
       "with (91))",
       "(88), (91)", "violation91", ClaimKind::kImplementation},
      "min(-(min eig of q's matrix at gamma1 = 0.9), min eig at gamma1 = 1.5) (min eig " +
          fmt(lam_bad) + " along x = [sigma; mu] = [" + direction + "], and " + fmt(lam_good) +
          ")",
      std::min(-lam_bad, lam_good), Bound::kAbove, 0.0, "",
      "negative only without (91)"));
  out.answers.number("q_min_eig.violating", -hs[1].q_neg.value, 4);
  out.answers.text("verdict.hji_q", verdict_text(s.claims.back().verdict));
}

Figure violation_figure(const std::vector<RunResult>& runs, const ThresholdScan& scan,
                        double threshold) {
  std::vector<std::vector<double>> cols(4);
  const Series q0 = series_of(runs[0].traj, Signal::kQ), q1 = series_of(runs[1].traj, Signal::kQ);
  const Series d0 = series_of(runs[0].traj, Signal::kDissipationResidual),
               d1 = series_of(runs[1].traj, Signal::kDissipationResidual);
  const std::size_t n = std::min(q0.t.size(), q1.t.size());
  std::vector<double> t(q0.t.begin(), q0.t.begin() + static_cast<std::ptrdiff_t>(n));
  for (std::size_t k = 0; k < n; ++k) {
    cols[0].push_back(q0.y[k]);
    cols[1].push_back(q1.y[k]);
    cols[2].push_back(d0.y[k]);
    cols[3].push_back(d1.y[k]);
  }
  Figure f;
  f.name = "violation91";
  f.caption = "Top: the minimum of q(x) (88) over the unit sphere of x = (sigma, mu) against "
              "gamma1^2; the dashed line is the bound (1 + alpha)/2 of (91). Middle and bottom: "
              "hinf1 on the dead-zone plant with gamma1 = 1.5 ((91) holds) and gamma1 = 0.9 ((91) "
              "violated): q(x(t)) (J/s) and the dissipation residual D(t) of (96) (J).";
  f.script = data_block("scan", scan.scan) + data_block("d", thinned(t, cols, 1500)) +
             "set multiplot layout 3,1\nset grid\nset key outside right top\n"
             "set xlabel 'γ_1^2'\nset ylabel 'min_{|x|=1} q(x) (J/s)'\nset xzeroaxis lt -1\n"
             "set arrow from " + fmt(threshold) + ", graph 0 to " + fmt(threshold) +
             ", graph 1 nohead dt 2 lc rgb 'red'\n"
             "plot $scan u 1:2 w l lw 1.5 t 'implemented (88)'\nunset arrow\n"
             "set xlabel 't (s)'\n"
             "set ylabel 'q(x) (J/s)'\nset xzeroaxis lt -1\n"
             "plot $d u 1:2 w l lw 1.3 t 'γ_1 = 1.5', $d u 1:3 w l lw 1.3 t 'γ_1 = 0.9'\n"
             "set ylabel 'D(t) (J)'\n"
             "plot $d u 1:4 w l lw 1.3 t 'γ_1 = 1.5', $d u 1:5 w l lw 1.3 t 'γ_1 = 0.9'\n"
             "unset multiplot\n";
  f.width = 1000;
  f.height = 950;
  return f;
}

}  // namespace

Output run_violation91(const Context& ctx) {
  const double T = ctx.quick ? 10.0 : 20.0;
  constexpr double kGammaViolating = 0.9;
  const std::string tt = fmt(T);
  const Variant nominal = make_variant(
      "planar2-wall", "planar2-wall-T" + tt, "gamma1 = 1.5 (reference)",
      [T](toml::table& t) { set_value(t, "numerics", "T", T); });
  const Variant violating = make_variant(
      "planar2-wall", "planar2-wall-T" + tt + "-gamma1-0p9", "gamma1 = 0.9",
      [T](toml::table& t) {
        set_value(t, "numerics", "T", T);
        set_component(t, "controller", "gamma_hinf1", 0, kGammaViolating);
      });
  std::vector<RunSpec> specs{{nominal, "hinf1", "deadzone"},
                             {violating, "hinf1", "deadzone", true}};
  write_variants(specs, ctx.report_dir, "violation91");
  const std::vector<RunResult> runs = run_all(specs, ctx.threads);

  Output out;
  Section& s = out.section;
  const double alpha = nominal.scenario.controller.alpha;
  const double threshold = (1.0 + alpha) / 2.0;  // (91): γ1² > (1 + α)/2
  const ThresholdScan scan = scan_threshold(nominal.scenario);
  s.title = "(91): the Section VI law with gamma1^2 <= (1 + alpha)/2";
  s.summary =
      "hinf1 on the dead-zone plant, T = " + tt + " s, with the reference gamma1 = 1.5 and with "
      "gamma1 = 0.9, so gamma1^2 = 0.81 <= (1 + alpha)/2 = " + fmt(threshold) +
      " violates (91). By (88) the coefficient of |mu|^2 in q(x) is then negative. Verdict rules: "
      "(a) the minimum of the implemented q over the unit sphere of x = (sigma, mu) changes sign "
      "at gamma1^2 = (1 + alpha)/2 (located by bisection); (b) the HJI checker (hinfcon check hji, "
      "Halton points of its default state box) finds the left-hand side of (85) <= 1e-9 W for "
      "both values, since (88) and (89) satisfy (87) with equality whatever gamma1; (c) it finds "
      "q's matrix indefinite with gamma1 = 0.9 only. Along the two runs q(x(t)) and the "
      "dissipation residual D(t) of (96) are shown for comparison (table and figure): the "
      "derivation of (96) completes squares and does not use q > 0.";
  s.table = {{"run", "min q", "fraction of samples with q < 0", "max D", "RMS ||theta~|| (rad)",
              "command"}};
  tabulate_runs(runs, T, out);
  claim_threshold(scan, threshold, out);
  check_hji(ctx, runs, out);
  s.figures.push_back(violation_figure(runs, scan, threshold));
  s.scenarios = scenario_refs(specs);
  return out;
}

}  // namespace hinfcon::cli::reproduce
