#pragma once
// Helpers shared by the conditions sources (not installed).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/scenario/desired.h"

namespace hinfcon::conditions::detail {

inline constexpr double kTwoPi = 6.283185307179586;

// A user's text as messages quote it: in full up to 60 characters, else its start and its
// length, so that an error stays one readable line.
inline std::string quoted(const std::string& text) {
  if (text.size() <= 60) return "'" + text + "'";
  return "'" + text.substr(0, 40) + "...' (" + std::to_string(text.size()) + " characters)";
}

// Six significant digits, for messages and summaries.
inline std::string g6(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// The minimum of f on [a, b] (f unimodal there) by golden-section search: the bracket shrinks by
// 1/φ per evaluation of f while b − a > tolerance(b) (b the current upper end). Returns the best
// point, with f's value there in `value`.
template <class F, class Tolerance>
double golden_section_minimum(const F& f, double a, double b, const Tolerance& tolerance,
                              double& value) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = f(x1), f2 = f(x2);
  while (b - a > tolerance(b)) {
    if (f1 <= f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = f(x2);
    }
  }
  value = std::min(f1, f2);
  return f1 <= f2 ? x1 : x2;
}

// θ_d(t) of a desired trajectory.
inline Vec desired_theta(const DesiredTrajectory& desired, double t) {
  DesiredState d;
  desired.evaluate(t, d);
  return d.theta;
}

// The desired path's samples: max(2001, 200 T + 1) times on [0, T].
inline int path_samples(double T) { return std::max(2001, static_cast<int>(std::ceil(200.0 * T)) + 1); }

// The minimum of f(t) on the grid t_k = k dt of [0, T], sampled at t_i with value `value`,
// refined by golden-section search on [t_(i-1), t_(i+1)]: `t_at` becomes t_i, or the refined point
// where f is lower there (`value` updated).
template <class F>
void refine_on_grid(const F& f, int i, double dt, double T, double& value, double& t_at) {
  t_at = i * dt;
  double v;
  const double t = golden_section_minimum(
      f, std::max(0.0, (i - 1) * dt), std::min(T, (i + 1) * dt),
      [](double b) { return 1e-12 * (1.0 + std::abs(b)); }, v);
  if (v < value) {
    value = v;
    t_at = t;
  }
}

}  // namespace hinfcon::conditions::detail
