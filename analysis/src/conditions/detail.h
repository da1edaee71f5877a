#pragma once
// Helpers shared by the conditions sources (not installed).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hinfcon/common/error.h"

namespace hinfcon::conditions::detail {

inline constexpr double kTwoPi = 6.283185307179586;

// Six significant digits, for messages and summaries.
inline std::string g6(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

}  // namespace hinfcon::conditions::detail
