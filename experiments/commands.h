#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the root app here.
// A subcommand's callback throws hinfcon::ConfigError / NumericalError on failure; main() turns
// them into one line on stderr and a non-zero exit.
#include <CLI/CLI.hpp>

namespace hinfcon::cli {

void register_simulate(CLI::App& app);
void register_worstcase(CLI::App& app);
void register_hinf_norm(CLI::App& app);
void register_bench(CLI::App& app);
void register_fit(CLI::App& app);
void register_check(CLI::App& app);
void register_reproduce(CLI::App& app);
void register_check_hji(CLI::App& app);  // after register_check
void register_gain(CLI::App& app);
void register_campaign(CLI::App& app);

}  // namespace hinfcon::cli
