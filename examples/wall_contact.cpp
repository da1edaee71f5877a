// hinfcon as a library: a two-link arm built from a DH table in code, its tip held on a wall, and
// two closed loops of 3 s through the installed package (README "Using hinfcon as a library").
//
//   robot       two revolute joints about z, standard DH rows (a = 1 m, α = 0, d = 0); each link a
//               1 kg bar of 1 m × 0.05 m × 0.05 m, gravity −9.81 m/s² along the base y axis (a
//               vertical plane), so G(q) ≠ 0
//   constraint  the tip on the wall x = 1.2 m: Ψ = x − 1.2 (1), λ the wall's force along +x in N
//   partition   θ¹ = θ1 (independent), θ² = θ2 solved from Ψ = 0 (9)
//   task        θ1_d(t) = −0.3 + 0.2 sin(π t / 2) rad, θ2_d from Ψ = 0, λ_d = −10 N
//   laws        computed torque (the baseline of hinfcon's suite, true model) and the Section III
//               adaptive law (35)–(37), ideal actuator, from Φ̂1(0) = 0.8 Φ1
//
// The program checks what it prints and exits 1 when a check fails (2 for an error of hinfcon):
//   - the model at the start (hinfcon::analysis, as `hinfcon inspect`): M(θ) positive definite
//     (Property 1), the regressor identity Ω1ᵀΦ1 = M a + C b + G of (8) and J L = 0 (15) at
//     rounding level, and 6 base parameters (the planar two-link arm's, derived below);
//   - neither run stopped early, and |Ψ| stays at the solver's round-off along both (the
//     simulator keeps θ on Ψ = 0 by Newton to 1e-13 at every evaluation);
//   - computed torque: λ = λ_d exactly and the error e = θ1 − θ1_d follows ë + kd ė + kp e = 0
//     (control/computed_torque.h); with kp = 100, kd = 20 (double root −10) and ė(0) = 0,
//     e(t) = e(0) (1 + 10 t) e^{−10 t}, compared at every recorded sample;
//   - Section III: the energy balance E(t) = S(t) − S(0) − ∫Ṡ, an identity (sim/accounting.h),
//     stays at integration-error level, and the dissipation residual D(t) of (42) stays ≤ 0 up to
//     that level.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <vector>

#include "hinfcon/analysis/inspect/inspect.h"
#include "hinfcon/common/error.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/control/section3_adaptive.h"
#include "hinfcon/robot/serial_chain.h"
#include "hinfcon/scenario/desired.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

constexpr double kT = 3.0;       // s, length of each run
constexpr double kRtol = 1e-8;   // CVODES tolerances of both runs
constexpr double kAtol = 1e-10;
// |Ψ| along a run: the simulator solves θ² to |Ψ| ≤ 1e-13 (reduced_model.h); 1e-11 leaves a
// factor 100 for the recorded samples' re-evaluation.
constexpr double kPsiTol = 1e-11;
// Computed torque against its closed form: the run integrates an error of 0.05 rad at rtol 1e-8,
// so 1e-6 rad is 2000 × rtol × |e(0)| (measured: 2e-9; a 10 % mass error in the law's model gives
// 1e-2).
constexpr double kTrackingTol = 1e-6;
// λ − λ_d of computed torque: zero up to the loop's tolerance (SimOptions::loop_tol 1e-12,
// scaled by 1 + |λ|); 1e-8 N.
constexpr double kForceTol = 1e-8;
// The energy balance: the project's own rule (README, energy_balance_claim), max|E| ≤ 100 rtol
// max(1, max S).
constexpr double kBalanceFactor = 100.0;
// Identities evaluated in double on O(1) numbers (the regressor residual is relative): 1e-12 is
// about 5000 ε.
constexpr double kIdentityTol = 1e-12;

// A 1 m × w × w bar of mass m along the DH frame's x axis, its centre half a link back from the
// frame (standard DH puts frame i at the far end of link i).
LinkInertia bar(double m, double l, double w) {
  LinkInertia link;
  link.mass = m;
  link.com = Vec3(-0.5 * l, 0.0, 0.0);
  link.inertia = Eigen::Vector3d(m * 2.0 * w * w / 12.0, m * (l * l + w * w) / 12.0,
                                 m * (l * l + w * w) / 12.0)
                     .asDiagonal();
  return link;
}

std::shared_ptr<SerialChain> two_link_arm() {
  DhTable t;
  t.name = "two-link (example)";
  t.convention = DhConvention::kStandard;
  t.gravity = Vec3(0.0, -9.81, 0.0);
  for (int i = 0; i < 2; ++i) {
    DhRow row;
    row.a = 1.0;
    row.link = bar(1.0, 1.0, 0.05);
    t.rows.push_back(row);
  }
  return make_serial_chain(t);
}

struct Problem {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const Constraint> wall;
  Partition partition{{0}, {1}};
  std::shared_ptr<const DesiredTrajectory> desired;
  Vec q0, qd0;
  double e0 = 0.0;  // θ1(0) − θ1_d(0)
};

Problem make_problem() {
  Problem p;
  p.robot = two_link_arm();
  p.wall = make_line_constraint(p.robot, Eigen::Vector2d(1.2, 0.0), Eigen::Vector2d(1.0, 0.0));
  JointMotionSpec joint;
  joint.offset = Eigen::VectorXd::Constant(1, -0.3);
  joint.amplitude = Eigen::VectorXd::Constant(1, 0.2);
  joint.omega = Eigen::VectorXd::Constant(1, M_PI / 2);
  joint.phase = Eigen::VectorXd::Constant(1, 0.0);
  LambdaSchedule lambda_d;
  lambda_d.time = {0.0};
  lambda_d.value = {VecC::Constant(1, -10.0)};
  Vec guess(2);
  guess << -0.3, 1.6;  // elbow up: cos θ1 + cos(θ1 + θ2) = 1.2 at θ2 ≈ 1.62
  p.desired = std::make_shared<DesiredTrajectory>(p.wall, p.partition, joint, lambda_d, guess);

  // Start 0.05 rad off the desired θ1 with the desired θ̇1; θ2 and θ̇2 on the constraint (13).
  DesiredState d0;
  p.desired->evaluate(0.0, d0);
  p.e0 = 0.05;
  p.q0 = d0.theta;
  p.q0[0] += p.e0;
  MatCN J;
  solve_dependent(*p.wall, p.partition, p.q0, J);
  p.qd0 = d0.theta_dot;
  dependent_velocity(p.partition, J, p.qd0);
  return p;
}

SimOptions options() {
  SimOptions o;
  o.T = kT;
  o.rtol = kRtol;
  o.atol = kAtol;
  o.output_rate = 100.0;
  return o;
}

Plant plant_of(const Problem& p) { return Plant{p.robot, p.wall, p.partition, Actuator()}; }

// Prints one check and returns whether it held.
bool check(bool ok, const char* what, double value, double bound) {
  std::printf("  %-46s %11.3e  (bound %.1e)  %s\n", what, value, bound, ok ? "ok" : "FAILED");
  return ok;
}

bool ran_to_end(const Trajectory& tr) {
  if (tr.stopped_early)
    std::printf("  stopped early at t = %.6g s: %s\n", tr.stop_time, tr.stop_message.c_str());
  else
    std::printf("  ran to t = %.3g s in %ld steps\n", kT, tr.stats.steps);
  return !tr.stopped_early;
}

bool inspect_model(const Problem& p) {
  std::printf("the model at the start (hinfcon::analysis):\n");
  const inspect::InspectReport r = inspect::inspect(*p.robot, p.wall.get(), p.q0, p.qd0);
  bool ok = check(r.M_eigenvalues.minCoeff() > 0.0, "smallest eigenvalue of M (kg m^2)",
                  r.M_eigenvalues.minCoeff(), 0.0);
  ok &= check(r.regressor_residual <= kIdentityTol, "|Omega1' Phi1 - (M a + C b + G)|, relative",
              r.regressor_residual, kIdentityTol);
  ok &= check(r.constraint && r.constraint->JL_norm <= kIdentityTol, "|J L|",
              r.constraint ? r.constraint->JL_norm : NAN, kIdentityTol);
  // A planar two-link arm with gravity in its plane has 6 base parameters of its 20: only m, m c_x,
  // m c_y and I_zz of each link enter, and they group as ZZ1 + m2 l1², MX1 + m2 l1, MY1, ZZ2, MX2,
  // MY2 (M11 = ZZ1 + m2 l1² + ZZ2 + 2 l1 (MX2 cos θ2 − MY2 sin θ2), M12 = ZZ2 + l1 (…), M22 = ZZ2;
  // m2 and m1 alone enter nowhere else; Khalil & Dombre's grouping rules give the same six).
  ok &= check(r.base.rank == 6, "number of base parameters (6 expected)", r.base.rank, 6.0);
  return ok;
}

bool run_computed_torque(const Problem& p) {
  std::printf("computed torque (kp = 100, kd = 20, kf = 0.5):\n");
  ComputedTorqueGains gains;
  gains.kp = 100.0;
  gains.kd = 20.0;
  gains.kf = 0.5;
  const ComputedTorque law(p.robot, p.desired, p.partition, gains);
  Simulator sim(plant_of(p), law, options());
  const Trajectory tr = sim.run(p.q0, p.qd0);
  bool ok = ran_to_end(tr);

  const std::vector<double> t = tr.series(Signal::kTime), e = tr.series(Signal::kThetaError, 0);
  const std::vector<double> lam = tr.series(Signal::kLambda), lam_d = tr.series(Signal::kLambdaDesired);
  double tracking = 0.0, force = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double closed_form = p.e0 * (1.0 + 10.0 * t[k]) * std::exp(-10.0 * t[k]);
    tracking = std::max(tracking, std::abs(e[k] - closed_form));
    force = std::max(force, std::abs(lam[k] - lam_d[k]));
  }
  ok &= check(tr.max_abs(Signal::kPsi) <= kPsiTol, "max |Psi| (m)", tr.max_abs(Signal::kPsi), kPsiTol);
  ok &= check(tracking <= kTrackingTol, "max |e - e0 (1 + 10 t) exp(-10 t)| (rad)", tracking,
              kTrackingTol);
  ok &= check(force <= kForceTol, "max |lambda - lambda_d| (N)", force, kForceTol);
  std::printf("  e(T) = %.3e rad, lambda(T) = %.6f N\n", e.back(), lam.back());
  return ok;
}

bool run_adaptive(const Problem& p) {
  std::printf("Section III adaptive law (K = 20 I, Lambda = 5, kappa = 20, alpha = 1, Gamma1 = 0.5 I):\n");
  const int n = p.robot->dof();
  const int np = static_cast<int>(p.robot->parameters().size());  // 10 per link (serial_chain.h)
  AdaptationSettings a;
  a.Gamma1 = 0.5 * Eigen::MatrixXd::Identity(np, np);
  a.phi1_hat0 = 0.8 * p.robot->parameters();
  const ControllerGains gains{5.0, 20.0, 1.0};
  const AdaptiveLaw law(make_adaptive_design(20.0 * Eigen::MatrixXd::Identity(n, n), gains.alpha),
                        p.robot, p.desired, p.partition, gains, a, ActuatorKind::kIdeal);
  Simulator sim(plant_of(p), law, options());
  const Trajectory tr = sim.run(p.q0, p.qd0);
  bool ok = ran_to_end(tr);

  const double storage = tr.max(Signal::kStorage);
  const double balance = tr.max_abs(Signal::kEnergyBalance);
  const double balance_bound = kBalanceFactor * kRtol * std::max(1.0, storage);
  ok &= check(tr.max_abs(Signal::kPsi) <= kPsiTol, "max |Psi| (m)", tr.max_abs(Signal::kPsi), kPsiTol);
  ok &= check(balance <= balance_bound, "max |E| energy balance (J)", balance, balance_bound);
  ok &= check(tr.max(Signal::kDissipationResidual) <= balance_bound, "max D of (42) (J)",
              tr.max(Signal::kDissipationResidual), balance_bound);
  const std::vector<double> e = tr.series(Signal::kThetaError, 0);
  std::printf("  max S = %.4f J, theta1 error %.3e rad at 0 and %.3e rad at T\n", storage,
              e.front(), e.back());
  return ok;
}

}  // namespace

int main() {
  try {
    const Problem p = make_problem();
    std::printf("hinfcon %s, robot \"%s\": n = %d joints, %d parameters, constraint %s\n",
                HINFCON_VERSION, p.robot->name().c_str(), p.robot->dof(),
                static_cast<int>(p.robot->parameters().size()), p.wall->describe().c_str());
    bool ok = inspect_model(p);
    ok &= run_computed_torque(p);
    ok &= run_adaptive(p);
    std::printf(ok ? "all checks hold\n" : "a check FAILED\n");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wall_contact: %s\n", e.what());
    return 2;
  }
}
