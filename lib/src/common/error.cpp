#include "hinfcon/common/error.h"

#include <cstdio>

namespace hinfcon {

std::string format_vector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  char buf[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    s += (i ? ", " : "");
    s += buf;
  }
  return s + "]";
}

void check_size(const char* what, long expected, long got) {
  if (expected != got)
    throw ConfigError(std::string(what) + ": expected " + std::to_string(expected) + ", got " +
                      std::to_string(got));
}

}  // namespace hinfcon
