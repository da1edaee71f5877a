#define BOOST_TEST_MODULE base_parameters
// Base parameters (base_parameters.h): the reduced regressor reproduces the full torques for any
// Φ1, its column count is the numerical rank of stacked regressors (checked by an SVD at states
// the reduction never saw), and the known counts for planar arms come out.
#include <Eigen/SVD>
#include <boost/test/unit_test.hpp>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/robot/base_parameters.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/robot/serial_chain.h"

namespace hinfcon {
namespace {

using test::matrices_near;
using test::uniform;

// Torques are O(10..100) for the PUMA; 1e-10 relative to their size.
constexpr double kTorqueTol = 1e-10;

Vec random_vec(int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
  return v;
}

// Planar two-link arm in a vertical plane (standard DH, COM off the link line).
std::shared_ptr<SerialChain> vertical_planar2() {
  DhTable t;
  t.name = "planar2-vertical";
  for (int i = 0; i < 2; ++i) {
    DhRow r;
    r.a = 1.0 - 0.2 * i;
    r.link.mass = 1.0 + i;
    r.link.com = Vec3(-0.4, 0.03, 0.0);
    r.link.inertia = Vec3(1e-3, 0.1, 0.1).asDiagonal();
    t.rows.push_back(r);
  }
  t.gravity = Vec3(0.0, -9.81, 0.0);
  return make_serial_chain(t);
}

// Numerical rank of regressors stacked at fresh states, by singular values.
int svd_rank(const RobotModel& robot, double tol, Eigen::VectorXd* sigma) {
  const int n = robot.dof(), p = robot.num_params(), states = 3 * p / n + 5;
  Eigen::MatrixXd W(states * n, p);
  Regressor Omega1;
  for (int s = 0; s < states; ++s) {
    robot.regressor(random_vec(n, -3, 3), random_vec(n, -2, 2), random_vec(n, -2, 2),
                    random_vec(n, -2, 2), Omega1);
    W.middleRows(s * n, n) = Omega1.transpose();
  }
  *sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(W).singularValues();
  int r = 0;
  while (r < sigma->size() && (*sigma)[r] > tol * (*sigma)[0]) ++r;
  return r;
}

BOOST_AUTO_TEST_CASE(reduced_regressor_reproduces_the_full_torques) {
  const std::vector<std::shared_ptr<const RobotModel>> robots = {
      vertical_planar2(), make_builtin_robot("planar3"), make_builtin_robot("puma560")};
  for (const auto& full : robots) {
    BOOST_TEST_CONTEXT(full->name()) {
      const BaseParameterModel reduced(full);
      const BaseParameters& base = reduced.base();
      std::string names;
      for (const std::string& s : base.names) names += "\n  " + s;
      BOOST_TEST_MESSAGE(full->name() << ": " << base.summary() << names);
      const int n = full->dof(), p = full->num_params(), r = base.rank;

      // Column count = numerical rank, with a clear gap in the singular values.
      Eigen::VectorXd sigma;
      BOOST_TEST(svd_rank(*full, 1e-9, &sigma) == r);
      BOOST_TEST(reduced.num_params() == r);
      BOOST_TEST(sigma[r - 1] / sigma[0] > 1e-7);
      if (r < p) BOOST_TEST(sigma[r] / sigma[0] < 1e-12);
      BOOST_TEST(base.smallest_kept_pivot > 1e3 * base.largest_dropped_pivot);
      BOOST_TEST(static_cast<int>(base.independent.size() + base.dependent.size()) == p);
      BOOST_TEST(matrices_near(base.base_from_full * base.full_from_base,
                               Eigen::MatrixXd::Identity(r, r), 0.0));

      // A random full parameter vector stands in for "any Φ1": the reduction is structural.
      ParamVec other(p);
      for (int k = 0; k < p; ++k) other[k] = uniform(-1, 1);
      const ParamVec other_base = base.base_from_full * other;
      for (int trial = 0; trial < 20; ++trial) {
        const Vec q = random_vec(n, -3, 3), qd = random_vec(n, -2, 2), a = random_vec(n, -2, 2),
                  b = random_vec(n, -2, 2);
        Regressor Wf, Wb;
        full->regressor(q, qd, a, b, Wf);
        reduced.regressor(q, qd, a, b, Wb);
        BOOST_TEST(Wb.rows() == r);
        const Vec tf = Wf.transpose() * full->parameters();
        const Vec tb = Wb.transpose() * reduced.parameters();
        const double tol = kTorqueTol * std::max(1.0, tf.cwiseAbs().maxCoeff());
        BOOST_TEST(matrices_near(tb, tf, tol));
        const Vec of = Wf.transpose() * other;
        BOOST_TEST(matrices_near(Wb.transpose() * other_base, of,
                                 kTorqueTol * std::max(1.0, of.cwiseAbs().maxCoeff())));
        // M from the reduced parameters through the regressor, and the forwarded M, C, G.
        Mat Mf, Mb, Mphi, Cf, Cb;
        Vec Gf, Gb;
        full->mass_matrix(q, Mf);
        reduced.mass_matrix(q, Mb);
        reduced.mass_matrix_for(reduced.parameters(), q, Mphi);
        BOOST_TEST(matrices_near(Mb, Mf, 0.0));
        BOOST_TEST(matrices_near(Mphi, Mf, kTorqueTol * std::max(1.0, Mf.cwiseAbs().maxCoeff())));
        full->coriolis(q, qd, Cf);
        reduced.coriolis(q, qd, Cb);
        full->gravity(q, Gf);
        reduced.gravity(q, Gb);
        BOOST_TEST(matrices_near(Cb, Cf, 0.0));
        BOOST_TEST(matrices_near(Gb, Gf, 0.0));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(known_counts_for_planar_arms) {
  // Planar arms with parallel axes: 3n − 2 base parameters when gravity is normal to the plane
  // (ZZ1R, then ZZ_iR, MX_iR, MY_iR for i ≥ 2), 3n when it lies in the plane (MX1R, MY1R too).
  BOOST_TEST(BaseParameterModel(make_builtin_robot("planar3")).num_params() == 7);
  BOOST_TEST(BaseParameterModel(vertical_planar2()).num_params() == 6);
  // The PUMA's link-1 placeholders (m1, Ixx1, Iyy1) are never identifiable.
  const BaseParameterModel puma(make_builtin_robot("puma560"));
  const std::vector<std::string>& names = puma.full().parameter_names();
  for (int k : puma.base().independent)
    BOOST_TEST((names[k] != "m1" && names[k] != "Ixx1" && names[k] != "Iyy1"), names[k]);
  BOOST_TEST(puma.name() == "puma560-base");
  BOOST_TEST(puma.parameter_names().size() == puma.base().names.size());
}

BOOST_AUTO_TEST_CASE(invalid_options) {
  const auto arm = make_builtin_robot("puma560");
  BaseParameterOptions o;
  o.num_states = 9;
  std::string why;
  BOOST_TEST(!o.IsValid(*arm, &why));
  BOOST_TEST(why == "base parameters: num_states must be at least ceil(p / n) = 10, got 9");
  BOOST_CHECK_THROW(compute_base_parameters(*arm, o), ConfigError);
  o = BaseParameterOptions{};
  o.rank_tolerance = 0.0;
  BOOST_CHECK_THROW(BaseParameterModel(arm, o), ConfigError);
  BOOST_CHECK_THROW(BaseParameterModel(nullptr), ConfigError);
}

}  // namespace
}  // namespace hinfcon
