#pragma once
// The options that several subcommands share, each registered with one help text. Each returns
// its option, so a command can add its own check or group.
#include <CLI/CLI.hpp>
#include <string>

namespace hinfcon::cli {

// --scenario: a built-in scenario (the names of builtin_scenario_names()) or a TOML file.
CLI::Option* add_scenario_option(CLI::App& cmd, std::string& scenario);
// --controller: the computed-torque baseline or any law of the paper (checked).
CLI::Option* add_controller_option(CLI::App& cmd, std::string& controller);
// --controller: an H-infinity law, hinf1 (96) or hinf2 (107) (not checked here).
CLI::Option* add_hinf_controller_option(CLI::App& cmd, std::string& controller);
// --actuator: the plant's actuator, ideal, deadzone or backlash (not checked here).
CLI::Option* add_actuator_option(CLI::App& cmd, std::string& actuator);
// --T: the horizon in s; 0 (not given) keeps the scenario's numerics.T.
CLI::Option* add_horizon_option(CLI::App& cmd, double& T);
// --out: the output directory, created if missing.
CLI::Option* add_out_option(CLI::App& cmd, std::string& out);
// --disturbance: exogenous channels replacing the scenario's [disturbance]; the option's count()
// tells whether it was given.
CLI::Option* add_disturbance_option(CLI::App& cmd, std::string& disturbance);

}  // namespace hinfcon::cli
