#pragma once
#include <string>

#include "hinfcon/sim/simulator.h"

namespace hinfcon {

// CSV: a header row with the column names, one row per sample, %.17g.
std::string trajectory_csv(const Trajectory& traj);

}  // namespace hinfcon
