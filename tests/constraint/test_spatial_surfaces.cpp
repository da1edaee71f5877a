#define BOOST_TEST_MODULE spatial_surfaces
// Plane and sphere constraints on a spatial arm's end-effector point (surfaces.h): Ψ is the
// signed distance, J and J̇ agree with central differences of Ψ and J; the planar surfaces work
// on a planar serial chain.
#include <boost/test/unit_test.hpp>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/robot/builtin_robots.h"

namespace hinfcon {
namespace {

using test::kCentralStep;
using test::kCentralTol;
using test::kRoundoff;
using test::matrices_near;
using test::uniform;

Vec random_vec(int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
  return v;
}

// The PUMA with a tool 0.1 m beyond the wrist centre, so every joint moves the point.
std::shared_ptr<const RobotModel> puma_with_tool() {
  DhTable t = builtin_robot_table("puma560");
  t.tool = Vec3(0.02, -0.01, 0.1);
  return make_serial_chain(t);
}

void check_derivatives(const Constraint& c, int n) {
  const double h = kCentralStep;
  for (int trial = 0; trial < 10; ++trial) {
    const Vec q = random_vec(n, -3, 3), qd = random_vec(n, -2, 2);
    ConstraintEval e, ep, em;
    c.evaluate(q, qd, e);
    MatCN J(1, n);
    for (int k = 0; k < n; ++k) {
      Vec d = Vec::Zero(n);
      d[k] = h;
      c.evaluate(q + d, qd, ep);
      c.evaluate(q - d, qd, em);
      J(0, k) = (ep.psi[0] - em.psi[0]) / (2 * h);
    }
    BOOST_TEST(matrices_near(e.J, J, kCentralTol));
    c.evaluate(q + h * qd, qd, ep);
    c.evaluate(q - h * qd, qd, em);
    BOOST_TEST(matrices_near(e.J_dot, (ep.J - em.J) / (2 * h), kCentralTol));
  }
}

BOOST_AUTO_TEST_CASE(plane_on_a_spatial_arm) {
  const auto arm = puma_with_tool();
  const Vec3 point(0.4, -0.1, 0.3), normal(1.0, 2.0, -0.5);
  const auto plane = make_plane_constraint(arm, point, 3.0 * normal);  // normalised inside
  BOOST_TEST(plane->name() == "plane");
  BOOST_TEST(plane->describe().find("plane through (0.40000000000000002") == 0u);
  for (int trial = 0; trial < 10; ++trial) {
    const Vec q = random_vec(6, -3, 3), qd = random_vec(6, -2, 2);
    TaskKinematics k;
    arm->kinematics(q, qd, k);
    ConstraintEval e;
    plane->evaluate(q, qd, e);
    BOOST_TEST(std::abs(e.psi[0] - normal.normalized().dot(k.p - point)) <= kRoundoff);
  }
  check_derivatives(*plane, 6);
}

BOOST_AUTO_TEST_CASE(sphere_on_a_spatial_arm) {
  const auto arm = puma_with_tool();
  const Vec3 centre(0.2, 0.3, 0.1);
  const auto sphere = make_sphere_constraint(arm, centre, 0.25);
  BOOST_TEST(sphere->name() == "sphere");
  for (int trial = 0; trial < 10; ++trial) {
    const Vec q = random_vec(6, -3, 3), qd = random_vec(6, -2, 2);
    TaskKinematics k;
    arm->kinematics(q, qd, k);
    ConstraintEval e;
    sphere->evaluate(q, qd, e);
    BOOST_TEST(std::abs(e.psi[0] - ((k.p - centre).norm() - 0.25)) <= kRoundoff);
  }
  check_derivatives(*sphere, 6);
}

BOOST_AUTO_TEST_CASE(line_on_a_planar_chain) {
  // A planar SerialChain has a 2-D task space, so the foundation's line and circle apply to it.
  const auto arm = make_builtin_robot("planar3");
  const auto line = make_line_constraint(arm, Eigen::Vector2d(1.2, 0.0), Eigen::Vector2d(1.0, 0.5));
  check_derivatives(*line, 3);
  check_derivatives(*make_circle_constraint(arm, Eigen::Vector2d(0.5, 0.5), 1.0), 3);
}

BOOST_AUTO_TEST_CASE(invalid_spatial_surfaces) {
  const auto arm = puma_with_tool();
  BOOST_CHECK_THROW(make_plane_constraint(arm, Vec3::Zero(), Vec3::Zero()), ConfigError);
  BOOST_CHECK_THROW(make_sphere_constraint(arm, Vec3::Zero(), 0.0), ConfigError);
  // A planar arm has no 3-D task space.
  BOOST_CHECK_THROW(
      make_plane_constraint(make_builtin_robot("planar3"), Vec3::Zero(), Vec3::UnitX()),
      ConfigError);
}

}  // namespace
}  // namespace hinfcon
