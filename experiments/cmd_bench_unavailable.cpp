// hinfcon bench in a build configured with -DHINFCON_BUILD_BENCHMARKS=OFF: the command is still
// listed, so scripts and the README's command table hold, and says in one line (exit 2) why it
// cannot run.
#include "commands.h"
#include "hinfcon/common/error.h"

namespace hinfcon::cli {

void register_bench(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "bench", "Google Benchmark timings: not in this build (configured with "
               "-DHINFCON_BUILD_BENCHMARKS=OFF)");
  cmd->allow_extras();
  cmd->callback([]() {
    throw ConfigError(
        "bench: this hinfcon was built without benchmarks (-DHINFCON_BUILD_BENCHMARKS=OFF); "
        "reconfigure with -DHINFCON_BUILD_BENCHMARKS=ON and Google Benchmark installed");
  });
}

}  // namespace hinfcon::cli
