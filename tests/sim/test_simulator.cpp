#define BOOST_TEST_MODULE simulator
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <functional>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/scenario/desired.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
using hinfcon::test::matrices_near;

namespace {

// τ = 0: unforced, frictionless constrained motion.
class ZeroTorque final : public StatelessLaw {
 public:
  std::string name() const override { return "zero"; }
  bool command_depends_on_force() const override { return false; }

 protected:
  void command_of(const Measurement& m, const VecC&, Vec& tau) const override {
    tau.setZero(m.q.size());
  }
};

struct Wall {  // the reference arm and wall (scenarios/planar2-wall.md)
  Planar2Params params;
  std::shared_ptr<const Planar2Arm> robot;
  std::shared_ptr<const Constraint> wall;
  Partition P{{0}, {1}};
  ConstraintSpec cspec;
  TaskSpec task;

  explicit Wall(double gy) {
    params.gy = gy;
    robot = std::make_shared<const Planar2Arm>(params);
    wall = make_line_constraint(robot, {1.2, 0.0}, {1.0, 0.0});
    cspec.type = "line";
    cspec.point = {1.2, 0.0};
    cspec.normal = {1.0, 0.0};
    task.path = PathSpec{0.0, 0.25, M_PI, 0.0, 1};  // y_d = 0.25 sin(πt)
    task.lambda_d.time = {0.0, 10.0};
    VecC a(1), b(1);
    a << -5.0;
    b << -8.0;
    task.lambda_d.value = {a, b};
  }
  Plant plant() const { return Plant{robot, wall, P, Actuator()}; }
  Vec start(double y) const {
    Vec q(2);
    q = robot->inverse_kinematics({1.2, y}, 1);
    return q;
  }
  double energy(const Vec& q, const Vec& qd) const {
    Mat M;
    robot->mass_matrix(q, M);
    const double y1 = params.lc1 * std::sin(q[0]);
    const double y2 = params.l1 * std::sin(q[0]) + params.lc2 * std::sin(q[0] + q[1]);
    return 0.5 * qd.dot(M * qd) - params.gy * (params.m1 * y1 + params.m2 * y2);
  }
};

Vec row_vec(const Trajectory& tr, size_t k, const std::string& base, int n) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = tr.rows[k][tr.column(base + std::to_string(i + 1))];
  return v;
}

// A law whose force loop is chosen by construction: τ = −M Jᵀ (J Jᵀ)⁻¹ (J M⁻¹ Jᵀ) q(λ) makes the
// plant answer λ_plant = λ_free + q(λ), so g(λ) = λ − λ_free − q(λ). With q = λ² + c (QuadraticLoop)
// g has roots iff 1/4 ≥ c + λ_free; the physical one (dg/dλ > 0) is the smaller.
class PrescribedLoop final : public StatelessLaw {
 public:
  PrescribedLoop(std::shared_ptr<const RobotModel> robot, std::function<double(double)> q,
                 double guess)
      : robot_(robot), q_(std::move(q)), guess_(guess) {}
  std::string name() const override { return "prescribed-loop"; }
  bool command_depends_on_force() const override { return true; }
  bool multiplier_guess(const Measurement&, VecC& lambda) const override {
    lambda = VecC::Constant(1, guess_);
    return true;
  }

 protected:
  void command_of(const Measurement& m, const VecC& lambda, Vec& tau) const override {
    Mat M;
    robot_->mass_matrix(m.q, M);
    const MatNC JT = m.c.J.transpose();
    const double A = (m.c.J * M.llt().solve(JT))(0, 0);
    tau = -(M * JT) * (A * q_(lambda[0]) / (m.c.J * JT)(0, 0));
  }

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::function<double(double)> q_;
  double guess_;
};

PrescribedLoop QuadraticLoop(std::shared_ptr<const RobotModel> robot, double c) {
  return PrescribedLoop(std::move(robot), [c](double l) { return l * l + c; }, -3.0);
}

}  // namespace

BOOST_AUTO_TEST_CASE(quadratic_loop_takes_the_physical_root_or_reports_the_fold) {
  const Wall w(0.0);
  SimOptions opt;
  opt.T = 0.5;
  {
    // At rest λ_free = 0: c = −2 gives roots −1 (physical, slope 3) and 2 (spurious, slope −3).
    const PrescribedLoop law = QuadraticLoop(w.robot, -2.0);
    Simulator sim(w.plant(), law, opt);
    const Trajectory tr = sim.run(w.start(0.0), Vec(Vec::Zero(2)));
    BOOST_TEST(std::abs(tr.rows.front()[tr.column("lambda1")] - (-1.0)) < 1e-10);
    BOOST_TEST(std::abs(tr.rows.front()[tr.column("loop_slope")] - 3.0) < 1e-5);
    BOOST_TEST(tr.rows.front()[tr.column("loop_roots")] == 2.0);
  }
  {
    // g(λ) = (λ + 1)((λ − 5)² − 1e-4) at rest: the physical root −1 (slope ≈ 25) and a pair 4.99,
    // 5.01, 0.02 apart. The root scan's grid (−23 + 0.44 k) has no point between them and g > 0 at
    // its neighbours 4.72 and 5.16: sign changes alone see one root; the slope flip between those
    // two points gives the hidden pair.
    const PrescribedLoop law(
        w.robot, [](double l) { return l - (l + 1.0) * ((l - 5.0) * (l - 5.0) - 1e-4); }, -1.5);
    Simulator sim(w.plant(), law, opt);
    const Trajectory tr = sim.run(w.start(0.0), Vec(Vec::Zero(2)));
    BOOST_TEST(!tr.stopped_early, tr.stop_message);
    BOOST_TEST(std::abs(tr.rows.front()[tr.column("lambda1")] - (-1.0)) < 1e-9);
    BOOST_TEST(tr.rows.front()[tr.column("loop_roots")] == 3.0);
  }
  {
    // c = 1 > 1/4: no root; the run stops at once and says why and when.
    const PrescribedLoop law = QuadraticLoop(w.robot, 1.0);
    Simulator sim(w.plant(), law, opt);
    const Trajectory tr = sim.run(w.start(0.0), Vec(Vec::Zero(2)));
    BOOST_TEST(tr.stopped_early);
    BOOST_TEST(tr.stop_time == 0.0);
    BOOST_TEST(tr.stop_message.find("force loop has no solution") != std::string::npos,
               tr.stop_message);
  }
}

BOOST_AUTO_TEST_CASE(unforced_motion_conserves_energy_and_stays_on_the_constraint) {
  // Two motions that stay clear of J2 = 0 for 10 s: a slow slide along the wall in the horizontal
  // plane (kinetic energy only), and a slide up the wall against a weak gravity that stops and
  // comes back (kinetic and potential energy exchange).
  for (const double gy : {0.0, -0.02}) {
    const Wall w(gy);
    const ZeroTorque law;
    SimOptions opt;
    opt.T = 10.0;
    opt.rtol = 1e-10;
    opt.atol = 1e-12;
    Simulator sim(w.plant(), law, opt);
    Vec qd0(2);
    qd0 << 0.04, 0.0;  // moving up the wall; θ̇² is made tangent by the simulator
    const Trajectory tr = sim.run(w.start(-0.3), qd0);
    BOOST_TEST(!tr.stopped_early, tr.stop_message);
    const double E0 = w.energy(row_vec(tr, 0, "theta", 2), row_vec(tr, 0, "theta_dot", 2));
    double drift = 0.0, Emax = std::abs(E0);
    for (size_t k = 0; k < tr.rows.size(); ++k) {
      const double E = w.energy(row_vec(tr, k, "theta", 2), row_vec(tr, k, "theta_dot", 2));
      drift = std::max(drift, std::abs(E - E0));
      Emax = std::max(Emax, std::abs(E));
    }
    // issue 2: relative drift ≤ 1e-8 over 10 s at rtol 1e-10
    BOOST_TEST(drift / Emax <= 1e-8, "relative energy drift " << drift / Emax);
    BOOST_TEST(tr.max_abs("psi1") <= 1e-9);
    BOOST_TEST(tr.max_abs("psi_dot1") <= 1e-9);
    BOOST_TEST(tr.rows.size() == 1001u);  // 100 Hz including both ends
  }
}

BOOST_AUTO_TEST_CASE(run_into_a_singular_j2_stops_with_time_and_state) {
  // Falling down the wall under gravity from rest: link 2 turns horizontal (J2 = −l2 sin(θ1+θ2)
  // = 0) near y = −0.98; the run must stop there and say why.
  const Wall w(-9.81);
  const ZeroTorque law;
  SimOptions opt;
  opt.T = 3.0;
  Simulator sim(w.plant(), law, opt);
  const Trajectory tr = sim.run(w.start(0.0), Vec(Vec::Zero(2)));
  BOOST_TEST(tr.stopped_early);
  BOOST_TEST(tr.stop_message.find("J2") != std::string::npos, tr.stop_message);
  BOOST_TEST(tr.stop_time > 0.1);
  BOOST_TEST(tr.stop_time < 3.0);
}

BOOST_AUTO_TEST_CASE(multiplier_equals_kkt_solution_at_samples) {
  const Wall w(-9.81);
  const ZeroTorque law;
  SimOptions opt;
  opt.T = 1.0;
  Simulator sim(w.plant(), law, opt);
  Vec qd0(2);
  qd0 << 1.0, 0.0;
  const Trajectory tr = sim.run(w.start(0.0), qd0);
  for (size_t k = 0; k < tr.rows.size(); k += 17) {
    const Vec q = row_vec(tr, k, "theta", 2), qd = row_vec(tr, k, "theta_dot", 2);
    ConstraintEval e;
    w.wall->evaluate(q, qd, e);
    Mat M, C;
    Vec G;
    w.robot->mass_matrix(q, M);
    w.robot->coriolis(q, qd, C);
    w.robot->gravity(q, G);
    Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
    K.topLeftCorner<2, 2>() = M;
    K.topRightCorner<2, 1>() = -e.J.transpose();
    K.bottomLeftCorner<1, 2>() = e.J;
    Eigen::Vector3d rhs;
    rhs.head<2>() = -C * qd - G;
    rhs[2] = -(e.J_dot * qd)[0];
    const Eigen::Vector3d sol = K.fullPivLu().solve(rhs);
    BOOST_TEST(std::abs(sol[2] - tr.rows[k][tr.column("lambda1")]) < 1e-10);
    BOOST_TEST(matrices_near(sol.head<2>(), row_vec(tr, k, "theta_ddot", 2), 1e-10));
  }
}

BOOST_AUTO_TEST_CASE(computed_torque_follows_closed_form_error_dynamics) {
  // ë + kd ė + kp e = 0 with kp = 100, kd = 20 (double root −10):
  //   e(t) = (e0 + (ė0 + 10 e0) t) e^{−10 t}, and λ = λ_d exactly (the loop gain is 1 + kf).
  const Wall w(-9.81);
  auto desired = std::make_shared<const DesiredTrajectory>(w.robot, w.cspec, w.task);
  const ComputedTorque law(w.robot, desired, w.P, {100.0, 20.0, 0.5});
  SimOptions opt;
  opt.T = 12.0;
  Simulator sim(w.plant(), law, opt);
  const Vec q0 = w.start(0.10);
  const Trajectory tr = sim.run(q0, Vec(Vec::Zero(2)));
  BOOST_TEST(!tr.stopped_early);
  DesiredState d0;
  desired->evaluate(0.0, d0);
  const double e0 = q0[0] - d0.theta[0], ed0 = -d0.theta_dot[0];
  double worst = 0.0, worst_lambda = 0.0;
  for (size_t k = 0; k < tr.rows.size(); ++k) {
    const double t = tr.rows[k][0];
    const double e = (e0 + (ed0 + 10.0 * e0) * t) * std::exp(-10.0 * t);
    worst = std::max(worst, std::abs(tr.rows[k][tr.column("theta_err1")] - e));
    const double ld = t < 10.0 ? -5.0 : -8.0;
    worst_lambda = std::max(worst_lambda, std::abs(tr.rows[k][tr.column("lambda1")] - ld));
  }
  // integration at rtol 1e-8 on O(1) angles: 1e-6 leaves two orders for error accumulation
  BOOST_TEST(worst < 1e-6, "worst tracking-error deviation from the closed form " << worst);
  BOOST_TEST(worst_lambda < 1e-8, "worst |lambda - lambda_d| " << worst_lambda);
  BOOST_TEST(tr.stats.restarts >= 1);  // λ_d steps at t = 10 s: the integrator restarts there
  BOOST_TEST(tr.max_abs("loop_residual") <= 1e-10);
}

BOOST_AUTO_TEST_CASE(start_off_the_constraint_is_refused_or_projected) {
  const Wall w(0.0);
  const ZeroTorque law;
  SimOptions opt;
  opt.T = 0.1;
  Vec q0 = w.start(0.1);
  q0[1] += 1e-3;
  {
    Simulator sim(w.plant(), law, opt);
    BOOST_CHECK_EXCEPTION(sim.run(q0, Vec(Vec::Zero(2))), ConfigError, [](const ConfigError& e) {
      return std::string(e.what()).find("off the constraint") != std::string::npos;
    });
  }
  opt.project_start = true;
  Simulator sim(w.plant(), law, opt);
  const Trajectory tr = sim.run(q0, Vec(Vec::Zero(2)));
  BOOST_TEST(tr.start_note.find("projected") != std::string::npos);
  BOOST_TEST(tr.max_abs("psi1") <= 1e-12);
}

BOOST_AUTO_TEST_CASE(a_horizon_shorter_than_one_output_interval_is_integrated) {
  // output_rate 100 Hz, T = 5 ms: the run ends at T with two rows (t0 and T). It used to end at t0.
  const Wall w(-0.02);
  const ZeroTorque law;
  SimOptions opt;
  opt.T = 0.005;
  Simulator sim(w.plant(), law, opt);
  Vec qd0(2);
  qd0 << 0.04, 0.0;
  const Trajectory tr = sim.run(w.start(-0.3), qd0);
  BOOST_TEST(!tr.stopped_early, tr.stop_message);
  BOOST_REQUIRE(tr.rows.size() == 2u);
  BOOST_TEST(tr.rows.back()[0] == 0.005);
  BOOST_TEST(tr.stats.steps > 0);
}
