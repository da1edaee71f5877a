#pragma once
// The interval type of the certified checks (the HJI check, the force loop's global stage):
// Boost.Interval on double with outward rounding of + − × ÷ √ (rounded_arith_std: the FPU's
// directed rounding; translation units that instantiate it are compiled with -frounding-math
// -fno-builtin-sqrt, TOOLCHAIN.md), and cos/sin/exp enclosed by the libm value widened by two ulps
// each way (glibc's cos, sin and exp are accurate to within one ulp, so this encloses the true
// value; Boost's range reduction of cos to monotone pieces is kept; exp is monotone).
//
// Eigen::NumTraits<Interval> below lets the section laws' templates (control/section6_hinf1.h,
// section7_hinf2.h) run on Eigen matrices of intervals. Instantiate Interval arithmetic only in
// translation units compiled with those flags (analysis/src/hji/*.cpp, lib/src/sim/
// loop_enclosure.cpp): code compiled without
// them may be folded or reordered across the rounding-mode changes, and the linker keeps one copy
// of each inline function for the whole program. Other code (the tests) may hold, copy and read
// intervals and call the HJI code that computes them.
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <boost/numeric/interval.hpp>

namespace hinfcon {

struct WidenedTranscRounding : boost::numeric::interval_lib::rounded_arith_std<double> {
  static double down(double y) {
    const double lo = -std::numeric_limits<double>::infinity();
    return std::nextafter(std::nextafter(y, lo), lo);
  }
  static double up(double y) {
    const double hi = std::numeric_limits<double>::infinity();
    return std::nextafter(std::nextafter(y, hi), hi);
  }
  double cos_down(double x) {
    this->to_nearest();
    return std::fmax(-1.0, down(std::cos(x)));
  }
  double cos_up(double x) {
    this->to_nearest();
    return std::fmin(1.0, up(std::cos(x)));
  }
  double exp_down(double x) {
    this->to_nearest();
    return std::fmax(0.0, down(std::exp(x)));
  }
  double exp_up(double x) {
    this->to_nearest();
    return up(std::exp(x));
  }
};

using Interval = boost::numeric::interval<
    double, boost::numeric::interval_lib::policies<
                boost::numeric::interval_lib::save_state<WidenedTranscRounding>,
                boost::numeric::interval_lib::checking_base<double>>>;

}  // namespace hinfcon

namespace Eigen {

// Enough for Eigen's coefficient-wise and lazy-product code paths (no vectorisation, no
// comparisons: Boost.Interval's comparisons throw when the answer is uncertain).
template <>
struct NumTraits<hinfcon::Interval> : NumTraits<double> {
  using Real = hinfcon::Interval;
  using NonInteger = hinfcon::Interval;
  using Nested = hinfcon::Interval;
  using Literal = hinfcon::Interval;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 8,  // an addition is two roundings and a rounding-mode switch
    MulCost = 16
  };
};

}  // namespace Eigen
