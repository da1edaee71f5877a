#pragma once
// What the conditions tests share (define BOOST_TEST_MODULE before including it): the headers
// under test, the helpers of tests/common, π and a central-difference Jacobian of Ψ.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "common/test_utils.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/analysis/conditions/report.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
using namespace hinfcon::conditions;
using hinfcon::test::config_error;
using hinfcon::test::kCentralStep;
using hinfcon::test::kCentralTol;
using hinfcon::test::kRoundoff;
using hinfcon::test::matrices_near;
using hinfcon::test::uniform;

namespace hinfcon::test {

// ∂Ψ/∂θ at q by central differences with the step kCentralStep (accurate to kCentralTol).
inline MatCN central_jacobian(const Constraint& c, const Vec& q) {
  const int n = static_cast<int>(q.size());
  ConstraintEval ep, em;
  MatCN J(c.num_constraints(), n);
  for (int k = 0; k < n; ++k) {
    Vec dq = Vec::Zero(n);
    dq[k] = kCentralStep;
    c.evaluate(q + dq, Vec::Zero(n), ep);
    c.evaluate(q - dq, Vec::Zero(n), em);
    J.col(k) = (ep.psi - em.psi) / (2 * kCentralStep);
  }
  return J;
}

}  // namespace hinfcon::test

using hinfcon::test::central_jacobian;
