#include "hinfcon/sim/trajectory_io.h"

#include <cstdio>

namespace hinfcon {

std::string trajectory_csv(const Trajectory& traj) {
  std::string s;
  s.reserve(traj.rows.size() * traj.names().size() * 24 + 1024);
  for (size_t i = 0; i < traj.names().size(); ++i) s += (i ? "," : "") + traj.names()[i];
  s += '\n';
  char buf[40];
  for (const auto& row : traj.rows) {
    for (size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, i ? ",%.17g" : "%.17g", row[i]);
      s += buf;
    }
    s += '\n';
  }
  return s;
}

}  // namespace hinfcon
