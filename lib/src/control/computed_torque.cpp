#include "hinfcon/control/computed_torque.h"

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

struct ComputedTorqueWorkspace final : LawWorkspace {
  DesiredState d;
  VecC lambda_d;
  Vec tau0;  // M θ̈_c + C θ̇ + G − f_d: everything but kf f̃
};

}  // namespace

ComputedTorque::ComputedTorque(std::shared_ptr<const RobotModel> robot,
                               std::shared_ptr<const DesiredTrajectory> desired,
                               Partition partition, ComputedTorqueGains gains)
    : robot_(std::move(robot)), desired_(std::move(desired)), partition_(std::move(partition)),
      gains_(gains) {
  if (!(gains_.kp > 0.0) || !(gains_.kd > 0.0))
    throw ConfigError("computed-torque: kp and kd must be positive");
  if (!(gains_.kf > -1.0))
    throw ConfigError("computed-torque: kf must exceed -1 (the force loop gain is 1 + kf)");
}

std::unique_ptr<LawWorkspace> ComputedTorque::make_workspace() const {
  return std::make_unique<ComputedTorqueWorkspace>();
}

void ComputedTorque::prepare(const Measurement& m, LawWorkspace& base) const {
  auto& w = static_cast<ComputedTorqueWorkspace&>(base);
  const int r = static_cast<int>(partition_.independent.size());
  desired_->evaluate(m.t, w.d);
  Vec a1(r), w1(r);
  for (int j = 0; j < r; ++j) {
    const int k = partition_.independent[j];
    a1[j] = w.d.theta_ddot[k] - gains_.kd * (m.qd[k] - w.d.theta_dot[k]) -
            gains_.kp * (m.q[k] - w.d.theta[k]);
    w1[j] = m.qd[k];
  }
  const Vec qdd_c = m.L * a1 + m.L_dot * w1;
  Mat M, C;
  Vec G;
  robot_->mass_matrix(m.q, M);
  robot_->coriolis(m.q, m.qd, C);
  robot_->gravity(m.q, G);
  w.lambda_d = desired_->lambda_d(m.input_time);
  const Vec f_d = m.c.J.transpose() * w.lambda_d;
  w.tau0 = M * qdd_c + C * m.qd + G - f_d;
}

bool ComputedTorque::command(const Measurement& m, LawWorkspace& base, const VecC& lambda_m,
                             Vec& u, MatNC* du) const {
  const auto& w = static_cast<const ComputedTorqueWorkspace&>(base);
  const Vec f_err = m.c.J.transpose() * (lambda_m - w.lambda_d);
  u = w.tau0 + gains_.kf * f_err;
  return du == nullptr;
}

void ComputedTorque::declare_signals(Columns& c) const {
  const int n = robot_->dof();
  c.add(Signal::kThetaDesired, n);
  c.add(Signal::kThetaError, n);
  c.add(Signal::kLambdaDesired, static_cast<int>(partition_.dependent.size()));
}

void ComputedTorque::signals(const Measurement& m, LawWorkspace& base, double* out) const {
  const auto& w = static_cast<const ComputedTorqueWorkspace&>(base);
  const int n = robot_->dof();
  for (int i = 0; i < n; ++i) out[i] = w.d.theta[i];
  for (int i = 0; i < n; ++i) out[n + i] = m.q[i] - w.d.theta[i];
  for (Eigen::Index k = 0; k < w.lambda_d.size(); ++k) out[2 * n + k] = w.lambda_d[k];
}

}  // namespace hinfcon
