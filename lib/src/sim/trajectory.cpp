#include <algorithm>
#include <cmath>
#include <limits>

#include "hinfcon/common/error.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon {

int Trajectory::column(const std::string& name) const {
  Signal s;
  int k = 0;
  if (!columns.find(name, s, k)) throw ConfigError("trajectory has no column '" + name + "'");
  return columns.index(s, k);
}

std::vector<double> Trajectory::series(Signal s, int k) const {
  const int c = column(s, k);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[c]);
  return out;
}

std::vector<double> Trajectory::series(const std::string& name) const {
  const int c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[c]);
  return out;
}

double Trajectory::max_abs(Signal s, int k) const {
  const int c = column(s, k);
  double m = 0.0;
  for (const auto& r : rows) m = std::max(m, std::abs(r[c]));
  return m;
}

double Trajectory::max_abs(const std::string& name) const {
  const int c = column(name);
  double m = 0.0;
  for (const auto& r : rows) m = std::max(m, std::abs(r[c]));
  return m;
}

double Trajectory::max(Signal s) const {
  double m = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < columns.size(s); ++k) {
    const int c = column(s, k);
    for (const auto& r : rows) m = std::max(m, r[c]);
  }
  return m;
}

}  // namespace hinfcon
