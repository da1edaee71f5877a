// Theorem 1's conditions 1)–3) (theorem_conditions.h) for the reference wall and for a circular
// constraint: the manifold Ψ = 0 is traced over a full turn of θ¹, the conditions are evaluated
// on it, and along the scenario's desired path θ_d(t). Condition 3) is checked at every vertex of
// the Φ̂1 projection box (λ_min is concave in Φ̂1). The claim is about the motion: conditions
// 1)–3) hold on the part of the manifold the desired path visits; the whole-manifold results are
// reported as measured figures.
#include <cmath>

#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/analysis/conditions/report.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"
#include "hinfcon/common/io.h"
#include "hinfcon/reports/claims.h"
#include "hinfcon/scenario/build.h"
#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

namespace {

Output conditions(const Context& ctx, const std::string& name, const Variant& v,
                  const std::string& what) {
  using namespace reports;
  using namespace hinfcon::conditions;
  std::vector<RunSpec> specs{{v, "", ""}};
  write_variants(specs, ctx.report_dir, name);
  const Scenario& sc = specs[0].variant.scenario;
  const ScenarioSetup setup = build_setup(sc);

  TraceOptions to;
  to.region.joint = setup.partition.independent.front();  // a full turn of θ¹
  if (ctx.quick) {
    to.max_step = 0.05;
    to.seed_lines = 24;
    to.seed_samples = 360;
  }
  const ConditionsOptions o = conditions_options(sc, setup);
  ConditionsReport rep =
      check_conditions(*setup.robot, *setup.constraint, trace_manifold(*setup.constraint, to), o);
  rep.path = check_desired_path(*setup.robot, *setup.constraint, *setup.desired, sc.numerics.T, o);
  const PathResult& p = *rep.path;

  ConditionsProvenance from;
  from.command = ctx.command;
  from.scenario = sc.name;
  from.scenario_source = sc.source;
  from.scenario_hash = sc.hash();
  from.constraint_source = "scenario";
  from.constraint = setup.constraint->describe();
  from.parameter_names = setup.robot->parameter_names();

  Output out;
  Section& s = out.section;
  s.title = "Theorem 1 conditions on " + what;
  s.summary =
      "The constraint of " + sc.name + " (" + from.constraint + ") traced over a full turn of "
      "theta1 (" + std::to_string(rep.trace.size()) + " points, length " +
      fmt(rep.trace.length()) + " rad), with partition " + partition_text(o.partition) +
      ", alpha = " + fmt(o.alpha) + ", kappa = " + fmt(o.kappa) + " and the Phi1 projection box "
      "of the scenario (" + std::to_string(rep.c3.vertices.size()) + " vertices). The desired "
      "path theta_d(t), t in [0, " + fmt(p.T) + "] s, is sampled at " +
      std::to_string(p.samples) + " times. Verdict rules: 1) ||(L'L)^-1 L'|| <= 1 wherever J2 is "
      "invertible (an implementation check: it holds by construction for this L); 2) "
      "sigma_min(J2) > " + fmt(o.singular_tol) + " along the desired path; 3) lambda_min((1+alpha)I "
      "+ kappa M^) > 0 at every box vertex along the desired path (2) and 3) are assumptions of "
      "Theorem 1 checked on this scenario's design: a failure is a design finding). The full "
      "check is in scenarios/" + name + "/conditions.json and conditions.txt.";
  write_file_atomic(ctx.report_dir + "/scenarios/" + name + "/conditions.json",
                    conditions_json(rep, from));
  write_file_atomic(ctx.report_dir + "/scenarios/" + name + "/conditions.txt",
                    conditions_summary(rep, from));
  // Condition 1) holds by construction for this L (paper/NOTES.md): an implementation check of
  // the formulas. Conditions 2) and 3) on the scenario's design are hypotheses of Theorem 1
  // checked on the scenario (assumptions): a failure is a design finding, not a failure of the
  // paper. Condition 3) along the closed-loop runs, with the estimates Φ̂1(t) the laws produce,
  // is judged in the theorem experiments (runs.h, condition3_claim).
  s.claims.push_back(bound_claim(
      {"condition 1): (L'L)^-1 L' bounded on " + what, "Theorem 1, 1), (43)", name,
       ClaimKind::kImplementation},
      "max ||(L'L)^-1 L'|| over " + std::to_string(rep.c1.evaluated) + " points",
      rep.c1.evaluated > 0 ? rep.c1.max_norm : NAN, Bound::kAtMost, 1.0 + 1e-12, "",
      "L = [I; X] with X = -J2^-1 J1 (15), so L'L = I + X'X >= I and ||(L'L)^-1 L'|| = "
      "1/sigma_min(L) <= 1 wherever J2 is invertible (1e-12: rounding)"));
  s.claims.push_back(bound_claim(
      {"condition 2): J2 invertible (L bounded) along the desired path on " + what,
       "Theorem 1, 2), (13)", name, ClaimKind::kAssumption},
      "min sigma_min(J2) on the path (at t = " + fmt(p.t_min_margin) + " s; whole manifold: " +
          (rep.c2.holds ? "no singular point"
                        : std::to_string(rep.c2.singular_points.size()) + " singular points") +
          ")",
      p.on_constraint ? p.min_margin : NAN, Bound::kAbove, o.singular_tol, "",
      "the singularity tolerance of the check"));
  s.claims.push_back(bound_claim(
      {"condition 3): (1+alpha)I + kappa M^ non-singular for every Phi1^ in the projection box "
       "along the desired path on " + what,
       "Theorem 1, 3)", name, ClaimKind::kAssumption},
      "min lambda_min over the box vertices on the path (at t = " + fmt(p.t_min_lambda) +
          " s; whole manifold: " + fmt(rep.c3.min_lambda) + ", " +
          std::to_string(rep.c3.failing_vertices) + " of " +
          std::to_string(rep.c3.vertices.size()) + " vertices fail somewhere)",
      p.min_lambda, Bound::kAbove, 0.0, "",
      "the box is the scenario's design; Theorem 1's law (37) has no projection, and the "
      "estimates the runs produce are judged along the runs"));
  for (const Claim& c : s.claims)
    out.answers.text("verdict.condition" + std::to_string(&c - &s.claims.front() + 1),
                     verdict_text(c.verdict));
  out.answers.number("path.min_margin", p.min_margin, 4);
  out.answers.number("path.min_lambda", p.min_lambda, 4);
  out.answers.number("manifold.min_lambda", rep.c3.min_lambda, 3);
  out.answers.text("manifold.condition2", rep.c2.holds ? "holds" : "fails");

  Figure f;
  f.name = name;
  f.caption = "The constraint manifold Psi = 0 of " + sc.name + " in joint space (rad), coloured "
              "by the condition-2 margin sigma_min(J2); black dots: singular points of J2; thick "
              "black: the desired path theta_d(t).";
  f.script = conditions_figure_script(rep, from);
  f.width = 1000;
  f.height = 800;
  s.figures.push_back(f);
  s.scenarios = scenario_refs(specs);
  return out;
}

}  // namespace

Output run_conditions_wall(const Context& ctx) {
  return conditions(ctx, "conditions-wall",
                    make_variant("planar2-wall", "planar2-wall", "reference wall"),
                    "the reference wall x = 1.2 m");
}

// A circular rim of radius 0.3 m centred at (1.0, 0) m, pressed from inside; the end effector
// moves along it through s(t) = 0.6 sin(pi t) rad around its rightmost point.
Output run_conditions_circle(const Context& ctx) {
  const Variant v = make_variant(
      "planar2-wall", "planar2-circle", "circle, centre (1.0, 0) m, radius 0.3 m",
      [](toml::table& t) {
        toml::table c;
        c.insert("type", "circle");
        c.insert("centre", toml::array{1.0, 0.0});
        c.insert("radius", 0.3);
        c.insert("theta1", toml::array{1});
        t.insert_or_assign("constraint", std::move(c));
        toml::table path;
        path.insert("offset", 0.0);
        path.insert("amplitude", 0.6);
        path.insert("omega", 3.141592653589793);
        path.insert("phase", 0.0);
        t["task"].as_table()->insert_or_assign("path", std::move(path));
        set_value(t, "start", "path_parameter", 0.2);
      },
      "a circular constraint |p - (1.0, 0)| = 0.3 m, s(t) = 0.6 sin(pi t) rad, s(0) = 0.2 rad");
  return conditions(ctx, "conditions-circle", v, "a circle of radius 0.3 m");
}

}  // namespace hinfcon::cli::reproduce
