#include "hinfcon/common/error.h"

#include <charconv>
#include <cstdio>

namespace hinfcon {

std::string format_number(double x) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

std::string format_approx(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string format_vector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    s += (i ? ", " : "");
    s += format_number(v[i]);
  }
  return s + "]";
}

void check_size(const char* what, long expected, long got) {
  if (expected != got)
    throw ConfigError(std::string(what) + ": expected " + std::to_string(expected) + ", got " +
                      std::to_string(got));
}

}  // namespace hinfcon
