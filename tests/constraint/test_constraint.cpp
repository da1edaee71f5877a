#define BOOST_TEST_MODULE constraint
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/robot/planar2.h"

using namespace hinfcon;
using hinfcon::test::kCentralStep;
using hinfcon::test::kCentralTol;
using hinfcon::test::matrices_near;
using hinfcon::test::uniform;

namespace {

std::shared_ptr<const Planar2Arm> arm() {
  static auto a = std::make_shared<const Planar2Arm>(Planar2Params{});
  return a;
}

// The reference wall written as a user would: a joint-space functor on the forward kinematics.
struct WallInJointSpace {
  template <class T>
  void operator()(const T* q, T* psi) const {
    using std::cos;
    psi[0] = cos(q[0]) + cos(q[0] + q[1]) - lift<T>(1.2);
  }
};

Vec random_q() {
  Vec q(2);
  q << uniform(-1.0, 1.0), uniform(0.3, 2.5);
  return q;
}
Vec random_qd() {
  Vec v(2);
  v << uniform(-3, 3), uniform(-3, 3);
  return v;
}

}  // namespace

BOOST_AUTO_TEST_CASE(wall_value_and_closed_form_jacobian) {
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_q(), qd = random_qd();
    ConstraintEval e;
    wall->evaluate(q, qd, e);
    const double s1 = std::sin(q[0]), s12 = std::sin(q[0] + q[1]);
    BOOST_TEST(std::abs(e.psi[0] - (std::cos(q[0]) + std::cos(q[0] + q[1]) - 1.2)) < 1e-15);
    BOOST_TEST(std::abs(e.J(0, 0) - (-s1 - s12)) < 1e-15);
    BOOST_TEST(std::abs(e.J(0, 1) - (-s12)) < 1e-15);  // J2 = −l2 sin(θ1+θ2)
  }
}

BOOST_AUTO_TEST_CASE(jacobians_match_finite_differences_for_line_and_circle) {
  const std::shared_ptr<Constraint> cons[] = {
      make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.3}),
      make_circle_constraint(arm(), {0.8, 0.1}, 0.5)};
  const double h = kCentralStep;
  for (const auto& c : cons)
    for (int trial = 0; trial < 20; ++trial) {
      const Vec q = random_q(), qd = random_qd();
      // The circle's Ψ = |p − c| − r has third derivatives ~ 1/|p − c|²: keep the end effector
      // 0.2 m or more from the centre so the O(h²) truncation stays below kCentralTol.
      TaskKinematics k;
      arm()->kinematics(q, qd, k);
      if ((k.p.head<2>() - Eigen::Vector2d(0.8, 0.1)).norm() < 0.2) continue;
      ConstraintEval e, ep, em;
      c->evaluate(q, qd, e);
      for (int j = 0; j < 2; ++j) {
        Vec dq = Vec::Zero(2);
        dq[j] = h;
        c->evaluate(q + dq, qd, ep);
        c->evaluate(q - dq, qd, em);
        BOOST_TEST(std::abs(e.J(0, j) - (ep.psi[0] - em.psi[0]) / (2 * h)) < kCentralTol);
      }
      c->evaluate(q + h * qd, qd, ep);
      c->evaluate(q - h * qd, qd, em);
      BOOST_TEST(matrices_near(e.J_dot, (ep.J - em.J) / (2 * h), kCentralTol));
    }
}

BOOST_AUTO_TEST_CASE(joint_space_and_task_space_formulations_agree) {
  // Two formulations of the same wall: TaskSpaceConstraint (∇h Jp, robot J̇p) and
  // JointSpaceConstraint (nested Jets on Ψ(θ)).
  const auto task = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  const JointSpaceConstraint<WallInJointSpace, 2, 1> joint({}, "wall", "x - 1.2");
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_q(), qd = random_qd();
    ConstraintEval a, b;
    task->evaluate(q, qd, a);
    joint.evaluate(q, qd, b);
    BOOST_TEST(std::abs(a.psi[0] - b.psi[0]) < 1e-15);
    BOOST_TEST(matrices_near(a.J, b.J, 1e-14));
    BOOST_TEST(matrices_near(a.J_dot, b.J_dot, 1e-13));
  }
}

BOOST_AUTO_TEST_CASE(lagrangian_basis_annihilates_constraint_and_ldot_matches_fd) {
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  const Partition P{{0}, {1}};
  const double h = kCentralStep;
  for (int trial = 0; trial < 20; ++trial) {
    Vec q = random_q();
    solve_dependent(*wall, P, q);
    Vec qd = random_qd();
    ConstraintEval e;
    wall->evaluate(q, qd, e);
    dependent_velocity(P, e.J, qd);
    wall->evaluate(q, qd, e);
    Mat L, Ld;
    lagrangian_basis(P, e, L, Ld);
    BOOST_TEST(matrices_near(L.transpose() * e.J.transpose(), Mat::Zero(1, 1), 1e-14));  // (16)
    BOOST_TEST(std::abs((e.J * qd)[0]) < 1e-14);                                       // (12)
    // L̇ along the motion: L(θ(t ± h)) with θ(t ± h) ≈ θ ± h θ̇ (first-order accurate in the
    // position, but L̇ = Σ ∂L/∂θ_k θ̇_k only needs the direction).
    ConstraintEval ep, em;
    wall->evaluate(q + h * qd, qd, ep);
    wall->evaluate(q - h * qd, qd, em);
    Mat Lp, Lm, dummy;
    lagrangian_basis(P, ep, Lp, dummy);
    lagrangian_basis(P, em, Lm, dummy);
    BOOST_TEST(matrices_near(Ld, (Lp - Lm) / (2 * h), kCentralTol));
  }
}

BOOST_AUTO_TEST_CASE(full_constrained_equations_agree_with_reduced_model) {
  // Section III-A: from (19), θ̈¹ = M1⁻¹(Lᵀτ − C1θ̇¹ − G1), θ̈ = Lθ̈¹ + L̇θ̇¹ (17),
  // f = Mθ̈ + Cθ̇ + G − τ; against the KKT system [M −Jᵀ; J 0][θ̈; λ] = [τ − Cθ̇ − G; −J̇θ̇].
  Planar2Params pp;
  pp.gy = -9.81;
  const auto robot = std::make_shared<const Planar2Arm>(pp);
  const auto wall = make_line_constraint(robot, {1.2, 0.0}, {1.0, 0.0});
  const Partition P{{0}, {1}};
  for (int trial = 0; trial < 20; ++trial) {
    Vec q = random_q();
    solve_dependent(*wall, P, q);
    Vec qd = random_qd();
    ConstraintEval e;
    wall->evaluate(q, qd, e);
    dependent_velocity(P, e.J, qd);
    wall->evaluate(q, qd, e);
    Vec tau(2);
    tau << uniform(-20, 20), uniform(-20, 20);
    Mat M, C, L, Ld;
    Vec G;
    robot->mass_matrix(q, M);
    robot->coriolis(q, qd, C);
    robot->gravity(q, G);
    lagrangian_basis(P, e, L, Ld);
    ReducedModel red;
    reduced_model(L, Ld, M, C, G, red);
    Vec w1(1);
    w1 << qd[0];
    const Vec a1 = red.M1.ldlt().solve(L.transpose() * tau - red.C1 * w1 - red.G1);
    const Vec qdd_red = L * a1 + Ld * w1;
    const Vec f_red = M * qdd_red + C * qd + G - tau;

    Eigen::Matrix3d K;
    K.setZero();
    K.topLeftCorner<2, 2>() = M;
    K.topRightCorner<2, 1>() = -e.J.transpose();
    K.bottomLeftCorner<1, 2>() = e.J;
    Eigen::Vector3d rhs;
    rhs.head<2>() = tau - C * qd - G;
    rhs[2] = -(e.J_dot * qd)[0];
    const Eigen::Vector3d sol = K.fullPivLu().solve(rhs);
    BOOST_TEST(matrices_near(qdd_red, sol.head<2>(), 1e-11));
    BOOST_TEST(matrices_near(f_red, e.J.transpose() * sol[2], 1e-10));  // f = Jᵀλ (4)
  }
}

BOOST_AUTO_TEST_CASE(best_partition_picks_best_conditioned_j2) {
  MatCN J(1, 3);
  J << 0.1, -2.0, 0.5;
  const Partition P = best_partition(J);
  BOOST_TEST(P.dependent.size() == 1u);
  BOOST_TEST(P.dependent[0] == 1);
  BOOST_TEST(P.independent.size() == 2u);
}

BOOST_AUTO_TEST_CASE(solve_dependent_reaches_the_manifold_and_reports_bad_partitions) {
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  Vec q(2);
  q << 0.2, 1.0;
  solve_dependent(*wall, Partition{{0}, {1}}, q);
  ConstraintEval e;
  wall->evaluate(q, Vec(Vec::Zero(2)), e);
  BOOST_TEST(std::abs(e.psi[0]) <= 1e-13);
  BOOST_CHECK_THROW((Partition{{0}, {0}}.validate(2, 1)), ConfigError);
  // θ1 such that the wall is out of reach: x ≤ cos θ1 + 1 < 1.2 for θ1 = 1.5
  Vec far(2);
  far << 1.5, 0.5;
  BOOST_CHECK_THROW(solve_dependent(*wall, Partition{{0}, {1}}, far), ConfigError);
}

BOOST_AUTO_TEST_CASE(small_solver_agrees_with_lu_and_the_closed_form) {
  // One constraint: x = b / a exactly (a division). Several: the same as Eigen's partial-pivoting
  // LU, checked by the residual A x − b to round-off (1e-12 on entries of order 1).
  MatC a1(1, 1);
  a1(0, 0) = -2.5;
  VecC b1(1);
  b1[0] = 3.0;
  const SmallSolver s1(a1);
  BOOST_TEST(s1.solve(b1)[0] == 3.0 / -2.5);
  BOOST_TEST(s1.determinant() == -2.5);
  MatCN B1(1, 3);
  B1 << 1.0, -2.0, 5.0;
  BOOST_TEST((s1.solve(B1) - B1 / -2.5).cwiseAbs().maxCoeff() == 0.0);
  MatC a3(3, 3);
  a3 << 4.0, -1.0, 0.5, 2.0, 3.0, -1.0, 0.0, 1.0, 2.0;
  VecC b3(3);
  b3 << 1.0, -2.0, 0.5;
  const SmallSolver s3(a3);
  BOOST_TEST((a3 * s3.solve(b3) - b3).cwiseAbs().maxCoeff() <= 1e-12);
  BOOST_TEST(std::abs(s3.determinant() - a3.determinant()) <= 1e-12 * std::abs(a3.determinant()));
  MatCN B3 = MatCN::Random(3, 4);
  BOOST_TEST((a3 * s3.solve(B3) - B3).cwiseAbs().maxCoeff() <= 1e-12);
}
