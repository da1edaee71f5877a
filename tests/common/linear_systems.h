#pragma once
// Linear test systems with closed-form H∞ norms, shared by the H∞-norm and worst-case tests.
#include "hinfcon/analysis/gain/linear_system.h"

namespace hinfcon::test {

// ωn² / (s² + 2ζωn s + ωn²) in companion form.
inline gain::LinearSystem second_order(double zeta, double wn) {
  gain::LinearSystem s;
  s.A.resize(2, 2);
  s.A << 0, 1, -wn * wn, -2 * zeta * wn;
  s.B.resize(2, 1);
  s.B << 0, wn * wn;
  s.C.resize(1, 2);
  s.C << 1, 0;
  s.D = Eigen::MatrixXd::Zero(1, 1);
  return s;
}

}  // namespace hinfcon::test
