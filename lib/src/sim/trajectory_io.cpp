#include "hinfcon/sim/trajectory_io.h"

#include <charconv>

#include <cstdio>

namespace hinfcon {

std::string trajectory_csv(const Trajectory& traj) {
  std::string s;
  s.reserve(traj.rows.size() * traj.names().size() * 24 + 1024);
  for (size_t i = 0; i < traj.names().size(); ++i) s += (i ? "," : "") + traj.names()[i];
  s += '\n';
  // The shortest text that reads back to the same double (std::to_chars, round-trip exact like
  // %.17g, and without printf's format parsing: the writer was half of `hinfcon simulate`'s
  // instructions, 492 M of 1.03 G for the 20 s reference run, callgrind).
  char buf[40];
  for (const auto& row : traj.rows) {
    for (size_t i = 0; i < row.size(); ++i) {
      if (i) s += ',';
      const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, row[i]);
      s.append(buf, r.ptr);
    }
    s += '\n';
  }
  return s;
}

}  // namespace hinfcon
