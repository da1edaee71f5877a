// libFuzzer target: the scenario reader (TOML text → validated Scenario, lib/src/scenario). Its
// contract: any text gives a Scenario or a ConfigError; anything else (another exception, a
// crash, a leak, undefined behaviour) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/scenario/scenario_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const hinfcon::Scenario s = hinfcon::parse_scenario(text, "fuzz.toml", "fuzz");
    (void)s.hash();
  } catch (const hinfcon::ConfigError&) {
  }
  return 0;
}
