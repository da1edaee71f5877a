#pragma once
// Helpers shared by the actuator sources (not part of the public interface).
#include <Eigen/Core>
#include <cstdio>
#include <string>

#include "hinfcon/actuator/projection.h"
#include "hinfcon/common/error.h"

namespace hinfcon::detail {

// The Φ̂2 box (68) of `joints` joints, each joint's block [lower, upper] repeated; `slope_lower`
// is the lower bound of the slope range, which must be strictly positive (65). Throws
// ConfigError naming `where`.
Box per_joint_box(const char* where, int joints, double slope_lower,
                  const Eigen::Ref<const Eigen::VectorXd>& lower,
                  const Eigen::Ref<const Eigen::VectorXd>& upper);

}  // namespace hinfcon::detail
