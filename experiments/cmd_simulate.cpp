// hinfcon simulate: one closed-loop run of a scenario; writes trajectory.csv and summary.json.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/io.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/trajectory_io.h"
#include "progress.h"
#include "run_summary.h"

namespace hinfcon::cli {

namespace {

struct SimulateArgs {
  std::string scenario = "planar2-wall";
  std::string controller = "hinf2";
  std::string actuator = "deadzone";
  bool allow_violation = false;
  int root_count_every = 10;
  std::string out = "out/simulate";
  double T = 0.0;  // used when --T was given
  std::string method;        // empty: the scenario's numerics.method or the mode's default
  std::string disturbance;  // empty: the scenario's [disturbance]
  std::string mode;               // empty: the scenario's numerics.mode
  double Ts = 0.0;                // used when --Ts was given
  double sensor_bandwidth = 0.0;  // used when --sensor-bandwidth was given
  std::string sample_force;       // empty: the scenario's numerics.sample_force
};

// The scenario with the time-mode options applied; an option of another mode is refused.
Scenario scenario_with_mode(const SimulateArgs& a, const CLI::App& cmd) {
  Scenario sc = load_scenario(a.scenario);
  if (!a.mode.empty()) sc.numerics.mode = parse_kind<TimeModeKind>(a.mode, "--mode");
  apply_method_option(a.method, sc);
  const std::string mode = std::string("(the mode is ") + name_of(sc.numerics.mode) + ")";
  const bool sampled = sc.numerics.mode == TimeModeKind::kSampled;
  refuse_unused(cmd, "--Ts", sampled, "with --mode sampled " + mode);
  refuse_unused(cmd, "--sample-force", sampled, "with --mode sampled " + mode);
  refuse_unused(cmd, "--sensor-bandwidth", sc.numerics.mode == TimeModeKind::kSensor,
                "with --mode sensor " + mode);
  if (!a.sample_force.empty())
    sc.numerics.sample_force = parse_kind<SampleForce>(a.sample_force, "--sample-force");
  if (cmd.count("--Ts") > 0) sc.numerics.Ts = a.Ts;
  if (cmd.count("--sensor-bandwidth") > 0) sc.numerics.sensor_bandwidth = a.sensor_bandwidth;
  return sc;
}

void run_simulate(const SimulateArgs& a, const CLI::App& cmd) {
  const Scenario sc = scenario_with_mode(a, cmd);
  ScenarioSetup setup = build_setup(sc);
  print_robot_warnings(*setup.robot);
  if (cmd.count("--T") > 0) {
    setup.options.T = a.T;
    const std::string samples = samples_problem(a.T, setup.options.output_rate);
    if (!samples.empty()) throw ConfigError("--T: " + samples);
  }
  const std::string controller_samples = controller_samples_problem(setup.options.T, sc.numerics.Ts);
  if (sc.numerics.mode == TimeModeKind::kSampled && !controller_samples.empty())
    throw ConfigError((cmd.count("--Ts") > 0 ? "--Ts: " : "--T: ") + controller_samples);
  setup.options.root_count_every = a.root_count_every;
  const DisturbanceSpec dist =
      cmd.count("--disturbance") > 0 ? parse_disturbance_spec(a.disturbance) : sc.disturbance;
  const ClosedLoopSpec loop = make_closed_loop(
      sc, setup,
      ControllerRequest{a.controller, a.actuator, a.allow_violation, make_exogenous(dist, setup)});
  OutputDir out(a.out, "simulate");
  Progress progress("hinfcon simulate", setup.options.T - setup.options.t0, "s simulated");
  setup.options.on_sample = [&](double t) { progress.update(t - setup.options.t0); };
  Simulator sim(loop, setup.options);
  const Trajectory traj = sim.run(setup.q0, setup.qd0);
  nlohmann::json summary = run_summary(sc, setup, *loop.law, traj);
  summary["actuator"] = a.actuator;
  summary["allow_violation"] = a.allow_violation;
  summary["disturbance"] = dist.spec();
  write_file_atomic(out.file("trajectory.csv"), trajectory_csv(traj));
  write_file_atomic(out.file("summary.json"), summary.dump(2) + "\n");
  out.commit();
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
  add_scenario_option(*cmd, args->scenario);
  add_controller_option(*cmd, args->controller);
  add_actuator_option(*cmd, args->actuator)->check(CLI::IsMember(actuator_names()));
  cmd->add_option("--root-count-every", args->root_count_every,
                  "Count the roots of the force loop (grid scan, single constraint) at every N-th "
                  "output sample; 0 disables it (the scan is inside the timed integration)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--allow-violation", args->allow_violation,
                "Run hinf1 even when gamma1^2 <= (1 + alpha)/2, i.e. (91) is violated (the run "
                "is marked in summary.json)");
  add_out_option(*cmd, args->out);
  add_horizon_option(*cmd, args->T);
  cmd->add_option("--mode", args->mode,
                  "Time mode: continuous (force loop solved exactly), sampled (period --Ts, "
                  "zero-order hold on u) or sensor (first-order force sensor of bandwidth "
                  "--sensor-bandwidth); default: the scenario's numerics.mode (continuous)")
      ->check(CLI::IsMember({"continuous", "sampled", "sensor"}));
  cmd->add_option("--Ts", args->Ts,
                  "Controller period in s for --mode sampled (default: numerics.Ts, 1e-3)")
      ->type_name("SECONDS")
      ->check(in_range(limits::kControllerPeriod));
  cmd->add_option("--sample-force", args->sample_force,
                  "Sampled mode: the force a sample measures, solved (the loop is solved at the "
                  "sample: sample-and-hold of the continuous law) or held (the force under the "
                  "previously held input: the causal loop, divergent with rigid contact); "
                  "default: numerics.sample_force (solved)")
      ->check(CLI::IsMember({"solved", "held"}));
  cmd->add_option("--sensor-bandwidth", args->sensor_bandwidth,
                  "Force-sensor bandwidth omega_s in rad/s for --mode sensor (default: "
                  "numerics.sensor_bandwidth, 2 pi 100)")
      ->type_name("RAD_PER_S")
      ->check(in_range(limits::kSensorBandwidth));
  add_method_option(*cmd, args->method);
  add_disturbance_option(*cmd, args->disturbance);
  cmd->callback([args, cmd]() { run_simulate(*args, *cmd); });
}

}  // namespace hinfcon::cli
