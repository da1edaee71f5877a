// hinfcon: verification and analysis suite for nonlinear adaptive H∞ control of constrained
// manipulators with input nonlinearity.
#include <cstdio>
#include <exception>

#include "commands.h"
#include "hinfcon/common/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "hinfcon " HINFCON_VERSION
      " - verify the adaptive H-infinity force/position controllers of \"Nonlinear Adaptive "
      "H-infinity Control of Constrained Robotic Manipulators with Input Nonlinearity\"."};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print help for every subcommand");
  hinfcon::cli::register_simulate(app);
  hinfcon::cli::register_worstcase(app);
  hinfcon::cli::register_hinf_norm(app);
  hinfcon::cli::register_bench(app);
  hinfcon::cli::register_fit(app);
  hinfcon::cli::register_check(app);
  hinfcon::cli::register_reproduce(app);
  hinfcon::cli::register_check_hji(app);
  hinfcon::cli::register_gain(app);
  hinfcon::cli::register_campaign(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const hinfcon::ConfigError& e) {
    std::fprintf(stderr, "hinfcon: error: %s\n", e.what());
    return 2;
  } catch (const hinfcon::NumericalError& e) {
    std::fprintf(stderr, "hinfcon: numerical failure: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hinfcon: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
