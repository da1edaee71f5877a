#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the root app here.
// A subcommand's callback throws hinfcon::ConfigError / NumericalError on failure; main() turns
// them into one line on stderr and a non-zero exit.
#include <CLI/CLI.hpp>
#include <stdexcept>

namespace hinfcon::cli {

// A check whose evidence proves nothing (check hji: no state checked, residuals not finite): its
// verdict is "invalid", written to its result, and the command exits with 3.
class InvalidVerdict : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void register_simulate(CLI::App& app);
void register_worstcase(CLI::App& app);
void register_hinf_norm(CLI::App& app);
void register_bench(CLI::App& app);
void register_fit(CLI::App& app);
void register_check(CLI::App& app);
void register_reproduce(CLI::App& app);
void register_check_hji(CLI::App& app);  // after register_check
void register_gain(CLI::App& app);
void register_inspect(CLI::App& app);
void register_campaign(CLI::App& app);

}  // namespace hinfcon::cli
