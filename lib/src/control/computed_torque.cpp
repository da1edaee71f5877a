#include "hinfcon/control/computed_torque.h"

#include "hinfcon/common/error.h"

namespace hinfcon {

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

void ComputedTorque::torque(const Measurement& m, const VecC& lambda, Vec& tau) const {
  const int n = robot_->dof();
  const int r = static_cast<int>(partition_.independent.size());
  DesiredState d;
  desired_->evaluate(m.t, d);
  Vec a1(r), w1(r);
  for (int j = 0; j < r; ++j) {
    const int k = partition_.independent[j];
    a1[j] = d.theta_ddot[k] - gains_.kd * (m.qd[k] - d.theta_dot[k]) -
            gains_.kp * (m.q[k] - d.theta[k]);
    w1[j] = m.qd[k];
  }
  const Vec qdd_c = m.L * a1 + m.L_dot * w1;
  Mat M, C;
  Vec G;
  robot_->mass_matrix(m.q, M);
  robot_->coriolis(m.q, m.qd, C);
  robot_->gravity(m.q, G);
  const VecC lambda_d = desired_->lambda_d(m.input_time);
  const Vec f_d = m.c.J.transpose() * lambda_d;
  const Vec f_err = m.c.J.transpose() * (lambda - lambda_d);
  tau.resize(n);
  tau = M * qdd_c + C * m.qd + G - f_d + gains_.kf * f_err;
}

std::vector<std::string> ComputedTorque::signal_names() const {
  std::vector<std::string> s;
  const int n = robot_->dof();
  for (int i = 0; i < n; ++i) s.push_back("theta_d" + std::to_string(i + 1));
  for (int i = 0; i < n; ++i) s.push_back("theta_err" + std::to_string(i + 1));
  s.push_back("lambda_d1");
  return s;
}

void ComputedTorque::signals(const Measurement& m, const VecC& /*lambda*/, const Vec& /*tau*/,
                             const Vec& /*qdd*/, double* out) const {
  const int n = robot_->dof();
  DesiredState d;
  desired_->evaluate(m.t, d);
  for (int i = 0; i < n; ++i) out[i] = d.theta[i];
  for (int i = 0; i < n; ++i) out[n + i] = m.q[i] - d.theta[i];
  out[2 * n] = desired_->lambda_d(m.input_time)[0];
}

}  // namespace hinfcon
