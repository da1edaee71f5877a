#define BOOST_TEST_MODULE desired
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/scenario/desired.h"

using namespace hinfcon;

namespace {
TaskSpec reference_task() {
  TaskSpec t;
  t.path = PathSpec{0.0, 0.25, M_PI, 0.0, 1};  // y_d = 0.25 sin(πt)
  t.lambda_d.time = {0.0, 10.0};
  VecC a(1), b(1);
  a << -5.0;
  b << -8.0;
  t.lambda_d.value = {a, b};
  return t;
}
}  // namespace

BOOST_AUTO_TEST_CASE(reference_path_lies_on_wall_with_exact_derivatives) {
  const auto robot = std::make_shared<const Planar2Arm>(Planar2Params{});
  ConstraintSpec cs;
  cs.type = "line";
  cs.point = {1.2, 0.0};
  cs.normal = {1.0, 0.0};
  const DesiredTrajectory d(robot, cs, reference_task());
  const auto wall = make_line_constraint(robot, cs.point, cs.normal);
  const double h = 1e-5;  // central differences of θ_d, θ̇_d: error ~ h² θ''' ≈ 1e-10 · O(π³)
  for (double t = 0.0; t <= 20.0; t += 0.37) {
    DesiredState s, sp, sm;
    d.evaluate(t, s);
    d.evaluate(t + h, sp);
    d.evaluate(t - h, sm);
    ConstraintEval e;
    wall->evaluate(s.theta, s.theta_dot, e);
    BOOST_TEST(std::abs(e.psi[0]) < 1e-14);                  // Ψ(θ_d) = 0
    BOOST_TEST(std::abs((e.J * s.theta_dot)[0]) < 1e-13);    // J θ̇_d = 0
    BOOST_TEST(s.theta[1] > 0.0);                            // elbow branch
    TaskKinematics k;
    robot->kinematics(s.theta, s.theta_dot, k);
    BOOST_TEST(std::abs(k.p[1] - 0.25 * std::sin(M_PI * t)) < 1e-14);
    BOOST_TEST(hinfcon::test::matrices_near(s.theta_dot, (sp.theta - sm.theta) / (2 * h), 1e-8));
    BOOST_TEST(
        hinfcon::test::matrices_near(s.theta_ddot, (sp.theta_dot - sm.theta_dot) / (2 * h), 1e-8));
  }
  BOOST_TEST(d.lambda_d(9.999)[0] == -5.0);
  BOOST_TEST(d.lambda_d(10.0)[0] == -8.0);
  BOOST_TEST(d.breakpoints(20.0).size() == 1u);
}
