#pragma once
// The interval type of the certified HJI check: Boost.Interval on double with outward rounding of
// + − × ÷ √ (rounded_arith_std: the FPU's directed rounding; translation units that instantiate it
// are compiled with -frounding-math -fno-builtin-sqrt, TOOLCHAIN.md), and cos/sin enclosed by the
// libm value widened by two ulps each way (glibc's cos and sin are accurate to within one ulp, so
// this encloses the true value; Boost's range reduction to monotone pieces is kept).
#include <cmath>
#include <limits>

#include <boost/numeric/interval.hpp>

namespace hinfcon::hji {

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
};

using Interval = boost::numeric::interval<
    double, boost::numeric::interval_lib::policies<
                boost::numeric::interval_lib::save_state<WidenedTranscRounding>,
                boost::numeric::interval_lib::checking_base<double>>>;

}  // namespace hinfcon::hji
