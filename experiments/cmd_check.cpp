// hinfcon check: checks of the paper's assumptions before trusting a controller.
//   check conditions: Theorem 1's conditions 1)–3) on the scenario's constraint manifold (or on a
//   constraint typed with --constraint), and along the scenario's desired path; writes
//   DIR/conditions.json and DIR/conditions.svg and prints a summary.
// register_check creates the `check` command; further checks attach their own subcommands to
// app.get_subcommand("check") from a register function called after it.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/analysis/conditions/report.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"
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
  std::string out = "out/check-conditions";
};

std::string command_line(const ConditionsArgs& a) {
  std::string c = "hinfcon check conditions --scenario '" + a.scenario + "'";
  if (!a.constraint.empty()) c += " --constraint '" + a.constraint + "'";
  if (!a.region.empty()) c += " --region '" + a.region + "'";
  return c + " --out '" + a.out + "'";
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
  from.command = command_line(a);
  from.scenario = sc.name;
  from.scenario_source = sc.source;
  from.scenario_hash = sc.hash();
  from.parameter_names = setup.robot->parameter_names();
  std::shared_ptr<const Constraint> constraint = setup.constraint;
  from.constraint_source = "scenario";
  if (!a.constraint.empty()) {
    const auto* arm = dynamic_cast<const Planar2Arm*>(setup.robot.get());
    if (!arm)
      throw ConfigError("--constraint: x and y are defined for the planar2 robot only; robot " +
                        setup.robot->name() + " takes the scenario's constraint");
    const auto e = make_expression_constraint(a.constraint, *arm);
    from.constraint_source = "--constraint";
    from.psi = e->psi_text();
    from.jacobian = e->jacobian_text();
    constraint = e;
  }
  from.constraint = constraint->describe();

  TraceOptions trace_options;
  trace_options.region.joint = setup.partition.independent.front();  // a full turn of θ¹
  if (!a.region.empty()) trace_options.region = parse_region(a.region, constraint->dof());
  OutputDir out(a.out, "check-conditions");  // before the work, so that a bad --out fails fast

  const ConditionsOptions o = conditions_options(sc, setup);
  ConditionsReport report =
      check_conditions(*setup.robot, *constraint, trace_manifold(*constraint, trace_options), o);
  report.path = check_desired_path(*setup.robot, *constraint, *setup.desired, sc.numerics.T, o);

  write_file_atomic(out.file("conditions.json"), conditions_json(report, from));
  write_conditions_figure(report, from, out.file("conditions.svg"));
  out.commit();
  std::printf("%swrote %s/conditions.json and %s/conditions.svg\n",
              conditions_summary(report, from).c_str(), a.out.c_str(), a.out.c_str());
}

}  // namespace

void register_check(CLI::App& app) {
  CLI::App* check = app.add_subcommand(
      "check", "Check the paper's assumptions on a scenario before trusting a controller.");
  check->require_subcommand(1);

  auto args = std::make_shared<ConditionsArgs>();
  CLI::App* cmd = check->add_subcommand(
      "conditions",
      "Trace the constraint manifold Psi = 0 over a region of joint space and check Theorem 1's "
      "conditions 1)-3) on it and along the desired path; writes DIR/conditions.json and "
      "DIR/conditions.svg.");
  add_scenario_option(*cmd, args->scenario);
  cmd->add_option("--constraint", args->constraint,
                  "Constraint Psi as an expression in q1, q2 (or theta1, theta2) and the end "
                  "effector's x, y, e.g. 'x - 1.2' or '(x - 0.8)^2 + y^2 - 0.25' (default: the "
                  "scenario's own constraint)");
  cmd->add_option("--region", args->region,
                  "Joint interval to trace, JOINT=LOWER:UPPER, e.g. q1=-pi/2:pi/2 (default: a full "
                  "turn of theta1)");
  add_out_option(*cmd, args->out);
  cmd->callback([args, cmd]() { run_conditions(*args, *cmd); });
}

}  // namespace hinfcon::cli
