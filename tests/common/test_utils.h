#pragma once
// Shared test helpers: named tolerances and a matrix comparison that prints both matrices and the
// worst entry when it fails (after Drake's CompareMatrices).
#include <cmath>
#include <functional>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <boost/test/unit_test.hpp>

#include "hinfcon/common/error.h"

namespace hinfcon::test {

// Round-off level for closed-form identities evaluated in double precision on O(1) quantities.
inline constexpr double kRoundoff = 1e-12;

// Step and tolerance of a central finite difference: truncation O(h²) plus round-off O(ε/h);
// with h = ε^(1/3) ≈ 6e-6 both are about ε^(2/3) ≈ 4e-11 times the scale; 1e-8 leaves room for
// third derivatives of O(100).
inline constexpr double kCentralStep = 6e-6;
inline constexpr double kCentralTol = 1e-8;

template <class A, class B>
boost::test_tools::predicate_result matrices_near(const Eigen::MatrixBase<A>& a,
                                                  const Eigen::MatrixBase<B>& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    boost::test_tools::predicate_result r(false);
    r.message() << "sizes differ: " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x"
                << b.cols();
    return r;
  }
  double worst = 0.0;
  Eigen::Index wi = 0, wj = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double d = std::abs(double(a(i, j)) - double(b(i, j)));
      if (!(d <= worst)) {
        worst = d;
        wi = i;
        wj = j;
      }
    }
  if (worst <= tol) return true;
  boost::test_tools::predicate_result r(false);
  Eigen::IOFormat fmt(Eigen::FullPrecision);
  r.message() << "worst entry (" << wi << "," << wj << ") differs by " << worst << " > " << tol
              << "\nA =\n" << a.format(fmt) << "\nB =\n" << b.format(fmt);
  return r;
}

// A fixed-seed generator so a failing case can be re-run.
inline std::mt19937_64& rng() {
  static std::mt19937_64 g(20261213);
  return g;
}
inline double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng());
}

// The message of the ConfigError that f throws, or "(no ConfigError)".
inline std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

}  // namespace hinfcon::test
