#define BOOST_TEST_MODULE planar2
#include <Eigen/LU>
#include <ceres/jet.h>

#include <boost/test/unit_test.hpp>
#include <cmath>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/robot/christoffel.h"
#include "hinfcon/robot/planar2.h"

using namespace hinfcon;
using hinfcon::test::matrices_near;
using hinfcon::test::uniform;

namespace {

Planar2Params vertical_params() {
  Planar2Params p;  // the reference arm, in a vertical plane with a tilted gravity for generality
  p.gx = 1.3;
  p.gy = -9.81;
  return p;
}

Vec random_vec(int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
  return v;
}

// Ṁ = Σ_k ∂M/∂θ_k θ̇_k by a Jet seeded with θ̇ (directional derivative).
Mat mass_matrix_dot(const Planar2Arm& arm, const Vec& q, const Vec& qd) {
  using J1 = ceres::Jet<double, 1>;
  J1 qj[2] = {J1(q[0]), J1(q[1])};
  qj[0].v[0] = qd[0];
  qj[1].v[0] = qd[1];
  J1 M[4];
  const Eigen::Matrix<double, 5, 1> phi = arm.params().phi();
  arm.maths().mass_matrix(qj, phi.data(), M);
  Mat Md(2, 2);
  Md << M[0].v[0], M[1].v[0], M[2].v[0], M[3].v[0];
  return Md;
}

}  // namespace

BOOST_AUTO_TEST_CASE(true_parameters_match_scenario_table) {
  // scenarios/planar2-wall.md: Φ1 = [4/3, 1/3, 1/2, 3/2, 1/2]
  const Planar2Arm arm{Planar2Params{}};
  Eigen::Matrix<double, 5, 1> expected;
  expected << 4.0 / 3, 1.0 / 3, 0.5, 1.5, 0.5;
  BOOST_TEST(matrices_near(arm.parameters(), expected, 1e-15));
}

BOOST_AUTO_TEST_CASE(mdot_minus_2c_is_skew) {
  const Planar2Arm arm(vertical_params());
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = random_vec(2, -M_PI, M_PI), qd = random_vec(2, -5, 5);
    Mat C;
    arm.coriolis(q, qd, C);
    const Mat S = mass_matrix_dot(arm, q, qd) - 2.0 * C;
    BOOST_TEST(matrices_near(S + S.transpose(), Mat::Zero(2, 2), 1e-12));
  }
}

BOOST_AUTO_TEST_CASE(coriolis_equals_generic_christoffel_path) {
  const Planar2Arm arm(vertical_params());
  const Eigen::Matrix<double, 5, 1> phi = arm.params().phi();
  auto mass = [&](const auto* q, auto* M) { arm.maths().mass_matrix(q, phi.data(), M); };
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = random_vec(2, -M_PI, M_PI), qd = random_vec(2, -5, 5);
    double c[4];
    christoffel_coriolis<2>(mass, q.data(), qd.data(), c);
    Mat Cg(2, 2);
    Cg << c[0], c[1], c[2], c[3];
    Mat C;
    arm.coriolis(q, qd, C);
    BOOST_TEST(matrices_near(C, Cg, 1e-12));
  }
}

BOOST_AUTO_TEST_CASE(gravity_is_gradient_of_potential) {
  // U = −g·(m1 p_c1 + m2 p_c2), G = ∂U/∂θ by automatic differentiation.
  const Planar2Params P = vertical_params();
  const Planar2Arm arm(P);
  using Jet = ceres::Jet<double, 2>;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_vec(2, -M_PI, M_PI);
    const Jet a(q[0], 0), b(q[1], 1);
    const Jet x1 = P.lc1 * cos(a), y1 = P.lc1 * sin(a);
    const Jet x2 = P.l1 * cos(a) + P.lc2 * cos(a + b), y2 = P.l1 * sin(a) + P.lc2 * sin(a + b);
    const Jet U = -(P.gx * (P.m1 * x1 + P.m2 * x2) + P.gy * (P.m1 * y1 + P.m2 * y2));
    Vec G;
    arm.gravity(q, G);
    BOOST_TEST(std::abs(G[0] - U.v[0]) < 1e-12);
    BOOST_TEST(std::abs(G[1] - U.v[1]) < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(regressor_identity_random_states_and_parameters) {
  // (8) for random (θ, θ̇, a, b) and random Φ: Ω1ᵀΦ = M(Φ) a + C(Φ) b + G(Φ), with M, C, G
  // evaluated directly from the templated maths at that Φ.
  const Planar2Arm arm(vertical_params());
  for (int trial = 0; trial < 50; ++trial) {
    const Vec q = random_vec(2, -M_PI, M_PI), qd = random_vec(2, -5, 5);
    const Vec a = random_vec(2, -10, 10), b = random_vec(2, -10, 10);
    Eigen::Matrix<double, 5, 1> phi;
    for (int k = 0; k < 5; ++k) phi[k] = uniform(0.1, 3.0);
    double M[4], C[4], G[2];
    arm.maths().mass_matrix(q.data(), phi.data(), M);
    arm.maths().coriolis(q.data(), qd.data(), phi.data(), C);
    arm.maths().gravity(q.data(), phi.data(), G);
    Regressor W;
    arm.regressor(q, qd, a, b, W);
    ParamVec p(5);
    p = phi;
    const Vec lhs = W.transpose() * p;
    for (int i = 0; i < 2; ++i) {
      const double rhs = M[2 * i] * a[0] + M[2 * i + 1] * a[1] + C[2 * i] * b[0] +
                         C[2 * i + 1] * b[1] + G[i];
      BOOST_TEST(std::abs(lhs[i] - rhs) < 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(mass_matrix_for_true_parameters_is_mass_matrix) {
  const Planar2Arm arm(vertical_params());
  for (int trial = 0; trial < 10; ++trial) {
    const Vec q = random_vec(2, -M_PI, M_PI);
    Mat M, Mp;
    arm.mass_matrix(q, M);
    arm.mass_matrix_for(arm.parameters(), q, Mp);
    BOOST_TEST(matrices_near(M, Mp, 1e-13));
    BOOST_TEST(M.determinant() > 0.0);
  }
}

BOOST_AUTO_TEST_CASE(kinematics_jacobians_match_finite_differences) {
  const Planar2Arm arm(vertical_params());
  const double h = hinfcon::test::kCentralStep;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_vec(2, -M_PI, M_PI), qd = random_vec(2, -3, 3);
    TaskKinematics k, kp, km;
    arm.kinematics(q, qd, k);
    for (int j = 0; j < 2; ++j) {
      Vec e = Vec::Zero(2);
      e[j] = h;
      arm.kinematics(q + e, qd, kp);
      arm.kinematics(q - e, qd, km);
      BOOST_TEST(matrices_near(k.Jp.col(j), (kp.p - km.p) / (2 * h), hinfcon::test::kCentralTol));
    }
    arm.kinematics(q + h * qd, qd, kp);
    arm.kinematics(q - h * qd, qd, km);
    BOOST_TEST(matrices_near(k.Jp_dot, (kp.Jp - km.Jp) / (2 * h), hinfcon::test::kCentralTol));
  }
}

BOOST_AUTO_TEST_CASE(inverse_kinematics_round_trip_and_reach) {
  const Planar2Arm arm{Planar2Params{}};
  for (int elbow : {1, -1}) {
    const Eigen::Vector2d p(1.2, 0.17);
    const Eigen::Vector2d q = arm.inverse_kinematics(p, elbow);
    BOOST_TEST(q[1] * elbow > 0.0);
    TaskKinematics k;
    arm.kinematics(Vec(q), Vec(Vec::Zero(2)), k);
    BOOST_TEST(matrices_near(k.p.head<2>(), p, 1e-14));
  }
  BOOST_CHECK_THROW(arm.inverse_kinematics(Eigen::Vector2d(2.5, 0.0), 1), ConfigError);
}
