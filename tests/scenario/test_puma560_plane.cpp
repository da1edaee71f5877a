#define BOOST_TEST_MODULE puma560_plane
// The spatial scenario puma560-plane (lib/scenarios/puma560-plane.toml), each part against an
// independent value: its robot is the published table of lib/robots/puma560.toml; its Φ̂1(0) is
// half a physically consistent vector with the table's dynamics (the regressor's null space); its
// gains follow the rule its header states (M(θ(0)) and closed-form bounds); Theorem 1's condition
// 2 on the plane against the closed form ∂z/∂q2 = x cos q1 + y sin q1; and the paper's four laws
// for the whole 20 s horizon with the energy balance at integration-error level.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "common/test_utils.h"
#include "hinfcon/actuator/projection.h"
#include "hinfcon/analysis/conditions/sampled_conditions.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
using namespace hinfcon::conditions;
using hinfcon::test::kRoundoff;
using hinfcon::test::uniform;

namespace {

constexpr int kLinks = 6;
// The file's gain rule: one bandwidth ω for every direction of M σ̇ = −K σ at the start.
constexpr double kOmega = 20.0;
// K and K_R are written to 6 significant digits: half a unit of the last digit, relative.
constexpr double kPrinted = 5e-6;
// Samples on Ψ = 0 are solved by Newton to |Ψ| ≤ 1e-9 at worst (sampled_conditions.cpp); the
// polish onto the singular set converges to |F| ≤ 1e-14.
constexpr double kOnManifold = 1e-9;
constexpr double kSingular = 1e-9;
// The closed loop keeps Ψ = 0 by solving θ² at every evaluation (coordinate partitioning).
constexpr double kLoopPsi = 1e-9;

std::string robot_file() {
  return (std::filesystem::path(HINFCON_SOURCE_DIR) / "lib" / "robots" / "puma560.toml").string();
}

Vec random_vec(int n, double lo, double hi) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
  return v;
}

// ∂z/∂q2 of any point p of links 2..6 in closed form: joint 2's axis z1 = (sin q1, −cos q1, 0)
// passes through the base origin (a1 = d1 = 0), so ż = (z1 × p)_z q̇2 = (x cos q1 + y sin q1) q̇2.
double dz_dq2(const RobotModel& robot, const Vec& q) {
  TaskKinematics k;
  robot.kinematics(q, Vec::Zero(q.size()), k);
  return k.p.x() * std::cos(q[0]) + k.p.y() * std::sin(q[0]);
}

double lambda_min(const Mat& A) {
  return Eigen::SelfAdjointEigenSolver<Mat>(A).eigenvalues().minCoeff();
}

}  // namespace

BOOST_AUTO_TEST_SUITE(scenario)

BOOST_AUTO_TEST_CASE(robot_is_the_published_table) {
  // The scenario copies [robot] of lib/robots/puma560.toml (a scenario cannot include a file).
  const Scenario sc = load_scenario("puma560-plane");
  const RobotFile published = load_robot_file(robot_file());
  const DhTable &a = sc.robot.dh, &b = published.robot.dh;
  BOOST_TEST(a.name == b.name);
  BOOST_TEST((a.convention == b.convention));
  BOOST_TEST((a.gravity == b.gravity));
  BOOST_REQUIRE(a.rows.size() == b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    BOOST_TEST_CONTEXT("link " << i + 1) {
      BOOST_TEST(a.rows[i].a == b.rows[i].a);
      BOOST_TEST(a.rows[i].alpha == b.rows[i].alpha);
      BOOST_TEST(a.rows[i].d == b.rows[i].d);
      BOOST_TEST(a.rows[i].theta_offset == b.rows[i].theta_offset);
      BOOST_TEST(a.rows[i].link.mass == b.rows[i].link.mass);
      BOOST_TEST((a.rows[i].link.com == b.rows[i].link.com));
      BOOST_TEST((a.rows[i].link.inertia == b.rows[i].link.inertia));
    }
  }
}

BOOST_AUTO_TEST_CASE(phi1_hat0_is_half_a_consistent_twin_of_the_table) {
  const Scenario sc = load_scenario("puma560-plane");
  const ScenarioSetup setup = build_setup(sc);
  const Eigen::VectorXd phi = setup.robot->parameters();
  const Eigen::VectorXd twin = 2.0 * sc.controller.phi1_hat0;
  // The published links 1 and 3 are not physically consistent; the twin is, strictly, everywhere.
  const Eigen::VectorXd published = pseudo_inertia_min_eigenvalues(phi, kLinks);
  BOOST_TEST(published[0] < 0.0);
  BOOST_TEST(published[2] < 0.0);
  BOOST_TEST(pseudo_inertia_min_eigenvalues(twin, kLinks).minCoeff() > 0.0);
  // The construction the file states: 0.01 (e_Ixx3 + e_Izz3 − e_Iyy1) and link 1's parameters
  // that no torque depends on (order m, mc, Ixx, Ixy, Ixz, Iyy, Iyz, Izz per link).
  Eigen::VectorXd stated = phi;
  stated.head(10) << 1.0, 0.0, 0.0, 0.0, 0.34, 0.0, 0.0, 0.34, 0.0, 0.34;
  stated[24] += 0.01;
  stated[29] += 0.01;
  BOOST_TEST(test::matrices_near(twin, stated, kRoundoff));
  // Same M, C, G: Ω1ᵀ(Φ1' − Φ1) = 0 for any (q, q̇, a, b), relative to Ω1ᵀΦ1 (round-off of sums
  // of O(10) products).
  for (int trial = 0; trial < 20; ++trial) {
    const Vec q = random_vec(kLinks, -3, 3), qd = random_vec(kLinks, -2, 2);
    const Vec x = random_vec(kLinks, -2, 2), y = random_vec(kLinks, -2, 2);
    Regressor W;
    setup.robot->regressor(q, qd, x, y, W);
    const Eigen::VectorXd tau = W.transpose() * phi, diff = W.transpose() * (twin - phi);
    BOOST_TEST(diff.lpNorm<Eigen::Infinity>() <= 1e-13 * (1.0 + tau.lpNorm<Eigen::Infinity>()));
  }
  // Not the table itself (for which the check above would be empty).
  BOOST_TEST((twin - phi).norm() > 0.5);
}

BOOST_AUTO_TEST_CASE(gains_follow_the_stated_rule) {
  const Scenario sc = load_scenario("puma560-plane");
  const ScenarioSetup setup = build_setup(sc);
  const ControllerSpec& c = sc.controller;
  Mat M0;
  setup.robot->mass_matrix(setup.q0, M0);
  // θ(0) of the header.
  BOOST_TEST(std::abs(setup.q0[1] - 0.792695) < 1e-6);
  // K = K_R = ω M(θ(0)) to the printed digits (entries below 1e-12 were written as 0).
  BOOST_TEST(test::matrices_near(c.K, c.K_R, 0.0));
  for (int i = 0; i < kLinks; ++i)
    for (int j = 0; j < kLinks; ++j)
      BOOST_TEST(std::abs(c.K(i, j) - kOmega * M0(i, j)) <=
                     kPrinted * std::abs(kOmega * M0(i, j)) + 1e-12,
                 "K(" << i + 1 << "," << j + 1 << ") = " << c.K(i, j)
                      << ", 20 M = " << kOmega * M0(i, j));
  // Each isotropic term of R⁻¹ (89), (103) at most ω λ_min(M(θ(0))) / 2.
  const double cap = 0.5 * kOmega * lambda_min(M0);
  BOOST_TEST(std::abs(lambda_min(M0) - 3.95e-5) < 0.01e-5);  // the figure the header quotes
  const double a1 = 1.0 + c.alpha;
  BOOST_TEST(2.0 * a1 * a1 / (c.gamma_hinf1[0] * c.gamma_hinf1[0]) <= cap);
  BOOST_TEST(1.0 / (c.gamma_hinf1[2] * c.gamma_hinf1[2]) <= cap);
  BOOST_TEST(1.0 / (c.gamma_hinf2[1] * c.gamma_hinf2[1]) <= cap);
  // (91) holds by a wide margin: γ1² > (1+α)/2.
  BOOST_TEST(c.gamma_hinf1[0] * c.gamma_hinf1[0] > a1 / 2.0);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(conditions)

BOOST_AUTO_TEST_CASE(condition2_is_the_closed_form_of_dz_dq2) {
  // θ¹ = (q1, q3, q4, q5, q6), θ² = q2: J2 = ∂z/∂q2 = x cos q1 + y sin q1 (dz_dq2), singular
  // where the tool point crosses the vertical plane through joint 2's axis.
  const Scenario sc = load_scenario("puma560-plane");
  const ScenarioSetup setup = build_setup(sc);
  const ConditionsOptions o = conditions_options(sc, setup);
  BOOST_TEST(o.partition.dependent == std::vector<int>{1});
  SampleOptions so;
  so.partition = o.partition;
  so.samples = 200;
  const SampledManifold man = sample_manifold(*setup.constraint, setup.q0, so);
  BOOST_TEST(man.samples.size() > 20u);
  const SampledConditionsReport r =
      check_sampled_conditions(*setup.robot, *setup.constraint, man, o);
  for (size_t i = 0; i < man.samples.size(); ++i) {
    const Vec& q = man.samples[i].q;
    TaskKinematics k;
    setup.robot->kinematics(q, Vec::Zero(6), k);
    BOOST_TEST(std::abs(k.p.z() + 0.11) < kOnManifold);
    BOOST_TEST(std::abs(r.points[i].c2.margin - std::abs(dz_dq2(*setup.robot, q))) < kRoundoff);
  }
  BOOST_TEST(!r.c2_holds);
  BOOST_TEST_REQUIRE(!r.singular.empty());
  for (const SingularPoint& p : r.singular) {
    TaskKinematics k;
    setup.robot->kinematics(p.q, Vec::Zero(6), k);
    BOOST_TEST(std::abs(k.p.z() + 0.11) < kOnManifold);
    BOOST_TEST(std::abs(dz_dq2(*setup.robot, p.q)) < kSingular);
  }
  // Along the desired path the margin is the closed form's minimum over the path samples (the
  // check refines in t, so it may find a little less) and at least the 0.52 the file states.
  const SampledPath path =
      check_sampled_path(*setup.robot, *setup.constraint, *setup.desired, sc.numerics.T, o);
  BOOST_TEST(path.on_constraint);
  double sampled = INFINITY;
  for (const Vec& q : path.theta) sampled = std::min(sampled, std::abs(dz_dq2(*setup.robot, q)));
  BOOST_TEST(path.min_margin <= sampled + kRoundoff);
  BOOST_TEST(path.min_margin > sampled - 1e-6);
  BOOST_TEST(path.min_margin >= 0.52);
  // Condition 3 at the true Φ1 and at Φ̂1(0): (1+α)I + κM ≻ 0, M ≻ 0 on the samples.
  BOOST_TEST(r.at_true.value() > 1.0 + o.alpha - 1e-9);
  BOOST_TEST(r.at_hat0.value() > 1.0 + o.alpha - 1e-9);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(closed_loop)

// The horizon of every run: the scenario's.
constexpr double kHorizon = 20.0;

Trajectory run(const std::string& controller, const std::string& actuator, double tol_scale) {
  const Scenario sc = load_scenario("puma560-plane");
  ScenarioSetup s = build_setup(sc);
  BOOST_REQUIRE_EQUAL(s.options.T, kHorizon);
  s.options.rtol *= tol_scale;
  s.options.atol *= tol_scale;
  Simulator sim(make_closed_loop(sc, s, ControllerRequest{controller, actuator, false}), s.options);
  return sim.run(s.q0, s.qd0);
}

// E(t) = S(t) − S(0) − ∫Ṡ_pred is an identity (sim/accounting.h), so E is integration error.
// Measured at rtol 1e-8 over 20 s: 5.6e-8 (adaptive, ideal) to 1.9e-7 (hinf1), with storages up
// to 4.6e2 J (the ½Φ̃1ᵀΓ1⁻¹Φ̃1 of the scaled-down Γ1). The bound is 2.5 times the largest (the
// README's factor 2–3 when the step sequence changes); the sharp check is its fall with the
// tolerance (the next case).
constexpr double kEnergyBalanceTol = 5e-7;

BOOST_AUTO_TEST_CASE(puma560_plane_runs_the_four_laws_for_20_s) {
  // As planar3-wall's test: Section III on the ideal actuator, the others on the dead-zone they
  // invert; the whole horizon, the constraint kept, a positive loop slope (condition 3 along the
  // run), the energy balance, D ≤ 0 for (79), (96), (107) and Φ̂1 consistent at every sample.
  for (const auto& [c, a] : std::vector<std::pair<std::string, std::string>>{
           {"adaptive", "ideal"}, {"adaptive-inverse", "deadzone"}, {"hinf1", "deadzone"},
           {"hinf2", "deadzone"}}) {
    const Trajectory traj = run(c, a, 1.0);
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(!traj.stopped_early, traj.stop_message);
      BOOST_TEST(traj.rows.back()[traj.column("t")] == kHorizon);
      BOOST_TEST(traj.max_abs("psi1") <= kLoopPsi);
      double slope_min = INFINITY;
      for (double v : traj.series("loop_slope")) slope_min = std::min(slope_min, v);
      BOOST_TEST(slope_min > 0.0);
      BOOST_TEST(traj.max_abs("energy_balance") <= kEnergyBalanceTol);
      if (c != "adaptive") {
        double d_max = -INFINITY;
        for (double v : traj.series("dissipation_residual")) d_max = std::max(d_max, v);
        BOOST_TEST(d_max <= kEnergyBalanceTol);
      }
      // Pseudo-inertias ⪰ 0 to the integration error of the estimate (rtol 1e-8 of entries up to
      // 10; the wrist's are 1e-5).
      const int c0 = traj.column("phi1_hat1");
      double lam_min = INFINITY;
      for (const auto& row : traj.rows) {
        Eigen::VectorXd phi(10 * kLinks);
        for (int k = 0; k < 10 * kLinks; ++k) phi[k] = row[c0 + k];
        lam_min = std::min(lam_min, pseudo_inertia_min_eigenvalues(phi, kLinks).minCoeff());
      }
      BOOST_TEST(lam_min >= -1e-8);
    }
  }
}

BOOST_AUTO_TEST_CASE(puma560_plane_energy_balance_falls_with_the_tolerance) {
  // Integration error, not a modelling error: ten times tighter tolerances, E smaller by more
  // than √10 (the energy_balance_claim's rule; measured 5.6e-8 → 6.3e-9 for adaptive on ideal,
  // and for hinf2 1.6e-7 → 1.5e-8).
  for (const auto& [c, a] : std::vector<std::pair<std::string, std::string>>{
           {"adaptive", "ideal"}, {"hinf2", "deadzone"}}) {
    const double loose = run(c, a, 1.0).max_abs("energy_balance");
    const Trajectory tight = run(c, a, 0.1);
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(!tight.stopped_early, tight.stop_message);
      BOOST_TEST(tight.max_abs("energy_balance") * std::sqrt(10.0) <= loose,
                 "rtol 1e-8: " << loose << ", 1e-9: " << tight.max_abs("energy_balance"));
    }
  }
}

BOOST_AUTO_TEST_CASE(puma560_plane_hinf2_folds_with_a_small_gamma_phi1) {
  // The header's evidence for gamma(Phi1~): at 10 (50 shipped) hinf2's force loop folds at
  // t = 2.7011 s, the physical root meeting the spurious one of the loop, quadratic through
  // Ω1ᵀΩ1σ/γ²; the stop is a fold certified by interval enclosures (no positive-slope root
  // continues it), with the slope collapsed from 17 at t = 0.
  Scenario sc = load_scenario("puma560-plane");
  sc.controller.gamma_hinf2[0] = 10.0;
  ScenarioSetup s = build_setup(sc);
  s.options.T = 3.0;
  Simulator sim(make_closed_loop(sc, s, ControllerRequest{"hinf2", "deadzone", false}), s.options);
  const Trajectory traj = sim.run(s.q0, s.qd0);
  BOOST_REQUIRE(traj.stopped_early);
  BOOST_TEST(is_fold(traj.stop.kind), traj.stop_message);
  BOOST_TEST(traj.stop.certified);
  // The fold's time, measured 2.701094 s in the 20 s run; the step sequence of a 3 s run differs
  // (its first step depends on T), the located fold by far less than 1e-4 s.
  BOOST_TEST(std::abs(traj.stop_time - 2.7011) < 1e-4, traj.stop_time);
  const double slope_start = traj.rows.front()[traj.column("loop_slope")];
  const double slope_last = traj.rows.back()[traj.column("loop_slope")];
  BOOST_TEST(slope_start > 10.0);
  BOOST_TEST(slope_last < 1e-2 * slope_start);
}

BOOST_AUTO_TEST_SUITE_END()
