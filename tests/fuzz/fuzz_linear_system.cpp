// libFuzzer target: the linear-system reader (TOML text → validated LinearSystem,
// analysis/src/gain/linear_system.cpp) of `hinfcon hinf-norm` and `worst-case --linear`.
// Contract: a system or a ConfigError, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hinfcon/analysis/gain/linear_system.h"
#include "hinfcon/common/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)hinfcon::gain::parse_linear_system(text, "fuzz.toml");
  } catch (const hinfcon::ConfigError&) {
  }
  return 0;
}
