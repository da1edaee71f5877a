#pragma once
// The desired constrained motion: θ_d(t) with exact θ̇_d, θ̈_d on Ψ(θ_d) = 0, and λ_d(t).
// f_d = J(θ)ᵀ λ_d at the measured θ (paper/NOTES.md).
#include <memory>
#include <mutex>
#include <vector>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/scenario/scenario.h"

namespace hinfcon {

struct DesiredState {
  Vec theta, theta_dot, theta_ddot;
};

class DesiredTrajectory {
 public:
  // Path form (planar2 only): a point moving along the scenario's line or circle with path
  // parameter s(t) = offset + amplitude sin(ω t + phase), mapped to joint space by the planar2
  // inverse kinematics on the given elbow branch: θ̇_d = Jp⁻¹ṗ_d, θ̈_d = Jp⁻¹(p̈_d − J̇p θ̇_d).
  DesiredTrajectory(std::shared_ptr<const Planar2Arm> robot, const ConstraintSpec& constraint,
                    const TaskSpec& task);

  // Joint form (any robot, any constraint): θ¹_d(t) from the sinusoids of `joint` on the
  // partition's independent joints, θ²_d(t) solving Ψ(θ¹_d, θ²_d) = 0 (solve_dependent), and from
  // the implicit-function theorem (Ψ̇ = 0, Ψ̈ = 0)
  //   θ̇²_d = −J2⁻¹ J1 θ̇¹_d,   θ̈²_d = −J2⁻¹ (J1 θ̈¹_d + J̇ θ̇_d).
  // The branch is fixed by continuation: θ²_d(0) by Newton from the θ² entries of `guess`, then
  // nodes t_k = k h, each Newton solve started from the previous node's first-order prediction
  // θ²_k + h θ̇²_k. An evaluation at t starts Newton from the prediction of node ⌊t/h⌋, so the
  // result does not depend on the order of the calls. Nodes are added on demand (thread-safe).
  // ConfigError when the sizes do not match, NumericalError (t = 0) when θ_d(0) cannot be found.
  DesiredTrajectory(std::shared_ptr<const Constraint> constraint, Partition partition,
                    const JointMotionSpec& joint, const LambdaSchedule& lambda_d,
                    const Vec& guess);

  bool joint_form() const { return static_cast<bool>(constraint_); }

  // θ_d, θ̇_d, θ̈_d at t. Joint form: NumericalError when the continuation meets a singular J2
  // (two branches of θ²(θ¹) meet) or Newton fails.
  void evaluate(double t, DesiredState& out) const;
  // Joint form: room for the continuation nodes of [0, T] (at most 65,536 of them, 8 MB), so that
  // evaluations on a run of horizon T allocate nothing (issue 17: no heap allocation inside a
  // right-hand side). Beyond the cap the table still grows on demand. Path form: nothing.
  void reserve_horizon(double T) const;
  // Path form only: task-space point, velocity and acceleration for path parameter s and rates.
  void point(double s, double sd, double sdd, Eigen::Vector2d& p, Eigen::Vector2d& pd,
             Eigen::Vector2d& pdd) const;
  // Path form only: joint angles on the elbow branch at path parameter s (used for the start).
  Vec theta_at(double s) const;
  // Path form only: s(t), ṡ(t), s̈(t).
  void path_parameter(double t, double& s, double& sd, double& sdd) const;
  // Joint form only: θ¹_d(t) and its rates, in the order of partition().independent.
  void independent(double t, Vec& x, Vec& xd, Vec& xdd) const;
  const Partition& partition() const { return partition_; }
  // Joint form only: the continuation step h, s.
  double step() const { return step_; }

  VecC lambda_d(double t) const;
  // Times in (0, T) where λ_d jumps: the simulator restarts there instead of stepping over them.
  std::vector<double> breakpoints(double T) const;
  int elbow() const { return task_.path.elbow; }

 private:
  void evaluate_path(double t, DesiredState& out) const;
  void evaluate_joint(double t, DesiredState& out) const;
  // θ_d(t), θ̇_d(t) from the starting guess q (θ² entries), which is overwritten.
  void solve_at(double t, Vec& q, Vec& qd) const;

  std::shared_ptr<const Planar2Arm> robot_;
  ConstraintSpec constraint_spec_;
  TaskSpec task_;

  std::shared_ptr<const Constraint> constraint_;
  Partition partition_;
  JointMotionSpec joint_;
  double step_ = 0.0;
  struct Node {
    Vec theta, theta_dot;
  };
  mutable std::mutex mutex_;
  mutable std::vector<Node> nodes_;
};

}  // namespace hinfcon
