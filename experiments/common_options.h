#pragma once
// The options that several subcommands share, each registered with one help text. Each returns
// its option, so a command can add its own check or group.
#include <CLI/CLI.hpp>
#include <string>

#include "hinfcon/common/limits.h"
#include "hinfcon/robot/robot_model.h"
#include "hinfcon/scenario/scenario.h"

namespace hinfcon {
struct Scenario;
}

namespace hinfcon::cli {

// --scenario: a built-in scenario (the names of builtin_scenario_names()) or a TOML file.
CLI::Option* add_scenario_option(CLI::App& cmd, std::string& scenario);
// --controller: the computed-torque baseline or any law of the paper (checked).
CLI::Option* add_controller_option(CLI::App& cmd, std::string& controller);
// --controller: an H-infinity law, hinf1 (96) or hinf2 (107) (not checked here).
CLI::Option* add_hinf_controller_option(CLI::App& cmd, std::string& controller);
// --actuator: the plant's actuator, ideal, deadzone or backlash (not checked here).
CLI::Option* add_actuator_option(CLI::App& cmd, std::string& actuator);
// A validator from a range of common/limits.h: the option's text must be a number in it. The
// command line, the scenario reader and the API boundaries share the ranges.
CLI::Validator in_range(const ValueRange& r);
// --T: the horizon in s, within limits::kHorizon; the option's count() tells whether it was given
// (otherwise the scenario's numerics.T).
CLI::Option* add_horizon_option(CLI::App& cmd, double& T);

// --method: the integrator (adams, bdf, dopri5, verner6), replacing the scenario's
// numerics.method; empty (not given): the scenario's, else the time mode's default.
CLI::Option* add_method_option(CLI::App& cmd, std::string& method);
// The scenario with --method applied when it was given.
void apply_method_option(const std::string& method, Scenario& sc);
// An option given where it has no effect is an error, not a warning: a run that silently ignores
// what was typed (--Ts in the continuous mode) would be read as a run with it. Throws
// ConfigError("<option>: only used <when>") when `option` was given and `used` is false.
void refuse_unused(const CLI::App& cmd, const std::string& option, bool used,
                   const std::string& when);
// The number of worker threads by default: the hardware's, within limits::kThreads.
int default_threads();
// --out: the output directory, created if missing.
CLI::Option* add_out_option(CLI::App& cmd, std::string& out);
// --disturbance: exogenous channels replacing the scenario's [disturbance]; the option's count()
// tells whether it was given.
CLI::Option* add_disturbance_option(CLI::App& cmd, std::string& disturbance);

// The robot's warnings (RobotModel::warnings: massless or physically inconsistent links), one line
// each on stderr, "warning: <text>".
void print_robot_warnings(const RobotModel& robot);
// The same for the robot of a scenario (built from its [robot] only), for the commands that build
// the closed loop inside an analysis (gain, worst-case, campaign).
void print_robot_warnings(const Scenario& sc);

}  // namespace hinfcon::cli
