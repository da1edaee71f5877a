#pragma once
// Baseline: model-based (true parameters) position control along the constraint with force
// feed-forward and feedback, on an ideal actuator (τ = u).
//   θ̈¹_c = θ̈¹_d − kd (θ̇¹ − θ̇¹_d) − kp (θ¹ − θ¹_d),   θ̈_c = L θ̈¹_c + L̇ θ̇¹,
//   τ = M θ̈_c + C θ̇ + G − f_d + kf f̃,   f_d = Jᵀλ_d, f̃ = Jᵀ(λ − λ_d).
// With the constraint, M θ̈ = M θ̈_c + (1 + kf) Jᵀ λ̃ and J θ̈_c = −J̇θ̇, so λ = λ_d exactly and
// θ¹ follows the stable error dynamics ë + kd ė + kp e = 0: closed forms for tests.
#include <memory>

#include "hinfcon/robot/robot_model.h"
#include "hinfcon/scenario/desired.h"
#include "hinfcon/control/law.h"

namespace hinfcon {

struct ComputedTorqueGains {
  double kp = 100.0, kd = 20.0, kf = 0.5;
};

class ComputedTorque final : public Law {
 public:
  ComputedTorque(std::shared_ptr<const RobotModel> robot,
                 std::shared_ptr<const DesiredTrajectory> desired, Partition partition,
                 ComputedTorqueGains gains);
  std::string name() const override { return "computed-torque"; }
  int num_states() const override { return 0; }
  void initial_states(const Measurement&, const VecC&, double*) const override {}
  bool command_depends_on_force() const override { return gains_.kf != 0.0; }
  std::unique_ptr<LawWorkspace> make_workspace() const override;
  void prepare(const Measurement& m, LawWorkspace& w) const override;
  // τ = (the λ-independent part) + kf f̃ (no derivative: the loop differentiates numerically).
  bool command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
               MatNC* du) const override;
  void rates(const Measurement&, LawWorkspace&, double*) const override {}
  std::vector<double> breakpoints(double T) const override { return desired_->breakpoints(T); }
  void declare_signals(Columns& c) const override;
  void signals(const Measurement& m, LawWorkspace& w, double* out) const override;

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const DesiredTrajectory> desired_;
  Partition partition_;
  ComputedTorqueGains gains_;
};

}  // namespace hinfcon
