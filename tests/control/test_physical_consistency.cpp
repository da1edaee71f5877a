#define BOOST_TEST_MODULE physical_consistency
// The laws on general arms: the physically consistent projection of a chain's Φ̂1
// (actuator/projection.h: pseudo-inertias ⪰ 0, Wensing, Kim & Slotine 2018) and the law's base
// coordinates (control/factory.h law_robot, robot/base_parameters.h).
#include <Eigen/Eigenvalues>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "common/test_utils.h"
#include "hinfcon/actuator/projection.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/robot/base_parameters.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
using hinfcon::test::matrices_near;

namespace {

using Vec10 = Eigen::Matrix<double, 10, 1>;

// Sums of O(1) products in double precision.
constexpr double kRoundoff = 1e-12;

double min_eigenvalue(const Eigen::VectorXd& phi, int links) {
  return pseudo_inertia_min_eigenvalues(phi, links).minCoeff();
}

// A random physically valid body: mass in [0.2, 2] kg, centre of mass in [−0.5, 0.5]³ m, inertia
// about the centre of mass R diag(λ) Rᵀ with principal moments from second moments s > 0
// (λ_a = s_b + s_c, so the triangle inequality holds).
LinkInertia random_body(std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), pos(0.01, 0.3), mass(0.2, 2.0);
  LinkInertia b;
  b.mass = mass(gen);
  b.com = Vec3(u(gen), u(gen), u(gen));
  const Vec3 s(pos(gen), pos(gen), pos(gen));
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(Eigen::Vector4d(u(gen), u(gen), u(gen), u(gen)).normalized())
          .toRotationMatrix();
  const Vec3 lam(s[1] + s[2], s[0] + s[2], s[0] + s[1]);
  b.inertia = b.mass * R * lam.asDiagonal() * R.transpose();
  return b;
}

Eigen::VectorXd random_chain(std::mt19937_64& gen, int links) {
  Eigen::VectorXd phi(10 * links);
  for (int i = 0; i < links; ++i) phi.segment<10>(10 * i) = inertial_parameters(random_body(gen));
  return phi;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(pseudo_inertia_matrix)

BOOST_AUTO_TEST_CASE(is_the_second_moment_of_the_mass) {
  // Independent closed form: a body of mass m, centre c and inertia I_c about c has
  // ∫[x;1][x;1]ᵀdm = [[Σ_c + m c cᵀ, m c], [m cᵀ, m]] with Σ_c = ½tr(I_c)𝟙 − I_c.
  std::mt19937_64 gen(7);
  for (int k = 0; k < 20; ++k) {
    const LinkInertia b = random_body(gen);
    Eigen::Matrix4d expected;
    const Eigen::Matrix3d Sc =
        0.5 * b.inertia.trace() * Eigen::Matrix3d::Identity() - b.inertia;
    expected.topLeftCorner<3, 3>() = Sc + b.mass * b.com * b.com.transpose();
    expected.topRightCorner<3, 1>() = b.mass * b.com;
    expected.bottomLeftCorner<1, 3>() = b.mass * b.com.transpose();
    expected(3, 3) = b.mass;
    BOOST_TEST(matrices_near(pseudo_inertia(inertial_parameters(b)), expected, kRoundoff));
  }
  // A point mass is on the boundary: J = m [c;1][c;1]ᵀ has rank one.
  LinkInertia point;
  point.mass = 0.7;
  point.com = Vec3(0.3, -0.2, 0.1);
  BOOST_TEST(std::abs(min_eigenvalue(inertial_parameters(point), 1)) <= kRoundoff);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(consistency_projection)

BOOST_AUTO_TEST_CASE(an_inconsistent_estimate_is_returned_to_the_consistent_set) {
  std::mt19937_64 gen(11);
  std::normal_distribution<double> push(0.0, 1.0);
  const int links = 3;
  // Eigenvalue clipping of a 4×4 symmetric matrix, then the linear map back: rounding of O(1).
  constexpr double kTol = 1e-12;
  int outside = 0;
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd phi = random_chain(gen, links);
    for (Eigen::Index j = 0; j < phi.size(); ++j) phi[j] += push(gen);
    if (min_eigenvalue(phi, links) < 0.0) ++outside;
    const Eigen::VectorXd back = consistent_point(phi, links);
    BOOST_TEST(min_eigenvalue(back, links) >= -kTol);
    // With a floor, every link ends at least that far inside.
    BOOST_TEST(min_eigenvalue(consistent_point(phi, links, 1e-3), links) >= 1e-3 - kTol);
    // Idempotent: a consistent point is left where it is.
    BOOST_TEST(matrices_near(consistent_point(back, links), back, 1e-10));
  }
  BOOST_TEST(outside > 40);  // the pushes did leave the set
  // A consistent estimate is returned unchanged, bit for bit.
  const Eigen::VectorXd phi = random_chain(gen, links);
  BOOST_TEST(matrices_near(consistent_point(phi, links), phi, 0.0));
}

BOOST_AUTO_TEST_CASE(an_inward_rate_is_left_unchanged) {
  std::mt19937_64 gen(13);
  std::normal_distribution<double> g(0.0, 1.0);
  const int links = 2;
  ConsistencyProjection c{links, Eigen::Vector2d(1e-3, 1e-3)};
  const Eigen::VectorXd gamma = Eigen::VectorXd::Constant(10 * links, 2.0);
  for (int k = 0; k < 30; ++k) {
    const Eigen::VectorXd phi = random_chain(gen, links);  // deep inside: λ_min ≫ δ
    Eigen::VectorXd rate(10 * links), out(10 * links);
    for (Eigen::Index j = 0; j < rate.size(); ++j) rate[j] = g(gen);
    BOOST_REQUIRE(min_eigenvalue(phi, links) > 1e-3);
    project_consistent(c, phi, gamma, rate, out);
    BOOST_TEST(matrices_near(out, rate, 0.0));
    // On the boundary (a point mass per link, λ_min = 0) a rate that adds a consistent body
    // raises every λ_min: inward, left unchanged.
    Eigen::VectorXd edge(10 * links);
    for (int i = 0; i < links; ++i) {
      LinkInertia p;
      p.mass = 1.0;
      p.com = Vec3(0.1 * i, 0.2, -0.1);
      edge.segment<10>(10 * i) = inertial_parameters(p);
    }
    const Eigen::VectorXd inward = phi;  // J(edge + h phi) = J(edge) + h J(phi), J(phi) ≻ 0
    project_consistent(c, edge, gamma, inward, out);
    BOOST_TEST(matrices_near(out, inward, 0.0));
  }
}

BOOST_AUTO_TEST_CASE(an_outward_rate_keeps_the_set_invariant_and_the_projection_property) {
  std::mt19937_64 gen(17);
  std::normal_distribution<double> g(0.0, 1.0);
  const int links = 3;
  const Eigen::Vector3d layer(2e-3, 2e-3, 2e-3);
  const ConsistencyProjection c{links, layer};
  Eigen::VectorXd gamma(10 * links);
  for (Eigen::Index j = 0; j < gamma.size(); ++j) gamma[j] = 0.5 + std::abs(g(gen));
  // Explicit Euler on the projected rate with a constant outward y: the estimate slides along
  // the boundary. A step E = J(h·Pr) changes λ_min by vᵀEv ≥ 0 (the normal part is removed at
  // g ≤ 0) plus a second-order term of at most ‖E‖²/gap (gap = λ2 − λ1, eigenvalue perturbation),
  // summed along the run as the tolerance; without the projection the same runs leave the set.
  constexpr double kStep = 1e-5;
  constexpr int kSteps = 4000;
  int projected = 0, left_without = 0;
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd phi = random_chain(gen, links), y(10 * links);
    for (Eigen::Index j = 0; j < y.size(); ++j) y[j] = 3.0 * g(gen);
    const Eigen::VectorXd rate = gamma.cwiseProduct(y);
    Eigen::VectorXd pr(10 * links), free = phi;
    double drift = 0.0;
    for (int s = 0; s < kSteps; ++s) {
      project_consistent(c, phi, gamma, rate, pr);
      if ((pr - rate).norm() > 0.0) ++projected;
      for (int i = 0; i < links; ++i) {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(pseudo_inertia(phi.segment<10>(10 * i)),
                                                          Eigen::EigenvaluesOnly);
        const double gap = es.eigenvalues()[1] - es.eigenvalues()[0];
        const double E = pseudo_inertia(kStep * pr.segment<10>(10 * i)).norm();
        drift += gap > 0.0 ? E * E / gap : E;
      }
      phi += kStep * pr;
      free += kStep * rate;
    }
    BOOST_TEST(min_eigenvalue(phi, links) >= -drift - kRoundoff);
    if (min_eigenvalue(free, links) < -drift - kRoundoff) ++left_without;
    // The property of the proofs: Φ̃ᵀΓ⁻¹Pr{Γy} ≤ Φ̃ᵀy for true values at least δ inside,
    // here random bodies shifted to λ_min ≥ δ.
    project_consistent(c, phi, gamma, rate, pr);
    for (int t = 0; t < 20; ++t) {
      const Eigen::VectorXd truth = consistent_point(random_chain(gen, links), links, 2e-3);
      BOOST_REQUIRE(min_eigenvalue(truth, links) >= 2e-3 - 1e-12);
      const Eigen::VectorXd e = phi - truth;
      BOOST_TEST(e.dot(gamma.cwiseInverse().cwiseProduct(pr)) <= e.dot(y) + 1e-9 * (1 + e.norm()));
    }
  }
  BOOST_TEST(projected > 0);      // the estimates did reach the layer
  BOOST_TEST(left_without > 0);   // and would have left the set without the projection
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(base_coordinates)

// planar3-wall with the law in the coordinates a chain defaults to (base) and the box of (76).
Scenario planar3_base() {
  Scenario sc = load_scenario("planar3-wall");
  sc.controller.parameters = Phi1Coordinates::kAuto;
  sc.controller.phi1_projection = Phi1Projection::kBox;
  return sc;
}

BOOST_AUTO_TEST_CASE(the_base_regressor_gives_the_full_torque) {
  // The identity defining base parameters: Ω_bᵀ(KΦ) = Ω1ᵀΦ for every state and every Φ (not only
  // the true one), on the chain the shipped scenario uses.
  const Scenario sc = planar3_base();
  const ScenarioSetup setup = build_setup(sc);
  const auto robot = law_robot(sc, setup);
  const auto* base = dynamic_cast<const BaseParameterModel*>(robot.get());
  BOOST_REQUIRE(base != nullptr);  // a chain defaults to base coordinates
  BOOST_TEST(robot->num_params() < setup.robot->num_params());
  std::mt19937_64 gen(19);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = robot->dof();
  // Rank-revealing QR's β has entries of O(1); sums of 30 products of O(1)
  constexpr double kTol = 1e-10;
  for (int k = 0; k < 20; ++k) {
    Vec q(n), qd(n), a(n), b(n);
    for (int i = 0; i < n; ++i) {
      q[i] = 3.0 * u(gen);
      qd[i] = u(gen);
      a[i] = u(gen);
      b[i] = u(gen);
    }
    Regressor Wf, Wb;
    setup.robot->regressor(q, qd, a, b, Wf);
    robot->regressor(q, qd, a, b, Wb);
    ParamVec phi(setup.robot->num_params());
    for (Eigen::Index j = 0; j < phi.size(); ++j) phi[j] = u(gen);
    const ParamVec phi_b = base->base().base_from_full * phi;
    BOOST_TEST(matrices_near(Vec(Wb.transpose() * phi_b), Vec(Wf.transpose() * phi), kTol));
    BOOST_TEST(matrices_near(Vec(Wb.transpose() * robot->parameters()),
                             Vec(Wf.transpose() * setup.robot->parameters()), kTol));
  }
}

BOOST_AUTO_TEST_CASE(planar2_keeps_its_closed_form_regressor) {
  const Scenario sc = load_scenario("planar2-wall");
  const ScenarioSetup setup = build_setup(sc);
  BOOST_TEST(law_robot(sc, setup).get() == setup.robot.get());  // the very same model
  const ClosedLoopSpec spec = make_closed_loop(sc, setup, ControllerRequest{"hinf2", "deadzone"});
  BOOST_TEST(spec.plant.robot.get() == setup.robot.get());
  const AdaptiveLaw* law = spec.law->adaptive();
  BOOST_REQUIRE(law != nullptr);
  BOOST_TEST(matrices_near(law->adaptation().phi1_hat0, sc.controller.phi1_hat0, 0.0));
  BOOST_TEST(matrices_near(law->adaptation().Gamma1, sc.controller.Gamma1, 0.0));
}

BOOST_AUTO_TEST_CASE(the_estimate_box_and_gain_are_mapped) {
  const Scenario sc = planar3_base();
  const ScenarioSetup setup = build_setup(sc);
  const ClosedLoopSpec spec = make_closed_loop(sc, setup, ControllerRequest{"hinf2", "deadzone"});
  const auto* base = dynamic_cast<const BaseParameterModel*>(spec.plant.robot.get());
  BOOST_REQUIRE(base != nullptr);
  const AdaptiveLaw* law = spec.law->adaptive();
  BOOST_REQUIRE(law != nullptr);
  const AdaptationSettings& a = law->adaptation();
  const Eigen::MatrixXd& K = base->base().base_from_full;
  // Φ̂_b(0) = K Φ̂1(0); the truth the accounting compares with is KΦ1.
  BOOST_TEST(matrices_near(a.phi1_hat0, Eigen::VectorXd(K * sc.controller.phi1_hat0), kRoundoff));
  BOOST_TEST(matrices_near(Eigen::VectorXd(base->parameters()),
                           Eigen::VectorXd(K * setup.robot->parameters()), kRoundoff));
  // The box holds Φ̂_b(0) and the true base parameters.
  BOOST_TEST(a.phi1_box.contains(a.phi1_hat0));
  BOOST_TEST(a.phi1_box.contains(base->parameters()));
  BOOST_TEST(a.Gamma1.rows() == base->num_params());
}

BOOST_AUTO_TEST_SUITE_END()
