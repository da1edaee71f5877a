// libFuzzer target: the identification-data readers of `hinfcon fit` (CSV text → samples,
// analysis/src/fit/data.cpp), the dead-zone and the backlash format on the same text.
// Contract: samples or a ConfigError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hinfcon/analysis/fit/data.h"
#include "hinfcon/common/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)hinfcon::fit::parse_deadzone_csv(text, "fuzz.csv");
  } catch (const hinfcon::ConfigError&) {
  }
  try {
    (void)hinfcon::fit::parse_backlash_csv(text, "fuzz.csv");
  } catch (const hinfcon::ConfigError&) {
  }
  return 0;
}
