#pragma once
// Helpers shared by the conditions sources (not installed).
#include <cstdio>
#include <cstdlib>
#include <string>

namespace hinfcon::conditions::detail {

inline constexpr double kTwoPi = 6.283185307179586;

// Shortest text that reads back as the same double.
inline std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  std::string s = buf;
  for (int p = 1; p < 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, x);
    if (std::strtod(buf, nullptr) == x) return buf;
  }
  return s;
}

// Six significant digits, for messages and summaries.
inline std::string g6(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

}  // namespace hinfcon::conditions::detail
