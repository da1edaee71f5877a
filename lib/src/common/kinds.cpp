#include "hinfcon/common/kinds.h"

#include "hinfcon/common/error.h"

namespace hinfcon {

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& x : names) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void throw_unknown_kind(const std::string& where, const char* what, const std::string& name,
                        const std::vector<std::string>& known) {
  throw ConfigError(where + ": unknown " + what + " '" + name + "' (known: " + join_names(known) +
                    ")");
}

}  // namespace hinfcon
