#define BOOST_TEST_MODULE inspect
// `hinfcon inspect` (issue 20): the report against independent values — the two-link arm's
// textbook inertia matrix and Coriolis matrix (Slotine & Li, Applied Nonlinear Control, §9.1, with
// the end effector's offset angle 0), J against central differences of Ψ, the identities JL = 0,
// Ω1ᵀΦ1 = M a + C b + G and the skew symmetry of Ṁ − 2C on a chain — and the robot-only file.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "hinfcon/analysis/inspect/inspect.h"
#include "hinfcon/common/error.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
namespace tt = boost::test_tools;

namespace {

struct Loaded {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const Constraint> constraint;
};

Loaded load(const std::string& name) {
  const RobotFile f = load_robot_file(name);
  Loaded l;
  l.robot = build_robot(f.robot);
  if (f.constraint) l.constraint = build_constraint(*f.constraint, l.robot);
  return l;
}

}  // namespace

BOOST_AUTO_TEST_CASE(two_link_matrices_are_the_textbook_ones) {
  const Loaded l = load("planar2-wall");  // l1 = 1, lc = 0.5, m = 1, I = 1/12, no gravity
  Vec q(2), qd(2);
  q << 0.4, 1.1;
  qd << -0.7, 0.9;
  const inspect::InspectReport r = inspect::inspect(*l.robot, l.constraint.get(), q, qd);
  const double m1 = 1, m2 = 1, l1 = 1, lc1 = 0.5, lc2 = 0.5, I1 = 1.0 / 12, I2 = 1.0 / 12;
  const double c2 = std::cos(q[1]), h = -m2 * l1 * lc2 * std::sin(q[1]);
  BOOST_TEST(r.M(0, 0) == m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I2,
             tt::tolerance(1e-13));
  BOOST_TEST(r.M(0, 1) == m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2, tt::tolerance(1e-13));
  BOOST_TEST(r.M(1, 1) == m2 * lc2 * lc2 + I2, tt::tolerance(1e-13));
  BOOST_TEST(r.C(0, 0) == h * qd[1], tt::tolerance(1e-13));
  BOOST_TEST(r.C(0, 1) == h * (qd[0] + qd[1]), tt::tolerance(1e-13));
  BOOST_TEST(r.C(1, 0) == -h * qd[0], tt::tolerance(1e-13));
  BOOST_TEST(std::abs(r.C(1, 1)) < 1e-15);
  BOOST_TEST(r.M_eigenvalues.minCoeff() > 0.0);
  BOOST_TEST(r.regressor_residual < 1e-14);  // an identity: rounding
  // central differences with a 1e-5 rad step: truncation ~1e-10 relative
  BOOST_TEST(r.skew_residual < 1e-8);
  BOOST_TEST(r.base.rank == 3);  // G = 0 in the horizontal plane: m1 lc1 + m2 l1, m2 lc2 drop
}

BOOST_AUTO_TEST_CASE(constraint_view_matches_central_differences_and_L_spans_the_null_space) {
  for (const char* name : {"planar2-wall", "planar3-wall"}) {
    BOOST_TEST_CONTEXT(name) {
      const Loaded l = load(name);
      const int n = l.robot->dof();
      Vec q = Vec::LinSpaced(n, 0.2, 0.9), qd = Vec::Constant(n, 0.3);
      const inspect::InspectReport r = inspect::inspect(*l.robot, l.constraint.get(), q, qd);
      BOOST_REQUIRE(r.constraint.has_value());
      const double step = 1e-6;
      for (int k = 0; k < n; ++k) {
        Vec qp = q, qm = q;
        qp[k] += step;
        qm[k] -= step;
        VecC pp, pm;
        MatCN J;
        l.constraint->value_and_jacobian(qp, pp, J);
        l.constraint->value_and_jacobian(qm, pm, J);
        // central differences: O(step²) truncation plus rounding ~1e-16/step
        BOOST_TEST(r.constraint->J(0, k) == (pp[0] - pm[0]) / (2 * step), tt::tolerance(1e-8));
      }
      BOOST_TEST(r.constraint->JL_norm < 1e-14);
      BOOST_TEST(r.constraint->L.cols() == n - 1);
      BOOST_TEST(r.constraint->J2_singular_values.size() == 1);
      BOOST_TEST(r.regressor_residual < 1e-12);
      BOOST_TEST(r.skew_residual < 1e-8);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_robot_file_needs_only_the_robot) {
  const auto dir = std::filesystem::temp_directory_path() / "hinfcon_inspect_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "arm.toml";
  {
    std::ofstream out(path);
    out << "[robot]\ntype = \"builtin\"\nname = \"planar3\"\n";
  }
  const RobotFile f = load_robot_file(path.string());
  BOOST_TEST(!f.constraint.has_value());
  const std::shared_ptr<const RobotModel> robot = build_robot(f.robot);
  BOOST_TEST(robot->dof() == 3);
  const inspect::InspectReport r =
      inspect::inspect(*robot, nullptr, Vec::Constant(3, 0.1), Vec::Constant(3, 0.2));
  BOOST_TEST(!r.constraint.has_value());
  BOOST_TEST(inspect::inspect_json(r).find("\"M_eigenvalues\"") != std::string::npos);
  BOOST_CHECK_THROW(inspect::inspect(*robot, nullptr, Vec::Constant(2, 0.1), Vec::Constant(3, 0.2)),
                    ConfigError);
  Vec bad = Vec::Constant(3, 0.1);
  bad[1] = NAN;
  BOOST_CHECK_THROW(inspect::inspect(*robot, nullptr, bad, Vec::Constant(3, 0.2)), ConfigError);
  {
    std::ofstream out(path);
    out << "[constraint]\ntype = \"line\"\n";
  }
  BOOST_CHECK_THROW(load_robot_file(path.string()), ConfigError);  // no [robot]
  std::filesystem::remove_all(dir);
}
