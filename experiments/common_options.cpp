#include "common_options.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "hinfcon/common/error.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/integrator.h"

namespace hinfcon::cli {

CLI::Option* add_scenario_option(CLI::App& cmd, std::string& scenario) {
  return cmd
      .add_option("--scenario", scenario,
                  "Built-in scenario name (" + join_names(builtin_scenario_names()) +
                      ") or a TOML file")
      ->capture_default_str();
}

CLI::Option* add_controller_option(CLI::App& cmd, std::string& controller) {
  return cmd
      .add_option("--controller", controller,
                  "computed-torque (baseline, true model), adaptive (Section III), "
                  "adaptive-inverse (Section V), hinf1 (Section VI), hinf2 (Section VII)")
      ->capture_default_str()
      ->check(CLI::IsMember(names_of<ControllerKind>()));
}

CLI::Option* add_hinf_controller_option(CLI::App& cmd, std::string& controller) {
  return cmd
      .add_option("--controller", controller,
                  "hinf1 (Section VI, (96)) or hinf2 (Section VII, (107))")
      ->capture_default_str();
}

CLI::Option* add_actuator_option(CLI::App& cmd, std::string& actuator) {
  return cmd
      .add_option("--actuator", actuator,
                  "Plant actuator: ideal (tau = u), deadzone (47) or backlash (51), with the "
                  "scenario's true parameters")
      ->capture_default_str();
}

CLI::Validator in_range(const ValueRange& r) {
  const std::string lo = (r.lo_open ? "(" : "[") + format_number(r.lo);
  return CLI::Validator(
      [r](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size())
          return "expected a number, got '" + text + "'";
        return range_problem(r, x);
      },
      lo + ", " + format_number(r.hi) + "]");
}

CLI::Option* add_horizon_option(CLI::App& cmd, double& T) {
  return cmd.add_option("--T", T, "Horizon in s (default: the scenario's numerics.T)")
      ->check(in_range(limits::kHorizon));
}

CLI::Option* add_method_option(CLI::App& cmd, std::string& method) {
  return cmd
      .add_option("--method", method,
                  "Integrator: adams (CVODES Adams-Moulton, fixed-point iteration), bdf (CVODES "
                  "BDF, Newton with a dense solver), dopri5 (ARKODE ERKStep Dormand-Prince "
                  "5(4)) or verner6 (ARKODE ERKStep Verner 6(5)); default: the scenario's "
                  "numerics.method, else " + default_integrator_text())
      ->check(CLI::IsMember(names_of<IntegratorMethod>()));
}

void apply_method_option(const std::string& method, Scenario& sc) {
  if (!method.empty()) sc.numerics.method = parse_kind<IntegratorMethod>(method, "--method");
}

void refuse_unused(const CLI::App& cmd, const std::string& option, bool used,
                   const std::string& when) {
  if (!used && cmd.count(option) > 0) throw ConfigError(option + ": only used " + when);
}

int default_threads() {
  const double hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(hw, limits::kThreads.lo, limits::kThreads.hi));
}

CLI::Option* add_out_option(CLI::App& cmd, std::string& out) {
  return cmd.add_option("--out", out, "Output directory (created if missing)")
      ->capture_default_str();
}

CLI::Option* add_disturbance_option(CLI::App& cmd, std::string& disturbance) {
  return cmd.add_option(
      "--disturbance", disturbance,
      "Exogenous disturbance channels, replacing the scenario's [disturbance]: 'none' or terms "
      "CHANNEL INDEX:KIND(ARGS) joined by ';', channels torque (N m, added to tau), force (N, "
      "error of the measured lambda), velocity (rad/s, error of the measured theta_dot); kinds "
      "const(a), sine(a,f_Hz[,phase]), step(a,t), pulse(a,t0,t1), pwc(t0,t1,v1,...), "
      "fourier(t0,t1,h0,c1,...). Example: 'torque1:sine(0.5,1);force1:step(2,5)'");
}

void print_robot_warnings(const RobotModel& robot) {
  for (const std::string& w : robot.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void print_robot_warnings(const Scenario& sc) { print_robot_warnings(*build_robot(sc.robot)); }

}  // namespace hinfcon::cli
