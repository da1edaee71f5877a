// hinfcon simulate: one closed-loop run of a scenario; writes trajectory.csv and summary.json.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/trajectory_io.h"
#include "run_summary.h"

namespace hinfcon::cli {

namespace {

struct SimulateArgs {
  std::string scenario = "planar2-wall";
  std::string controller = "computed-torque";
  std::string out = "out/simulate";
  double T = 0.0;
  std::string method = "adams";
};

void run_simulate(const SimulateArgs& a) {
  const Scenario sc = load_scenario(a.scenario);
  ScenarioSetup setup = build_setup(sc);
  if (a.T > 0.0) setup.options.T = a.T;
  setup.options.method = a.method;
  std::unique_ptr<ClosedLoopLaw> law;
  if (a.controller == "computed-torque") {
    const ControllerSpec& c = sc.controller;
    law = std::make_unique<ComputedTorque>(setup.robot, setup.desired, setup.partition,
                                           ComputedTorqueGains{c.ct_kp, c.ct_kd, c.ct_kf});
  } else {
    throw ConfigError("--controller: unknown controller '" + a.controller +
                      "' (known: computed-torque)");
  }
  ensure_directory(a.out);
  Simulator sim(setup.plant(), *law, setup.options);
  const Trajectory traj = sim.run(setup.q0, setup.qd0);
  nlohmann::json summary = run_summary(sc, setup, *law, traj);
  write_file_atomic(a.out + "/trajectory.csv", trajectory_csv(traj));
  write_file_atomic(a.out + "/summary.json", summary.dump(2) + "\n");
  std::printf("%s", summary_text(summary).c_str());
  if (traj.stopped_early)
    throw NumericalError(traj.stop_message + " (partial results written to " + a.out + ")",
                         traj.stop_time, "see summary.json", "");
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate one closed-loop run of a scenario and write DIR/trajectory.csv (every signal, one "
      "column each) and DIR/summary.json (settings, solver statistics, metrics).");
  cmd->add_option("--scenario", args->scenario,
                  "Built-in scenario name (planar2-wall, planar2-wall-vertical) or a TOML file")
      ->capture_default_str();
  cmd->add_option("--controller", args->controller, "Controller: computed-torque")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output directory (created if missing)")
      ->capture_default_str();
  cmd->add_option("--T", args->T, "Horizon in s (default: the scenario's numerics.T)");
  cmd->add_option("--method", args->method,
                  "Integrator: adams (CVODES Adams, fixed-point) or bdf (CVODES BDF, Newton)")
      ->capture_default_str()
      ->check(CLI::IsMember({"adams", "bdf"}));
  cmd->callback([args]() { run_simulate(*args); });
}

}  // namespace hinfcon::cli
