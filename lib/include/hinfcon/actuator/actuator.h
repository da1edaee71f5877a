#pragma once
// The plant's true input nonlinearity τ = N(u) and its memory: what the controller's command u
// does at the joints. Ideal (τ = u), the dead-zone (47) or the backlash (51) with the scenario's
// true parameters. The controller never sees these parameters; it estimates them (Φ̂2) and
// inverts its estimate (control/adaptive_law.h).
//
// The backlash is a play operator with output memory, realised in continuous time as a first-order
// relaxation onto the play's band (backlash.h, backlash_relaxed_rate): its output τ is a plant
// state, so τ does not depend on the command instantly (the force loop is then closed form). The
// dead-zone is memoryless with kinks at u = b_r and u = b_l, located as events (zero crossings of
// u − b), never stepped over.
#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "hinfcon/actuator/backlash.h"
#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/common/types.h"

namespace hinfcon {

class Actuator {
 public:
  Actuator() = default;  // ideal, any number of joints
  static Actuator deadzone(std::vector<DeadzoneParams> joints);
  // relax: time constant (s) of the continuous play operator (backlash.h).
  static Actuator backlash(std::vector<BacklashParams> joints, double relax = 1e-3);

  ActuatorKind kind() const { return kind_; }
  // Joints described (0 for the ideal actuator, which fits any robot).
  int joints() const { return static_cast<int>(std::max(deadzone_.size(), backlash_.size())); }
  // Whether τ follows u instantly (ideal, dead-zone) or through a state (backlash).
  bool memoryless() const { return kind_ != ActuatorKind::kBacklash; }
  int num_states() const { return kind_ == ActuatorKind::kBacklash ? joints() : 0; }

  // τ = N(u): (47) per joint, u itself, or the play's memory `state`.
  void output(const Vec& u, const double* state, Vec& tau) const;
  // dτ_i/du_i of a memoryless actuator: 1, or the dead-zone's branch slope (deadzone_slope).
  double slope(int joint, double u) const;
  // The play starts unloaded: its memory is 0 clamped into the band of the first command u(0).
  void initial_states(const Vec& u0, double* state) const;
  // The relaxed play's rate (backlash.h); nothing for a memoryless actuator.
  void rates(const Vec& u, const double* state, double* rate) const;
  // The dead-zone's kinks (47) as event functions: u_i − b_ri and u_i − b_li, 2 per joint.
  int num_events() const { return kind_ == ActuatorKind::kDeadzone ? 2 * joints() : 0; }
  void events(const Vec& u, double* g) const;

  // The true actuator parameters in the estimator's coordinates, stacked: φ2i of (56) (dead-zone)
  // or (61) (backlash); empty for the ideal actuator.
  Eigen::VectorXd phi2() const;
  // The residual d (69) of joint i of a law that inverts this actuator (dead-zone or backlash),
  // for its estimate φ̂2i, the applied command u, the τ_d (and τ̇_d) it was computed for, the
  // actuator's state and an exogenous torque w_τ added to N(u):
  // d = τ − τ_d − ω2ᵀ(φ2 − φ̂2) with τ = N(u) + w_τ (deadzone.h, backlash.h).
  double disturbance(int joint, const double* phi2_hat, double u, double tau_d, double tau_d_dot,
                     double e0, const double* state, double w_tau) const;
  const std::vector<DeadzoneParams>& deadzone_joints() const { return deadzone_; }
  const std::vector<BacklashParams>& backlash_joints() const { return backlash_; }

 private:
  ActuatorKind kind_ = ActuatorKind::kIdeal;
  std::vector<DeadzoneParams> deadzone_;
  std::vector<BacklashParams> backlash_;
  double relax_ = 1e-3;
};

}  // namespace hinfcon
