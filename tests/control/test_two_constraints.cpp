#define BOOST_TEST_MODULE two_constraints
// The controllers with more than one constraint (m = 2): the built-in planar3 arm (n = 3, G = 0)
// with two smooth joint-space constraints, so r = n − m = 1 independent joint (θ1) and θ² = (θ2, θ3).
// Every other test runs m = 1; these reach the m > 1 code paths in closed loop: the per-constraint
// regressor split Ω1 = Ω1⁰ + Σ_j Δλ_j Ω1ʲ and ∂τ/∂λ_j (controller.cpp), SmallSolver's LU branch
// (J2, J M⁻¹ Jᵀ and the loop Jacobian, 2×2), solve_dependent's m > 1 Newton and lagrangian_basis
// with m = 2. The robot, gains, actuators and boxes are those of planar3-wall; only the constraint,
// the partition, the desired motion and λ_d (two components, with a step) are replaced here.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
using hinfcon::test::kCentralStep;
using hinfcon::test::kRoundoff;
using hinfcon::test::matrices_near;
using hinfcon::test::uniform;

namespace {

// Ψ(θ) = g(θ) − g(θ_ref), two constraints on the three joints (angles in rad, Ψ in rad):
//   g0 = sin θ2 + a cos θ3 − b sin θ1,
//   g1 = θ3 + c sin(θ1 + θ2) − d θ1²,
// with (θ1, θ2, θ3) = (q0, q1, q2). J2 = ∂Ψ/∂(θ2, θ3) = [cos θ2, −a sin θ3; c cos(θ1+θ2), 1] is a
// full 2×2 (not diagonal, not symmetric), det J2 = cos θ2 + a c sin θ3 cos(θ1+θ2) ≈ 0.5 on the
// motion below, and Ψ has second derivatives in every joint (J̇ ≠ 0).
constexpr double kA = 0.3, kB = 0.4, kC = 0.4, kD = 0.2;

struct TwoJointConstraints {
  double c0 = 0.0, c1 = 0.0;  // g(θ_ref)
  template <class T>
  void operator()(const T* q, T* psi) const {
    using std::cos;
    using std::sin;
    psi[0] = sin(q[1]) + lift<T>(kA) * cos(q[2]) - lift<T>(kB) * sin(q[0]) - lift<T>(c0);
    psi[1] = q[2] + lift<T>(kC) * sin(q[0] + q[1]) - lift<T>(kD) * q[0] * q[0] - lift<T>(c1);
  }
};

// The same constraint's J and J̇ by hand, for the plant check below (independent of the Jets).
void closed_form(const Vec& q, const Vec& qd, MatCN& J, MatCN& Jd) {
  const double s01 = std::sin(q[0] + q[1]), c01 = std::cos(q[0] + q[1]), w01 = qd[0] + qd[1];
  J.resize(2, 3);
  Jd.resize(2, 3);
  J << -kB * std::cos(q[0]), std::cos(q[1]), -kA * std::sin(q[2]),  //
      kC * c01 - 2.0 * kD * q[0], kC * c01, 1.0;
  Jd << kB * std::sin(q[0]) * qd[0], -std::sin(q[1]) * qd[1], -kA * std::cos(q[2]) * qd[2],  //
      -kC * s01 * w01 - 2.0 * kD * qd[0], -kC * s01 * w01, 0.0;
}

Vec ref_q() {
  Vec q(3);
  q << 0.0, 0.9, 0.8;  // planar3-wall's guess
  return q;
}

std::shared_ptr<const Constraint> two_constraints() {
  TwoJointConstraints f;
  const Vec q = ref_q();
  f.c0 = std::sin(q[1]) + kA * std::cos(q[2]) - kB * std::sin(q[0]);
  f.c1 = q[2] + kC * std::sin(q[0] + q[1]) - kD * q[0] * q[0];
  return std::make_shared<JointSpaceConstraint<TwoJointConstraints, 3, 2>>(
      f, "two-joint", "two smooth joint-space constraints on planar3 (test)");
}

const Partition kPartition{{0}, {1, 2}};  // θ¹ = θ1, θ² = (θ2, θ3)

struct Case {
  Scenario sc;
  ScenarioSetup st;
};

// planar3-wall with the constraint, partition, desired motion, λ_d and start replaced.
Case make_case(double T) {
  Case c;
  c.sc = load_scenario("planar3-wall");
  // planar3-wall's controller before issue 20, which the measured values below are of: the 30
  // chain parameters with the box of (76), Γ1 = 2 I unscaled, γ(Φ̃1) = 2.
  ControllerSpec& ctl = c.sc.controller;
  ctl.parameters = Phi1Coordinates::kFull;
  ctl.phi1_projection = Phi1Projection::kBox;
  ctl.Gamma1_nominal_scaling = false;
  ctl.gamma_hinf1 = Eigen::Vector3d(1.5, 2.0, 1.0);
  ctl.gamma_hinf2 = Eigen::Vector2d(2.0, 1.0);
  c.st = build_setup(c.sc);
  ScenarioSetup& st = c.st;
  st.constraint = two_constraints();
  st.partition = kPartition;
  // θ1_d(t) = 0.2 sin(π t / 2) (planar3-wall's θ1_d); θ2_d, θ3_d from Ψ = 0 (the joint form of
  // DesiredTrajectory).
  JointMotionSpec joint;
  joint.offset = Eigen::VectorXd::Constant(1, 0.0);
  joint.amplitude = Eigen::VectorXd::Constant(1, 0.2);
  joint.omega = Eigen::VectorXd::Constant(1, M_PI / 2);
  joint.phase = Eigen::VectorXd::Constant(1, 0.0);
  // λ_d (rad-scaled Ψ, so N·m) steps at 0.5 s in both components: the restart of an m = 2 loop.
  LambdaSchedule lam;
  lam.time = {0.0, 0.5};
  VecC l0(2), l1(2);
  l0 << -5.0, 3.0;
  l1 << -6.0, 2.0;
  lam.value = {l0, l1};
  st.desired = std::make_shared<DesiredTrajectory>(st.constraint, st.partition, joint, lam, ref_q());
  // Start off the desired motion: θ1(0) = θ1_d(0) + 0.02 rad, θ² put on Ψ = 0 by solve_dependent
  // (m > 1 Newton), θ̇1(0) = θ̇1_d(0) and θ̇² tangent (13). A larger start error (θ1 off by 0.05 rad
  // and at rest, θ̇1_d(0) = 0.31 rad/s) drives the H∞ laws into a fold of the force loop within
  // 3 ms and the plain adaptive law to a vanishing loop slope (Theorem 1, condition 3) at 0.4 s:
  // this test is about the m = 2 code paths, not about the basin of the laws.
  DesiredState d0;
  st.desired->evaluate(0.0, d0);
  st.q0 = d0.theta;
  st.q0[0] += 0.02;
  solve_dependent(*st.constraint, st.partition, st.q0);
  st.qd0 = d0.theta_dot;
  {
    VecC psi;
    MatCN J;
    st.constraint->value_and_jacobian(st.q0, psi, J);
    dependent_velocity(st.partition, J, st.qd0);
  }
  st.options.T = T;
  // The runs take about 400 steps; a broken loop solve that shrinks the steps stops here (a
  // failure) instead of crawling through 500000 steps per interval.
  st.options.max_steps = 5000;
  return c;
}

// M, C, G of the robot model and the closed-form J, J̇ at (θ, θ̇).
struct PlantTerms {
  Mat M, C;
  Vec G;
  MatCN J, Jd;
};
PlantTerms plant_terms(const RobotModel& robot, const Vec& q, const Vec& qd) {
  PlantTerms p;
  robot.mass_matrix(q, p.M);
  robot.coriolis(q, qd, p.C);
  robot.gravity(q, p.G);
  closed_form(q, qd, p.J, p.Jd);
  return p;
}

// The plant's multiplier for torque τ, computed here from the robot model and the closed-form J,
// J̇ (not the simulator's factorisation): A λ = −J̇θ̇ − J M⁻¹(τ − Cθ̇ − G), A = J M⁻¹ Jᵀ. Also
// returns the condition number of A (2-norm) for the tolerance.
Eigen::Vector2d plant_multiplier(const RobotModel& robot, const Vec& q, const Vec& qd,
                                 const Vec& tau, double* condA = nullptr) {
  const PlantTerms p = plant_terms(robot, q, qd);
  const Eigen::Matrix3d M = p.M;
  const Eigen::Matrix<double, 2, 3> Jf = p.J, Jdf = p.Jd;
  const Eigen::Matrix3d Minv = M.inverse();
  const Eigen::Matrix2d A = Jf * Minv * Jf.transpose();
  const Eigen::Vector3d rest = Eigen::Vector3d(tau) - Eigen::Matrix3d(p.C) * Eigen::Vector3d(qd) -
                               Eigen::Vector3d(p.G);
  const Eigen::Vector2d rhs = -Jdf * Eigen::Vector3d(qd) - Jf * Minv * rest;
  if (condA) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(A);
    *condA = es.eigenvalues()[1] / es.eigenvalues()[0];
  }
  return A.fullPivLu().solve(rhs);
}

}  // namespace

BOOST_AUTO_TEST_CASE(constraint_jacobians_and_lagrangian_basis_with_two_constraints) {
  const auto con = two_constraints();
  const auto robot = make_case(1.0).st.robot;
  BOOST_TEST(con->num_constraints() == 2);
  for (int trial = 0; trial < 10; ++trial) {
    Vec q(3), qd(3);
    q << uniform(-0.3, 0.3), uniform(0.6, 1.2), uniform(0.5, 1.1);
    qd << uniform(-2, 2), uniform(-2, 2), uniform(-2, 2);
    // solve_dependent, m > 1 branch: θ² onto Ψ = 0 with θ¹ kept (tol 1e-13 is its own).
    const double theta1 = q[0];
    solve_dependent(*con, kPartition, q);
    BOOST_TEST(q[0] == theta1);
    {
      VecC psi;
      MatCN J0;
      con->value_and_jacobian(q, psi, J0);
      dependent_velocity(kPartition, J0, qd);  // (13), θ̇¹ kept
    }
    ConstraintEval e;
    con->evaluate(q, qd, e);
    BOOST_TEST(e.psi.lpNorm<Eigen::Infinity>() <= 1e-13);
    // The Jets against the closed form (both exact: round-off on O(1) entries).
    MatCN J, Jd;
    closed_form(q, qd, J, Jd);
    BOOST_TEST(matrices_near(e.J, J, kRoundoff));
    BOOST_TEST(matrices_near(e.J_dot, Jd, kRoundoff));
    BOOST_TEST((e.J * qd).lpNorm<Eigen::Infinity>() <= kRoundoff);  // (13)
    // (15), (16): J L = 0 and Lᵀ Jᵀ = 0; L̇ from differentiating J L = 0: J̇ L + J L̇ = 0.
    Mat L, Ld;
    lagrangian_basis(kPartition, e, L, Ld);
    BOOST_TEST(L.rows() == 3);
    BOOST_TEST(L.cols() == 1);
    BOOST_TEST(L(0, 0) == 1.0);
    BOOST_TEST(matrices_near(e.J * L, Eigen::MatrixXd::Zero(2, 1), kRoundoff));
    BOOST_TEST(matrices_near(L.transpose() * e.J.transpose(), Eigen::MatrixXd::Zero(1, 2),
                             kRoundoff));
    BOOST_TEST(matrices_near(e.J_dot * L + e.J * Ld, Eigen::MatrixXd::Zero(2, 1), kRoundoff));
    // θ̇ = L θ̇¹ on the manifold.
    BOOST_TEST(matrices_near(L * qd.head(1), qd, kRoundoff));
    // L̇ against central differences of L(θ ± h θ̇) (L is defined off the manifold too). h =
    // kCentralStep: truncation h²|L'''||θ̇|³/6 ≲ 1e-9 with |θ̇| ≤ 4, round-off ε|L|/h ≈ 4e-11.
    const double h = kCentralStep;
    ConstraintEval ep, em;
    con->evaluate(q + h * qd, qd, ep);
    con->evaluate(q - h * qd, qd, em);
    Mat Lp, Lm, dummy;
    lagrangian_basis(kPartition, ep, Lp, dummy);
    lagrangian_basis(kPartition, em, Lm, dummy);
    BOOST_TEST(matrices_near(Ld, (Lp - Lm) / (2.0 * h), 1e-8));
    // (20)–(22) with m = 2: the reduced model has size r = 1 and M1 > 0.
    Mat Mm, Cm;
    Vec G;
    robot->mass_matrix(q, Mm);
    robot->coriolis(q, qd, Cm);
    robot->gravity(q, G);
    ReducedModel red;
    reduced_model(L, Ld, Mm, Cm, G, red);
    BOOST_TEST(red.M1.rows() == 1);
    BOOST_TEST(red.M1(0, 0) > 0.0);
  }
}

namespace {

constexpr double kT = 1.0;         // s, across the λ_d step at 0.5 s
constexpr double kLambdaStep = 0.5;

// The law of a run, forwarded unchanged, except that the force loop's start (multiplier_guess)
// can be set: solve_instant at a recorded state without continuation starts from λ_d, which on
// these H∞ loops lies nearer the spurious root (slope < 0, 0.3 N·m from the physical one) than the
// physical root; the run itself continues the root in time. Unseeded it is the law itself. It
// also counts torque evaluations: a run takes about 4e3; past kTorqueBudget (a loop solve that
// no longer converges, CVODE shrinking its steps) the run stops with a ConfigError instead of
// crawling on for many minutes.
constexpr long kTorqueBudget = 200000;
class SeededLaw final : public Law {
 public:
  explicit SeededLaw(const Law& base) : b_(base) {}
  void seed(const VecC& l) { seed_ = l; }
  std::string name() const override { return b_.name(); }
  int num_states() const override { return b_.num_states(); }
  void initial_states(const Measurement& m0, const VecC& l0, double* z0) const override {
    b_.initial_states(m0, l0, z0);
  }
  bool command_depends_on_force() const override { return b_.command_depends_on_force(); }
  bool multiplier_guess(const Measurement& m, VecC& l) const override {
    if (seed_.size() == 0) return b_.multiplier_guess(m, l);
    l = seed_;
    return true;
  }
  std::unique_ptr<LawWorkspace> make_workspace() const override { return b_.make_workspace(); }
  void prepare(const Measurement& m, LawWorkspace& w) const override { b_.prepare(m, w); }
  bool command(const Measurement& m, LawWorkspace& w, const VecC& l, Vec& u,
               MatNC* du) const override {
    count();
    return b_.command(m, w, l, u, du);
  }
  long calls() const { return calls_; }
  void rates(const Measurement& m, LawWorkspace& w, double* zd) const override {
    b_.rates(m, w, zd);
  }
  std::vector<double> breakpoints(double T) const override { return b_.breakpoints(T); }
  const AdaptiveLaw* adaptive() const override { return b_.adaptive(); }
  void declare_signals(Columns& c) const override { b_.declare_signals(c); }
  void signals(const Measurement& m, LawWorkspace& w, double* out) const override {
    b_.signals(m, w, out);
  }

 private:
  void count() const {
    if (++calls_ > kTorqueBudget)
      throw ConfigError("test: more than " + std::to_string(kTorqueBudget) +
                        " torque evaluations (the loop solve no longer converges)");
  }
  const Law& b_;
  VecC seed_;
  mutable long calls_ = 0;  // one thread
};

// One closed-loop run per law, kept with its law and simulator for the instants re-solved below.
struct Run {
  Case cs;
  ClosedLoopSpec loop;                // the law and the plant with its actuator
  std::unique_ptr<SeededLaw> seeded;  // what the simulator runs: the law, forwarded
  std::unique_ptr<Simulator> sim;
  Trajectory tr;
  double wall_s = 0.0;
};

Run& cached_run(const std::string& c, const std::string& a) {
  static std::map<std::string, std::unique_ptr<Run>> cache;
  const std::string key = c + "/" + a;
  auto it = cache.find(key);
  if (it == cache.end()) {
    auto r = std::make_unique<Run>();
    r->cs = make_case(kT);
    r->loop = make_closed_loop(r->cs.sc, r->cs.st, ControllerRequest{c, a, false});
    r->seeded = std::make_unique<SeededLaw>(*r->loop.law);
    r->sim = std::make_unique<Simulator>(r->loop.plant, *r->seeded, r->cs.st.options);
    const auto t0 = std::chrono::steady_clock::now();
    r->tr = r->sim->run(r->cs.st.q0, r->cs.st.qd0);
    r->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    BOOST_TEST_MESSAGE(key << ": " << r->tr.rows.size() << " rows, " << r->tr.stats.steps
                           << " steps, " << r->tr.stats.events << " events, "
                           << r->seeded->calls() << " torque calls, " << r->wall_s
                           << " s, max |E| = " << r->tr.max_abs("energy_balance"));
    it = cache.emplace(key, std::move(r)).first;
  }
  return *it->second;
}

// Every law with the actuators it is meant for, and the uncompensated dead-zone of Section III.
const std::vector<std::pair<std::string, std::string>> kRuns = {
    {"hinf2", "deadzone"}, {"hinf1", "deadzone"}, {"adaptive-inverse", "deadzone"},
    {"adaptive", "ideal"}, {"adaptive", "deadzone"}};

// The recorded instants re-solved below (not on the λ_d step, where the recording is one-sided).
const std::vector<double> kInstants = {0.1, 0.27, 0.45, 0.62, 0.81, 1.0};

// Re-solves the recorded row at time t through Simulator::solve_instant: y = [θ1, θ̇1, z] with z
// rebuilt from the recorded μ, Φ̂1 and Φ̂2 (the law's state layout μ, Φ̂1, Φ̂2, accounting for
// the ideal and dead-zone actuators in continuous mode; the 6 accounting states do not enter τ
// and are set to 0). A wrong layout would not reproduce the recorded λ and τ, which the callers
// check. The loop is solved afresh (no continuation), on the branch of the recorded θ², by Newton
// from the recorded λ moved by (+0.02, −0.02) N·m (SeededLaw), so that the 2×2 Newton of the
// simulator has work to do. Instants after the λ_d step use the run's simulator (its segment
// started there), earlier ones a fresh simulator of the same law (segment from 0).
const std::vector<double>& recorded_row(const Run& r, double t) {
  const std::vector<double>* best = nullptr;
  for (const auto& row : r.tr.rows)
    if (!best || std::abs(row[0] - t) < std::abs((*best)[0] - t)) best = &row;
  BOOST_REQUIRE(best);
  BOOST_REQUIRE(std::abs((*best)[0] - t) < 1e-9);
  return *best;
}

void resolve_recorded(Run& r, double t, Simulator::Instant& in) {
  const Trajectory& tr = r.tr;
  const std::vector<double>& row = recorded_row(r, t);
  const AdaptiveLaw* ac = r.loop.law->adaptive();
  BOOST_REQUIRE(ac);
  const int n = 3, p = r.cs.st.robot->num_params(), n2 = ac->num_phi2();
  BOOST_REQUIRE(r.sim->closed_loop().num_states() == n + p + n2 + 6);
  std::vector<double> y;
  y.push_back(row[tr.column("theta1")]);
  y.push_back(row[tr.column("theta_dot1")]);
  for (int i = 0; i < n; ++i) y.push_back(row[tr.column("mu" + std::to_string(i + 1))]);
  for (int i = 0; i < p; ++i) y.push_back(row[tr.column("phi1_hat" + std::to_string(i + 1))]);
  for (int i = 0; i < n2; ++i) y.push_back(row[tr.column("phi2_hat" + std::to_string(i + 1))]);
  y.resize(static_cast<size_t>(r.sim->state_size()), 0.0);
  Vec q(n);
  for (int i = 0; i < n; ++i) q[i] = row[tr.column("theta" + std::to_string(i + 1))];
  VecC start(2);
  start << row[tr.column("lambda1")] + 0.02, row[tr.column("lambda2")] - 0.02;
  r.seeded->seed(start);
  std::unique_ptr<Simulator> fresh;
  Simulator* sim = r.sim.get();
  if (t < kLambdaStep) {
    fresh = std::make_unique<Simulator>(r.loop.plant, *r.seeded, r.cs.st.options);
    sim = fresh.get();
  }
  sim->set_continuation(q);
  sim->solve_instant(t, y.data(), in);
  BOOST_TEST(in.loop_iterations >= 1);  // it did start away from the root (affine loops: 1 step)
  // The instant owns what the law reads (Measurement's LawStates, issue 18): y is spoilt here and
  // freed on return, and the callers' later torque() calls at trial λ (differences, ∂τ/∂λ)
  // must still see the recorded states.
  std::fill(y.begin(), y.end(), std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

// E(t) is an identity (paper/NOTES.md: S(t) − S(0) − ∫Ṡ_pred), so what remains is integration
// error. Measured over the 1 s runs at planar3-wall's rtol 1e-8, atol 1e-10: max |E| = 1.0e-9
// (hinf2) to 6.0e-9 (adaptive, ideal); at rtol 1e-9, atol 1e-11: 1.6e-10 to 1.2e-9. The bounds
// are about three times the largest, the first the same as the m = 1 test's at rtol 1e-8
// (test_controllers.cpp); a modelling error (a wrong Ω1ʲ, a dropped term of Ṡ) gives E of order
// 1e-4 and more.
constexpr double kEnergyBalanceTol = 2e-8;
constexpr double kEnergyBalanceTolTight = 4e-9;

BOOST_AUTO_TEST_CASE(closed_loop_with_two_constraints_keeps_both_and_balances_energy) {
  for (const auto& [c, a] : kRuns) {
    const Trajectory& tr = cached_run(c, a).tr;
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(!tr.stopped_early, tr.stop_message);
      BOOST_REQUIRE(!tr.rows.empty());
      BOOST_TEST(tr.rows.back()[0] == kT);
      // Coordinate partitioning: θ² solved to 1e-13 and θ̇² = −J2⁻¹J1θ̇¹ at every evaluation
      // (measured: |Ψ| ≤ 1e-13, |J θ̇| ≤ 3e-17; the loop residual ≤ 6e-12, its tolerance
      // loop_tol (1 + |λ|) = 7e-12 at |λ| ≤ 6).
      for (const char* col : {"psi1", "psi2"}) BOOST_TEST(tr.max_abs(col) <= 1e-9, col);
      for (const char* col : {"psi_dot1", "psi_dot2"}) BOOST_TEST(tr.max_abs(col) <= 1e-12, col);
      BOOST_TEST(tr.max_abs("loop_residual") <= 1e-10);
      BOOST_TEST(tr.max_abs("energy_balance") <= kEnergyBalanceTol);
      // The λ_d step is seen by both components.
      const int cd1 = tr.column("lambda_d1"), cd2 = tr.column("lambda_d2");
      BOOST_TEST(tr.rows.front()[cd1] == -5.0);
      BOOST_TEST(tr.rows.front()[cd2] == 3.0);
      BOOST_TEST(tr.rows.back()[cd1] == -6.0);
      BOOST_TEST(tr.rows.back()[cd2] == 2.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(recorded_multipliers_are_the_plants_for_the_recorded_torque) {
  // At every recorded instant: λ is the plant's multiplier for the recorded τ (plant_multiplier:
  // the robot model's M, C, G and the closed-form J, J̇): to loop_tol 1e-12 (1 + |λ|) plus the
  // rounding of two different solves of A (cond(A) < 1e2, asserted in the next case), so
  // 1e-10 (1 + |λ|). The recorded θ̈ satisfies M θ̈ = τ + Jᵀλ − Cθ̇ − G to round-off (1e-10
  // relative to the terms: the simulator solves with its own Cholesky of M), and
  // J θ̈ + J̇ θ̇ = A (λ − λ_plant(τ)) is the loop residual (≤ 1e-10, asserted above) times
  // |A| ≲ 10: 1e-9 relative to 1 + |J θ̈|.
  const RobotModel& robot = *cached_run("hinf2", "deadzone").cs.st.robot;
  for (const auto& [c, a] : kRuns) {
    const Trajectory& tr = cached_run(c, a).tr;
    const int ct = tr.column("theta1"), cv = tr.column("theta_dot1"),
              ca = tr.column("theta_ddot1"), cl = tr.column("lambda1"), cu = tr.column("tau1");
    double worst_lambda = 0.0, worst_eom = 0.0, worst_acc = 0.0, lmax = 0.0;
    for (const auto& row : tr.rows) {
      Vec q(3), qd(3), qdd(3), tau(3);
      for (int i = 0; i < 3; ++i) {
        q[i] = row[ct + i];
        qd[i] = row[cv + i];
        qdd[i] = row[ca + i];
        tau[i] = row[cu + i];
      }
      const Eigen::Vector2d lam(row[cl], row[cl + 1]);
      const double lscale = 1.0 + lam.lpNorm<Eigen::Infinity>();
      lmax = std::max(lmax, lam.lpNorm<Eigen::Infinity>());
      const Eigen::Vector2d lp = plant_multiplier(robot, q, qd, tau);
      worst_lambda = std::max(worst_lambda, (lam - lp).lpNorm<Eigen::Infinity>() / lscale);
      const PlantTerms p = plant_terms(robot, q, qd);
      const Vec rhs = tau + p.J.transpose() * VecC(lam) - p.C * qd - p.G;
      const double s = 1.0 + std::max(rhs.cwiseAbs().maxCoeff(), (p.M * qdd).cwiseAbs().maxCoeff());
      worst_eom = std::max(worst_eom, (p.M * qdd - rhs).lpNorm<Eigen::Infinity>() / s);
      const double sa = 1.0 + (p.J * qdd).cwiseAbs().maxCoeff();
      worst_acc = std::max(worst_acc, (p.J * qdd + p.Jd * qd).lpNorm<Eigen::Infinity>() / sa);
    }
    BOOST_TEST_CONTEXT(c << " on " << a << " (" << tr.rows.size() << " rows, max |lambda| "
                         << lmax << ")") {
      BOOST_TEST_MESSAGE(c << "/" << a << ": worst lambda " << worst_lambda << ", eom " << worst_eom
                            << ", J qdd " << worst_acc << ", psi " << std::max(tr.max_abs("psi1"), tr.max_abs("psi2"))
                            << ", psi_dot " << std::max(tr.max_abs("psi_dot1"), tr.max_abs("psi_dot2"))
                            << ", loop " << tr.max_abs("loop_residual"));
      BOOST_TEST(tr.rows.size() >= 100u);
      BOOST_TEST(worst_lambda <= 1e-10);
      BOOST_TEST(worst_eom <= 1e-10);
      BOOST_TEST(worst_acc <= 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(resolved_instants_reproduce_the_recording_and_the_plant) {
  // Simulator::solve_instant at recorded states: the loop solved afresh (seeded, 2×2 Newton
  // with SmallSolver's LU) lands on the recorded root, and that λ is the plant's multiplier for the
  // τ the law gives at λ (plant_multiplier: own factorisation, closed-form J). Tolerances: the
  // recorded row is the same instant (the same doubles) solved by continuation, so both roots
  // satisfy |G| ≤ loop_tol (1 + |λ|) = 1e-12 (1 + |λ|) and differ by at most |D⁻¹| times that
  // (|D⁻¹| ≲ 1 here: loop_slope ≥ 20 with D's entries O(10)): 1e-10 (1 + |λ|) is a wide bound; τ likewise
  // through |∂τ/∂λ| ≲ 1e3: 1e-7 (1 + |τ|). The plant check: loop_tol plus the rounding of two
  // different solves of A, cond(A) ε (|λ| + …) with cond(A) < 1e2 here (asserted): 1e-10 (1 + |λ|).
  for (const auto& [c, a] : kRuns) {
    Run& r = cached_run(c, a);
    BOOST_REQUIRE(!r.tr.stopped_early);
    for (double t : kInstants) {
      BOOST_TEST_CONTEXT(c << " on " << a << " at t = " << t) {
        Simulator::Instant in = r.sim->make_instant();
        try {
          resolve_recorded(r, t, in);
        } catch (const std::exception& e) {
          BOOST_FAIL("solve_instant threw: " << e.what());
        }
        const std::vector<double>& row = recorded_row(r, t);
        const Trajectory& tr = r.tr;
        const Eigen::Vector2d lam_rec(row[tr.column("lambda1")], row[tr.column("lambda2")]);
        const Eigen::Vector3d tau_rec(row[tr.column("tau1")], row[tr.column("tau2")],
                                      row[tr.column("tau3")]);
        const double lscale = 1.0 + lam_rec.lpNorm<Eigen::Infinity>();
        BOOST_TEST((Eigen::Vector2d(in.lambda) - lam_rec).lpNorm<Eigen::Infinity>() <=
                       1e-10 * lscale,
                   "solved " << in.lambda.transpose() << " vs recorded " << lam_rec.transpose());
        BOOST_TEST((Eigen::Vector3d(in.tau) - tau_rec).lpNorm<Eigen::Infinity>() <=
                   1e-7 * (1.0 + tau_rec.lpNorm<Eigen::Infinity>()));
        BOOST_TEST(in.loop_slope > 0.0);
        BOOST_TEST(in.loop_residual <= 1e-12 * lscale);
        const ClosedLoop& cl = r.sim->closed_loop();
        Vec tau_law;
        cl.torque(in, in.lambda, tau_law, nullptr, false);
        BOOST_TEST((tau_law - in.tau).cwiseAbs().maxCoeff() == 0.0);
        double condA = 0.0;
        const Eigen::Vector2d lp = plant_multiplier(*r.cs.st.robot, in.m.q, in.m.qd, in.tau, &condA);
        BOOST_TEST(condA < 1e2);
        BOOST_TEST((Eigen::Vector2d(in.lambda) - lp).lpNorm<Eigen::Infinity>() <= 1e-10 * lscale,
                   "lambda " << in.lambda.transpose() << " vs plant " << lp.transpose());
        // The loop slope det(I + A⁻¹ J M⁻¹ ∂τ/∂λ) (simulator.h), from this test's own matrices
        // and the law's ∂τ/∂λ (checked against differences in the next case); 1e-9 relative:
        // rounding of two 2×2 determinants of entries up to 1e3 (|det| ≥ 20 here).
        if (cl.force_dependent()) {
          Vec tau_j;
          MatNC dtau;
          BOOST_REQUIRE(cl.torque(in, in.lambda, tau_j, &dtau, false));
          Mat Mm;
          r.cs.st.robot->mass_matrix(in.m.q, Mm);
          MatCN J, Jd;
          closed_form(in.m.q, in.m.qd, J, Jd);
          const Eigen::Matrix<double, 2, 3> Jf = J;
          const Eigen::Matrix3d Minv = Eigen::Matrix3d(Mm).inverse();
          const Eigen::Matrix2d A = Jf * Minv * Jf.transpose();
          const Eigen::Matrix2d D = Eigen::Matrix2d::Identity() +
                                    A.inverse() * Jf * Minv * Eigen::Matrix<double, 3, 2>(dtau);
          BOOST_TEST(std::abs(in.loop_slope - D.determinant()) <= 1e-9 * std::abs(D.determinant()),
                     "loop_slope " << in.loop_slope << " vs det D " << D.determinant());
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(a_root_with_negative_loop_slope_is_refused_with_two_constraints) {
  // hinf2 at the recorded t = 0.1 s: Newton started from λ_d (no continuation) converges to the
  // loop's spurious root, 0.3 N·m from the physical one, where det dF/dλ < 0 (measured −21.3;
  // paper/NOTES.md: the quadratic loop of Sections VI, VII). The simulator must refuse it with
  // its fold message rather than take it (the sign of SmallSolver's 2×2 determinant decides).
  Run& r = cached_run("hinf2", "deadzone");
  BOOST_REQUIRE(!r.tr.stopped_early);
  const std::vector<double>& row = recorded_row(r, 0.1);
  const Trajectory& tr = r.tr;
  std::vector<double> y = {row[tr.column("theta1")], row[tr.column("theta_dot1")]};
  for (int i = 0; i < 3; ++i) y.push_back(row[tr.column("mu" + std::to_string(i + 1))]);
  for (int i = 0; i < r.cs.st.robot->num_params(); ++i)
    y.push_back(row[tr.column("phi1_hat" + std::to_string(i + 1))]);
  for (int i = 0; i < 12; ++i) y.push_back(row[tr.column("phi2_hat" + std::to_string(i + 1))]);
  y.resize(static_cast<size_t>(r.sim->state_size()), 0.0);
  Vec q(3);
  for (int i = 0; i < 3; ++i) q[i] = row[tr.column("theta" + std::to_string(i + 1))];
  Simulator sim(r.loop, r.cs.st.options);  // the law itself: starts at λ_d
  sim.set_continuation(q);
  Simulator::Instant in = sim.make_instant();
  BOOST_CHECK_EXCEPTION(sim.solve_instant(0.1, y.data(), in), NumericalError,
                        [](const NumericalError& e) {
                          return std::string(e.what()).find("non-positive slope") !=
                                 std::string::npos;
                        });
}

BOOST_AUTO_TEST_CASE(torque_jacobian_has_two_columns_matching_central_differences) {
  // The analytic ∂τ/∂λ (adaptive_law.h: (28) → (33) → (36) → v → (35)/(72) → (53) → (47)) has one
  // column per constraint, each from its own Ω1ʲ = ∂Ω1/∂λ_j (κ J_jᵀ in (33)). Checked at the
  // re-solved recorded instants (Φ̂1, Φ̂2, μ evolved by the run, so generic) against central
  // differences of torque() with step h = 1e-4 (1 + |λ_j|), as the m = 1 test. τ is at most
  // quadratic in λ through the laws (v ∋ Ω1ᵀΩ1σ, Ω1 affine in λ), which central differences
  // reproduce exactly, so truncation comes only from the smooth dead-zone inverse (tanh, width
  // e0 = 0.2): h²/6 |τ'''| ≲ 1e-9 |τ'|; round-off ε|τ|/h ≈ 1e-10. 1e-6 relative leaves a wide
  // margin and catches any missing or misassigned term. An instant where a dead-zone kink lies
  // within the difference step (u_i on different sides of b_ri or b_li at λ and λ ± h e_j) would
  // make the differences wrong and is skipped (counted: at most one of the eight per law).
  constexpr double kRelTol = 1e-6;
  for (const auto& [c, a] : kRuns) {
    Run& r = cached_run(c, a);
    BOOST_TEST(!r.tr.stopped_early, r.tr.stop_message);  // the start instants do not need the run
    const AdaptiveLaw* ac = r.loop.law->adaptive();
    BOOST_REQUIRE(ac);
    const ClosedLoop& cl = r.sim->closed_loop();
    int checked = 0;
    // Instants: first the start state at λ_d and at λ_d + (0.3, −0.2) (built here, no loop solve:
    // independent of the simulator), then the re-solved recorded instants.
    std::vector<double> z0(static_cast<size_t>(cl.num_states()));
    const int n_start = 2;
    for (int k = 0; k < n_start + static_cast<int>(kInstants.size()); ++k) {
      if (k >= n_start && r.tr.stopped_early) break;
      const double t = k < n_start ? 0.0 : kInstants[static_cast<size_t>(k - n_start)];
      BOOST_TEST_CONTEXT(c << " on " << a << " at t = " << t << " (instant " << k << ")") {
        Simulator::Instant in = r.sim->make_instant();
        if (k < n_start) {
          const ScenarioSetup& st = r.cs.st;
          in.m.q = st.q0;
          in.m.qd = st.qd0;
          st.constraint->evaluate(in.m.q, in.m.qd, in.m.c);
          lagrangian_basis(st.partition, in.m.c, in.m.L, in.m.L_dot);
          cl.initial_states(in.m, z0.data());
          cl.prepare(in, z0.data());
          in.lambda = st.desired->lambda_d(0.0);
          if (k == 1) in.lambda += Eigen::Vector2d(0.3, -0.2);
        } else {
          try {
            resolve_recorded(r, t, in);
          } catch (const std::exception& e) {
            BOOST_FAIL("solve_instant threw: " << e.what());
          }
        }
        BOOST_REQUIRE(in.lambda.size() == 2);
        Vec tau;
        MatNC dtau;
        BOOST_REQUIRE(cl.torque(in, in.lambda, tau, &dtau, false));
        BOOST_REQUIRE(dtau.rows() == 3);
        BOOST_REQUIRE(dtau.cols() == 2);
        // τ of the derivative's evaluation against τ of a fresh instant (nothing shared).
        Simulator::Instant fresh = r.sim->make_instant();
        fresh.m = in.m;
        cl.prepare(fresh, in.z());
        Vec tau_ref;
        cl.torque(fresh, in.lambda, tau_ref, nullptr, false);
        BOOST_TEST((tau - tau_ref).cwiseAbs().maxCoeff() == 0.0);
        MatNC fd(3, 2);
            for (int j = 0; j < 2; ++j) {
          const double h = 1e-4 * (1.0 + std::abs(in.lambda[j]));
          VecC lp = in.lambda, lm = in.lambda;
          lp[j] += h;
          lm[j] -= h;
          Vec tp, tm;
          cl.torque(in, lp, tp, nullptr, false);
          cl.torque(in, lm, tm, nullptr, false);
          fd.col(j) = (tp - tm) / (2.0 * h);
        }
        if (a == "deadzone") {
          // Same side of every kink of (47) at λ and at the four points of the differences.
          const DeadzoneSpec& dz = *r.cs.sc.actuator.deadzone;
          auto side = [&](const VecC& l) {
            const ControllerSignals sig = ac->evaluate(in.m, l);
            std::vector<bool> v;
            for (int i = 0; i < 3; ++i) {
              v.push_back(sig.u[i] > dz.b_r[i]);
              v.push_back(sig.u[i] > dz.b_l[i]);
            }
            return v;
          };
          bool crosses = false;
          for (int j = 0; j < 2; ++j)
            for (double sgn : {-1.0, 1.0}) {
              VecC l = in.lambda;
              l[j] += sgn * 1e-4 * (1.0 + std::abs(in.lambda[j]));
              if (side(l) != side(in.lambda)) crosses = true;
            }
          if (crosses) continue;
        }
        ++checked;
        // The two columns differ (J_1 ≠ J_2): a law that used one column for both would fail.
        BOOST_TEST((fd.col(0) - fd.col(1)).cwiseAbs().maxCoeff() > 1e-2);
        const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
        BOOST_TEST((dtau - fd).cwiseAbs().maxCoeff() <= kRelTol * scale,
                   "analytic\n" << dtau << "\nvs central differences\n" << fd);
        // The split regressor Ω1⁰ + Σ_j Δλ_j Ω1ʲ of prepare() against the regressor (36) evaluated
        // directly at the instant's ν̇ and ν (1e-12: rounding of the split on entries of order 10).
        const ControllerSignals sig = ac->evaluate(in.m, in.lambda);
        Regressor direct;
        r.cs.st.robot->regressor(in.m.q, in.m.qd, sig.nu_dot, sig.nu, direct);
        BOOST_TEST((sig.Omega1 - direct).cwiseAbs().maxCoeff() <=
                   1e-12 * std::max(1.0, direct.cwiseAbs().maxCoeff()));
      }
    }
    BOOST_TEST_CONTEXT(c << " on " << a) { BOOST_TEST(checked >= (r.tr.stopped_early ? 1 : 7)); }
  }
}

BOOST_AUTO_TEST_CASE(energy_balance_error_shrinks_with_the_tolerance) {
  // Integration error, not a modelling error: at ten times tighter tolerances max |E| falls to
  // 1.6e-10 – 1.2e-9 (measured; 1.0e-9 – 6.0e-9 at rtol 1e-8).
  for (const auto& [c, a] : kRuns) {
    const double loose = cached_run(c, a).tr.max_abs("energy_balance");
    Case cs = make_case(kT);
    cs.st.options.rtol *= 0.1;
    cs.st.options.atol *= 0.1;
    const ClosedLoopSpec loop = make_closed_loop(cs.sc, cs.st, ControllerRequest{c, a, false});
    const SeededLaw budgeted(*loop.law);
    Simulator sim(loop.plant, budgeted, cs.st.options);
    const Trajectory tr = sim.run(cs.st.q0, cs.st.qd0);
    BOOST_TEST_MESSAGE(c << "/" << a << ": max |E| " << loose << " at rtol 1e-8, "
                         << tr.max_abs("energy_balance") << " at 1e-9");
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(!tr.stopped_early, tr.stop_message);
      BOOST_TEST(tr.max_abs("energy_balance") <= kEnergyBalanceTolTight);
    }
  }
}
