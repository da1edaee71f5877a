// hinfcon check: checks of the paper's assumptions before trusting a controller.
//   check conditions: Theorem 1's conditions 1)–3) on the scenario's constraint manifold (or on a
//   constraint typed with --constraint), and along the scenario's desired path; writes
//   DIR/conditions.json and DIR/conditions.svg and prints a summary. For n = 2 joints and m = 1
//   constraint the manifold is a curve, traced exactly (manifold_trace.h); for any other (n, m) it
//   is covered by Halton samples of theta1 with theta2 continued by Newton (sampled_conditions.h).
//   Condition 3 is checked over the set the scenario's law keeps Φ̂1 in (conditions_options).
// register_check creates the `check` command; further checks attach their own subcommands to
// app.get_subcommand("check") from a register function called after it.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/analysis/conditions/report.h"
#include "hinfcon/analysis/conditions/sampled_conditions.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"
#include "hinfcon/analysis/figure.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

namespace hinfcon::cli {

namespace {

struct ConditionsArgs {
  std::string scenario = "planar2-wall";
  std::string constraint;
  std::string region;
  std::string theta1;
  int samples = 2000;
  std::string out = "out/check-conditions";
};

std::string command_line(const ConditionsArgs& a, bool sampled) {
  std::string c = "hinfcon check conditions --scenario '" + a.scenario + "'";
  if (!a.constraint.empty()) c += " --constraint '" + a.constraint + "'";
  if (!a.region.empty()) c += " --region '" + a.region + "'";
  if (!a.theta1.empty()) c += " --theta1 '" + a.theta1 + "'";
  if (sampled) c += " --samples " + std::to_string(a.samples);
  return c + " --out '" + a.out + "'";
}

// "1,2" (1-based joints of θ¹) into the partition whose θ² is the other m joints.
Partition parse_theta1(const std::string& text, int n, int m) {
  Partition P;
  std::vector<bool> picked(n, false);
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma == std::string::npos ? comma : comma - begin);
    char* end = nullptr;
    const long k = std::strtol(item.c_str(), &end, 10);
    if (item.find_first_not_of(" ") == std::string::npos || *end != '\0' || k < 1 || k > n ||
        picked[k - 1])
      throw ConfigError("--theta1 '" + text + "': '" + item + "' is not a new joint number 1.." +
                        std::to_string(n));
    picked[k - 1] = true;
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  for (int k = 0; k < n; ++k) (picked[k] ? P.independent : P.dependent).push_back(k);
  if (static_cast<int>(P.independent.size()) != n - m)
    throw ConfigError("--theta1 '" + text + "': expected " + std::to_string(n - m) +
                      " independent joint(s) for n = " + std::to_string(n) + ", m = " +
                      std::to_string(m) + ", got " + std::to_string(P.independent.size()));
  return P;
}

void run_conditions(const ConditionsArgs& a, const CLI::App& cmd) {
  using namespace hinfcon::conditions;
  const auto refuse_blank = [&](const char* option, const std::string& text) {
    if (cmd.count(option) > 0 && text.find_first_not_of(" \t") == std::string::npos)
      throw ConfigError(std::string(option) + ": empty; give one or leave the option out");
  };
  refuse_blank("--constraint", a.constraint);
  refuse_blank("--region", a.region);
  const Scenario sc = load_scenario(a.scenario);
  const ScenarioSetup setup = build_setup(sc);
  print_robot_warnings(*setup.robot);
  ConditionsProvenance from;
  from.scenario = sc.name;
  from.scenario_source = sc.source;
  from.scenario_hash = sc.hash();
  from.parameter_names = setup.robot->parameter_names();
  std::shared_ptr<const Constraint> constraint = setup.constraint;
  from.constraint_source = "scenario";
  if (!a.constraint.empty()) {
    const auto e = make_expression_constraint(a.constraint, *setup.robot);
    from.constraint_source = "--constraint";
    from.psi = e->psi_text();
    from.jacobian = e->jacobian_text();
    constraint = e;
  }
  from.constraint = constraint->describe();
  const int n = constraint->dof(), m = constraint->num_constraints();
  const bool traced = n == 2 && m == 1;  // a curve in the plane: the exact tracer
  if (traced && cmd.count("--samples") > 0)
    throw ConfigError("--samples: the manifold of n = 2 joints and m = 1 constraint is traced, not "
                      "sampled; leave --samples out");
  from.command = command_line(a, !traced);
  const auto seed = [&]() {  // the scenario's start, or the nearest point of this constraint
    VecC psi;
    MatCN J;
    constraint->value_and_jacobian(setup.q0, psi, J);
    return psi.lpNorm<Eigen::Infinity>() <= 1e-9 ? setup.q0 : project_onto(*constraint, setup.q0);
  };
  ConditionsOptions o = conditions_options(sc, setup);
  if (!a.theta1.empty()) {
    o.partition = parse_theta1(a.theta1, n, m);
  } else if (static_cast<int>(o.partition.dependent.size()) != m) {
    VecC psi;
    MatCN J;
    constraint->value_and_jacobian(seed(), psi, J);
    o.partition = best_partition(J);  // the scenario's does not fit this m
  }
  OutputDir out(a.out, "check-conditions");  // before the work, so that a bad --out fails fast

  std::string summary;
  if (traced) {
    TraceOptions trace_options;
    trace_options.region.joint = o.partition.independent.front();  // a full turn of θ¹
    if (!a.region.empty()) trace_options.region = parse_region(a.region, n);
    ConditionsReport report =
        check_conditions(*setup.robot, *constraint, trace_manifold(*constraint, trace_options), o);
    report.path = check_desired_path(*setup.robot, *constraint, *setup.desired, sc.numerics.T, o);
    write_file_atomic(out.file("conditions.json"), conditions_json(report, from));
    write_conditions_figure(report, from, out.file("conditions.svg"));
    summary = conditions_summary(report, from);
  } else {
    SampleOptions so;
    so.partition = o.partition;
    so.samples = a.samples;
    so.singular_tol = o.singular_tol;
    if (!a.region.empty()) {
      std::size_t begin = 0;
      while (true) {  // JOINT=LOWER:UPPER[,JOINT=LOWER:UPPER...]
        const std::size_t comma = a.region.find(',', begin);
        so.box.push_back(parse_region(a.region.substr(begin, comma - begin), n));
        if (comma == std::string::npos) break;
        begin = comma + 1;
      }
    }
    const SampledConditionsReport report = check_sampled_conditions(
        *setup.robot, *constraint, sample_manifold(*constraint, seed(), so), o, so.minimisations);
    const SampledPath path =
        check_sampled_path(*setup.robot, *constraint, *setup.desired, sc.numerics.T, o);
    write_file_atomic(out.file("conditions.json"), sampled_conditions_json(report, path, from));
    figure::render(out.file("conditions.svg"),
                   figure::terminal_for(out.file("conditions.svg"), 1000, 800),
                   sampled_conditions_figure_script(report, path, from));
    summary = sampled_conditions_summary(report, path, from);
  }
  out.commit();
  std::printf("%swrote %s/conditions.json and %s/conditions.svg\n", summary.c_str(),
              a.out.c_str(), a.out.c_str());
}

}  // namespace

void register_check(CLI::App& app) {
  CLI::App* check = app.add_subcommand(
      "check", "Check the paper's assumptions on a scenario before trusting a controller.");
  check->require_subcommand(1);

  auto args = std::make_shared<ConditionsArgs>();
  CLI::App* cmd = check->add_subcommand(
      "conditions",
      "Cover the constraint manifold Psi = 0 and check Theorem 1's conditions 1)-3) on it and "
      "along the desired path; writes DIR/conditions.json and DIR/conditions.svg. n = 2 joints, "
      "m = 1 constraint: the manifold curve is traced exactly over a region of joint space. Any "
      "other (n, m): Halton points of theta1 in a box, theta2 solved by Newton continued from the "
      "nearest solved sample (one branch; a point no continuation reaches is counted as "
      "unreached), the singular set of J2 located by minimising sigma_min(J2) over the manifold, "
      "and condition 3 minimised over the set the law keeps Phi1^ in: the whole Phi1 box, or with "
      "controller.phi1_projection = \"consistent\" the physically consistent set (certified "
      "for serial chains, and sampled over point masses).");
  add_scenario_option(*cmd, args->scenario);
  cmd->add_option("--constraint", args->constraint,
                  "Constraint Psi as an expression in the joint angles q1..qn (or theta1..thetan) "
                  "and the tool point's x, y (planar2) or x, y, z (serial chains: the chain's "
                  "forward kinematics), e.g. 'x - 1.2' or '(x - 0.8)^2 + y^2 - 0.25'; m > 1 "
                  "equations separated by ';' in one option, e.g. 'x - 1.5; y - 0.3' (default: "
                  "the scenario's own constraint)");
  cmd->add_option("--region", args->region,
                  "n = 2, m = 1: the joint interval to trace, JOINT=LOWER:UPPER, e.g. "
                  "q1=-pi/2:pi/2 (default: a full turn of theta1). Otherwise the box of theta1 "
                  "that is sampled, one JOINT=LOWER:UPPER per independent joint separated by ',', "
                  "e.g. 'q1=-1:1,q2=0:pi' (default: [-pi, pi] for each; scenarios hold no joint "
                  "limits)");
  cmd->add_option("--theta1", args->theta1,
                  "The independent joints theta1 of the partition (1-based, separated by ','), "
                  "e.g. '1,2' (default: the scenario's partition when it has n - m joints, else "
                  "the best-conditioned J2 at the seed: the scenario's start, or the nearest "
                  "point of the constraint)");
  cmd->add_option("--samples", args->samples,
                  "Halton points of theta1 when the manifold is sampled (not n = 2, m = 1); "
                  "default 2000")
      ->check(CLI::Range(1, 1000000));
  add_out_option(*cmd, args->out);
  cmd->callback([args, cmd]() { run_conditions(*args, *cmd); });
}

}  // namespace hinfcon::cli
