#pragma once
// The desired constrained motion: θ_d(t) with exact θ̇_d, θ̈_d on Ψ(θ_d) = 0, and λ_d(t).
// f_d = J(θ)ᵀ λ_d at the measured θ (paper/NOTES.md).
#include <memory>
#include <vector>

#include "hinfcon/robot/planar2.h"
#include "hinfcon/scenario/scenario.h"

namespace hinfcon {

struct DesiredState {
  Vec theta, theta_dot, theta_ddot;
};

class DesiredTrajectory {
 public:
  // A point moving along the scenario's line or circle with path parameter
  // s(t) = offset + amplitude sin(ω t + phase), mapped to joint space by the planar2 inverse
  // kinematics on the given elbow branch: θ̇_d = Jp⁻¹ṗ_d, θ̈_d = Jp⁻¹(p̈_d − J̇p θ̇_d).
  DesiredTrajectory(std::shared_ptr<const Planar2Arm> robot, const ConstraintSpec& constraint,
                    const TaskSpec& task);

  void evaluate(double t, DesiredState& out) const;
  // Task-space point, velocity and acceleration for path parameter s and its rates.
  void point(double s, double sd, double sdd, Eigen::Vector2d& p, Eigen::Vector2d& pd,
             Eigen::Vector2d& pdd) const;
  // Joint angles on the elbow branch at path parameter s (used for the start).
  Vec theta_at(double s) const;
  // s(t), ṡ(t), s̈(t).
  void path_parameter(double t, double& s, double& sd, double& sdd) const;

  VecC lambda_d(double t) const;
  // Times in (0, T) where λ_d jumps: the simulator restarts there instead of stepping over them.
  std::vector<double> breakpoints(double T) const;
  int elbow() const { return task_.path.elbow; }

 private:
  std::shared_ptr<const Planar2Arm> robot_;
  ConstraintSpec constraint_;
  TaskSpec task_;
};

}  // namespace hinfcon
