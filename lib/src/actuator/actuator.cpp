#include "hinfcon/actuator/actuator.h"

#include "hinfcon/common/error.h"

namespace hinfcon {

Actuator Actuator::deadzone(std::vector<DeadzoneParams> joints) {
  for (const auto& d : joints) d.validate("actuator.deadzone");
  Actuator a;
  a.kind_ = ActuatorKind::kDeadzone;
  a.deadzone_ = std::move(joints);
  return a;
}

Actuator Actuator::backlash(std::vector<BacklashParams> joints, double relax) {
  for (const auto& b : joints) b.validate("actuator.backlash");
  if (!(relax > 0.0))
    throw ConfigError("actuator.backlash: relaxation time constant must be positive");
  Actuator a;
  a.kind_ = ActuatorKind::kBacklash;
  a.backlash_ = std::move(joints);
  a.relax_ = relax;
  return a;
}

void Actuator::output(const Vec& u, const double* state, Vec& tau) const {
  tau.resize(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    switch (kind_) {
      case ActuatorKind::kIdeal: tau[i] = u[i]; break;
      case ActuatorKind::kDeadzone: tau[i] = hinfcon::deadzone(deadzone_[i], u[i]); break;  // (47)
      case ActuatorKind::kBacklash: tau[i] = state[i]; break;  // the play's output memory
    }
  }
}

double Actuator::slope(int joint, double u) const {
  return kind_ == ActuatorKind::kDeadzone ? deadzone_slope(deadzone_[joint], u) : 1.0;
}

void Actuator::initial_states(const Vec& u0, double* state) const {
  if (kind_ != ActuatorKind::kBacklash) return;
  for (int i = 0; i < joints(); ++i) state[i] = backlash_step(backlash_[i], 0.0, u0[i]);
}

void Actuator::rates(const Vec& u, const double* state, double* rate) const {
  if (kind_ != ActuatorKind::kBacklash) return;
  for (int i = 0; i < joints(); ++i)
    rate[i] = backlash_relaxed_rate(backlash_[i], state[i], u[i], relax_);
}

void Actuator::events(const Vec& u, double* g) const {
  for (int i = 0; i < joints() && kind_ == ActuatorKind::kDeadzone; ++i) {
    g[2 * i] = u[i] - deadzone_[i].b_r;
    g[2 * i + 1] = u[i] - deadzone_[i].b_l;
  }
}

Eigen::VectorXd Actuator::phi2() const {
  Eigen::VectorXd phi;
  if (kind_ == ActuatorKind::kDeadzone) {
    phi.resize(4 * joints());
    for (int i = 0; i < joints(); ++i) phi.segment<4>(4 * i) = deadzone_[i].phi();  // (56)
  } else if (kind_ == ActuatorKind::kBacklash) {
    phi.resize(3 * joints());
    for (int i = 0; i < joints(); ++i) phi.segment<3>(3 * i) = backlash_[i].phi();  // (61)
  }
  return phi;
}

double Actuator::disturbance(int joint, const double* phi2_hat, double u, double tau_d,
                             double tau_d_dot, double e0, const double* state,
                             double w_tau) const {
  if (kind_ == ActuatorKind::kDeadzone)
    return deadzone_disturbance(deadzone_[joint], Eigen::Map<const Eigen::Vector4d>(phi2_hat), u,
                                tau_d, e0) +
           w_tau;
  // backlash: the actual output is the play's memory plus w_τ
  return backlash_disturbance(backlash_[joint], Eigen::Map<const Eigen::Vector3d>(phi2_hat),
                              state[joint] + w_tau, u, tau_d, tau_d_dot, e0);
}

}  // namespace hinfcon
