#include "hinfcon/scenario/desired.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

// Continuation step: θ¹_d moves at most kNodeAngle rad between nodes (|θ̇¹_d,j| ≤ |A_j ω_j|), and
// nodes are at most kMaxNodeStep s apart. Newton from the first-order prediction then starts
// O(h²) from the solution and converges in one or two iterations.
constexpr double kNodeAngle = 0.01;    // rad
constexpr double kMaxNodeStep = 0.01;  // s
// |det J2| below this on the desired motion: two branches of θ²(θ¹) meet and the continuation
// cannot tell them apart (and θ̇²_d = −J2⁻¹J1θ̇¹_d is unbounded).
constexpr double kSingularJ2 = 1e-9;

void check_schedule(const LambdaSchedule& s, int m) {
  if (s.time.empty() || s.time.size() != s.value.size())
    throw ConfigError("desired motion: lambda_d schedule is empty or ragged");
  for (const VecC& v : s.value)
    if (v.size() != m)
      throw ConfigError("desired motion: lambda_d has " + std::to_string(v.size()) +
                        " value(s) per row, the constraint has m = " + std::to_string(m));
}

}  // namespace

DesiredTrajectory::DesiredTrajectory(std::shared_ptr<const Planar2Arm> robot,
                                     const ConstraintSpec& constraint, const TaskSpec& task)
    : robot_(std::move(robot)), constraint_spec_(constraint), task_(task) {
  if (constraint_spec_.type != "line" && constraint_spec_.type != "circle")
    throw ConfigError("desired path: constraint type must be line or circle, got " +
                      constraint_spec_.type);
  check_schedule(task_.lambda_d, 1);
  if (constraint_spec_.type == "line") constraint_spec_.normal.normalize();
}

DesiredTrajectory::DesiredTrajectory(std::shared_ptr<const Constraint> constraint,
                                     Partition partition, const JointMotionSpec& joint,
                                     const LambdaSchedule& lambda_d, const Vec& guess)
    : constraint_(std::move(constraint)), partition_(std::move(partition)), joint_(joint) {
  const int n = constraint_->dof(), m = constraint_->num_constraints(), r = n - m;
  partition_.validate(n, m);
  task_.lambda_d = lambda_d;
  check_schedule(task_.lambda_d, m);
  for (const Eigen::VectorXd* v : {&joint_.offset, &joint_.amplitude, &joint_.omega, &joint_.phase})
    if (v->size() != r)
      throw ConfigError("desired motion: task.joint needs " + std::to_string(r) +
                        " value(s) per key (r = n - m independent joints), got " +
                        std::to_string(v->size()));
  if (guess.size() != n)
    throw ConfigError("desired motion: the guess for theta_d(0) needs " + std::to_string(n) +
                      " joint angles, got " + std::to_string(guess.size()));
  const double speed = joint_.amplitude.cwiseProduct(joint_.omega).cwiseAbs().maxCoeff();
  step_ = speed > kNodeAngle / kMaxNodeStep ? kNodeAngle / speed : kMaxNodeStep;
  Node first{guess, Vec::Zero(n)};
  solve_at(0.0, first.theta, first.theta_dot);
  nodes_.push_back(first);
}

void DesiredTrajectory::independent(double t, Vec& x, Vec& xd, Vec& xdd) const {
  const int r = static_cast<int>(joint_.offset.size());
  x.resize(r);
  xd.resize(r);
  xdd.resize(r);
  for (int j = 0; j < r; ++j) {
    const double a = joint_.amplitude[j], w = joint_.omega[j], ph = w * t + joint_.phase[j];
    x[j] = joint_.offset[j] + a * std::sin(ph);
    xd[j] = a * w * std::cos(ph);
    xdd[j] = -a * w * w * std::sin(ph);
  }
}

void DesiredTrajectory::solve_at(double t, Vec& q, Vec& qd) const {
  const int n = constraint_->dof();
  Vec x, xd, xdd;
  independent(t, x, xd, xdd);
  for (size_t j = 0; j < partition_.independent.size(); ++j) q[partition_.independent[j]] = x[j];
  try {
    solve_dependent(*constraint_, partition_, q);
  } catch (const ConfigError& e) {
    throw NumericalError("desired motion: theta2_d cannot be solved from Psi = 0", t,
                         format_vector(q), e.what());
  }
  VecC psi;
  MatCN J, J1;
  MatC J2;
  constraint_->value_and_jacobian(q, psi, J);
  split_jacobian(partition_, J, J1, J2);
  // One more Newton step past the tolerance of solve_dependent (which may stop without a step
  // when the prediction is already within it): θ²_d is then at round-off for every t, so it is
  // smooth to that level and difference quotients of it are clean.
  const VecC dx = SmallSolver(J2).solve(psi);
  for (size_t i = 0; i < partition_.dependent.size(); ++i) q[partition_.dependent[i]] -= dx[i];
  constraint_->value_and_jacobian(q, psi, J);
  split_jacobian(partition_, J, J1, J2);
  const double det = J2.determinant();
  if (!(std::abs(det) > kSingularJ2))
    throw NumericalError("desired motion: J2 is singular on theta_d (branches of theta2(theta1) "
                         "meet; choose other independent joints or a smaller motion)",
                         t, format_vector(q), "|det J2| = " + std::to_string(std::abs(det)));
  qd.resize(n);
  qd.setZero();
  for (size_t j = 0; j < partition_.independent.size(); ++j) qd[partition_.independent[j]] = xd[j];
  dependent_velocity(partition_, J, qd);
}

void DesiredTrajectory::reserve_horizon(double T) const {
  constexpr double kMaxReservedNodes = 65536.0;
  if (!joint_form() || !(T > 0.0)) return;
  const auto n = static_cast<size_t>(std::min(std::floor(T / step_) + 2.0, kMaxReservedNodes));
  const std::lock_guard<std::mutex> lock(mutex_);
  if (nodes_.capacity() < n) nodes_.reserve(n);
}

void DesiredTrajectory::evaluate_joint(double t, DesiredState& out) const {
  const double tn = std::max(t, 0.0);
  const size_t k = static_cast<size_t>(std::floor(tn / step_));
  Node node;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    while (nodes_.size() <= k) {
      const Node& last = nodes_.back();
      Node next{last.theta + step_ * last.theta_dot, Vec()};
      solve_at(step_ * static_cast<double>(nodes_.size()), next.theta, next.theta_dot);
      nodes_.push_back(std::move(next));
    }
    node = nodes_[k];
  }
  const double dt = t - step_ * static_cast<double>(k);
  out.theta = node.theta + dt * node.theta_dot;
  solve_at(t, out.theta, out.theta_dot);
  // θ̈_d: J θ̈_d = −J̇ θ̇_d with θ̈¹_d given.
  Vec x, xd, xdd;
  independent(t, x, xd, xdd);
  ConstraintEval c;
  constraint_->evaluate(out.theta, out.theta_dot, c);
  MatCN J1;
  MatC J2;
  split_jacobian(partition_, c.J, J1, J2);
  const VecC rhs = J1 * xdd + c.J_dot * out.theta_dot;
  const VecC a2 = -SmallSolver(J2).solve(rhs);
  out.theta_ddot.resize(out.theta.size());
  for (size_t j = 0; j < partition_.independent.size(); ++j)
    out.theta_ddot[partition_.independent[j]] = xdd[j];
  for (size_t i = 0; i < partition_.dependent.size(); ++i)
    out.theta_ddot[partition_.dependent[i]] = a2[i];
}

void DesiredTrajectory::evaluate(double t, DesiredState& out) const {
  if (joint_form())
    evaluate_joint(t, out);
  else
    evaluate_path(t, out);
}

void DesiredTrajectory::path_parameter(double t, double& s, double& sd, double& sdd) const {
  if (joint_form()) throw ConfigError("desired motion: the joint form has no path parameter");
  const PathSpec& p = task_.path;
  const double ph = p.omega * t + p.phase;
  s = p.offset + p.amplitude * std::sin(ph);
  sd = p.amplitude * p.omega * std::cos(ph);
  sdd = -p.amplitude * p.omega * p.omega * std::sin(ph);
}

void DesiredTrajectory::point(double s, double sd, double sdd, Eigen::Vector2d& p,
                              Eigen::Vector2d& pd, Eigen::Vector2d& pdd) const {
  if (constraint_spec_.type == "line") {
    const Eigen::Vector2d tangent(-constraint_spec_.normal.y(), constraint_spec_.normal.x());
    p = constraint_spec_.point + s * tangent;
    pd = sd * tangent;
    pdd = sdd * tangent;
  } else {
    const double r = constraint_spec_.radius, c = std::cos(s), sn = std::sin(s);
    p = constraint_spec_.centre + r * Eigen::Vector2d(c, sn);
    pd = r * sd * Eigen::Vector2d(-sn, c);
    pdd = r * sdd * Eigen::Vector2d(-sn, c) - r * sd * sd * Eigen::Vector2d(c, sn);
  }
}

Vec DesiredTrajectory::theta_at(double s) const {
  if (joint_form()) throw ConfigError("desired motion: the joint form has no path parameter");
  Eigen::Vector2d p, pd, pdd;
  point(s, 0.0, 0.0, p, pd, pdd);
  Vec q(2);
  q = robot_->inverse_kinematics(p, task_.path.elbow);
  return q;
}

void DesiredTrajectory::evaluate_path(double t, DesiredState& out) const {
  double s, sd, sdd;
  path_parameter(t, s, sd, sdd);
  Eigen::Vector2d p, pd, pdd;
  point(s, sd, sdd, p, pd, pdd);
  out.theta.resize(2);
  out.theta = robot_->inverse_kinematics(p, task_.path.elbow);
  TaskKinematics k;
  Vec zero = Vec::Zero(2);
  robot_->kinematics(out.theta, zero, k);
  const Eigen::Matrix2d Jp = k.Jp.topRows<2>();
  const Eigen::PartialPivLU<Eigen::Matrix2d> lu(Jp);
  if (!(std::abs(Jp.determinant()) > 1e-12))
    throw NumericalError("desired path passes through a kinematic singularity", t,
                         format_vector(out.theta), "det Jp = 0");
  out.theta_dot = lu.solve(pd);
  robot_->kinematics(out.theta, out.theta_dot, k);
  out.theta_ddot = lu.solve(pdd - k.Jp_dot.topRows<2>() * out.theta_dot);
}

VecC DesiredTrajectory::lambda_d(double t) const {
  const auto& sch = task_.lambda_d;
  size_t k = 0;
  while (k + 1 < sch.time.size() && t >= sch.time[k + 1]) ++k;
  return sch.value[k];
}

std::vector<double> DesiredTrajectory::breakpoints(double T) const {
  std::vector<double> b;
  for (size_t k = 1; k < task_.lambda_d.time.size(); ++k)
    if (task_.lambda_d.time[k] > 0.0 && task_.lambda_d.time[k] < T)
      b.push_back(task_.lambda_d.time[k]);
  return b;
}

}  // namespace hinfcon
