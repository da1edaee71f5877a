#pragma once
// Helpers shared by the actuator sources (not part of the public interface).
#include <Eigen/Core>
#include <cstdio>
#include <string>

#include "hinfcon/actuator/projection.h"

namespace hinfcon::detail {

// A number with full precision, for messages ("got 0.10000000000000001").
inline std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The Φ̂2 box (68) of `joints` joints, each joint's block [lower, upper] repeated; `slope_lower`
// is the lower bound of the slope range, which must be strictly positive (65). Throws
// ConfigError naming `where`.
Box per_joint_box(const char* where, int joints, double slope_lower,
                  const Eigen::Ref<const Eigen::VectorXd>& lower,
                  const Eigen::Ref<const Eigen::VectorXd>& upper);

}  // namespace hinfcon::detail
