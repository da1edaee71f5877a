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
  double T = 0.0;
  std::string method = "adams";
  std::string disturbance;  // empty: the scenario's [disturbance]
  CLI::Option* disturbance_option = nullptr;
  std::string mode;               // empty: the scenario's numerics.mode
  double Ts = 0.0;                // 0: the scenario's numerics.Ts
  double sensor_bandwidth = 0.0;  // 0: the scenario's numerics.sensor_bandwidth
  std::string sample_force;       // empty: the scenario's numerics.sample_force
  bool Ts_given = false, bandwidth_given = false;
};

void run_simulate(const SimulateArgs& a) {
  Scenario sc = load_scenario(a.scenario);
  if (!a.mode.empty()) sc.numerics.mode = parse_kind<TimeModeKind>(a.mode, "--mode");
  if (!a.sample_force.empty()) sc.numerics.sample_force = parse_kind<SampleForce>(a.sample_force, "--sample-force");
  if (a.Ts_given) {
    if (!(a.Ts > 0.0)) throw ConfigError("--Ts: the controller period must be positive, got " +
                                         std::to_string(a.Ts) + " s");
    sc.numerics.Ts = a.Ts;
  }
  if (a.bandwidth_given) {
    if (!(a.sensor_bandwidth > 0.0))
      throw ConfigError("--sensor-bandwidth: must be positive, got " +
                        std::to_string(a.sensor_bandwidth) + " rad/s");
    sc.numerics.sensor_bandwidth = a.sensor_bandwidth;
  }
  ScenarioSetup setup = build_setup(sc);
  if (a.T > 0.0) setup.options.T = a.T;
  setup.options.method = parse_kind<IntegratorMethod>(a.method, "--method");
  setup.options.root_count_every = a.root_count_every;
  const DisturbanceSpec dist = a.disturbance_option->count() > 0
                                   ? parse_disturbance_spec(a.disturbance)
                                   : sc.disturbance;
  const ClosedLoopSpec loop = make_closed_loop(
      sc, setup,
      ControllerRequest{a.controller, a.actuator, a.allow_violation, make_exogenous(dist, setup)});
  ensure_directory(a.out);
  Simulator sim(loop, setup.options);
  const Trajectory traj = sim.run(setup.q0, setup.qd0);
  nlohmann::json summary = run_summary(sc, setup, *loop.law, traj);
  summary["actuator"] = a.actuator;
  summary["allow_violation"] = a.allow_violation;
  summary["disturbance"] = dist.spec();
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
  cmd->add_option_function<double>(
         "--Ts",
         [args](double v) {
           args->Ts = v;
           args->Ts_given = true;
         },
         "Controller period in s for --mode sampled (default: numerics.Ts, 1e-3)")
      ->type_name("SECONDS");
  cmd->add_option("--sample-force", args->sample_force,
                  "Sampled mode: the force a sample measures, solved (the loop is solved at the "
                  "sample: sample-and-hold of the continuous law) or held (the force under the "
                  "previously held input: the causal loop, divergent with rigid contact); "
                  "default: numerics.sample_force (solved)")
      ->check(CLI::IsMember({"solved", "held"}));
  cmd->add_option_function<double>(
         "--sensor-bandwidth",
         [args](double v) {
           args->sensor_bandwidth = v;
           args->bandwidth_given = true;
         },
         "Force-sensor bandwidth omega_s in rad/s for --mode sensor (default: "
         "numerics.sensor_bandwidth, 2 pi 100)")
      ->type_name("RAD_PER_S");
  cmd->add_option("--method", args->method,
                  "Integrator: adams (CVODES Adams, fixed-point) or bdf (CVODES BDF, Newton)")
      ->capture_default_str()
      ->check(CLI::IsMember({"adams", "bdf"}));
  args->disturbance_option = add_disturbance_option(*cmd, args->disturbance);
  cmd->callback([args]() { run_simulate(*args); });
}

}  // namespace hinfcon::cli
