#include "hinfcon/scenario/desired.h"

#include <Eigen/LU>
#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon {

DesiredTrajectory::DesiredTrajectory(std::shared_ptr<const Planar2Arm> robot,
                                     const ConstraintSpec& constraint, const TaskSpec& task)
    : robot_(std::move(robot)), constraint_(constraint), task_(task) {
  if (constraint_.type != "line" && constraint_.type != "circle")
    throw ConfigError("desired path: constraint type must be line or circle, got " +
                      constraint_.type);
  if (task_.lambda_d.time.empty() || task_.lambda_d.time.size() != task_.lambda_d.value.size())
    throw ConfigError("desired path: lambda_d schedule is empty or ragged");
  if (constraint_.type == "line") constraint_.normal.normalize();
}

void DesiredTrajectory::path_parameter(double t, double& s, double& sd, double& sdd) const {
  const PathSpec& p = task_.path;
  const double ph = p.omega * t + p.phase;
  s = p.offset + p.amplitude * std::sin(ph);
  sd = p.amplitude * p.omega * std::cos(ph);
  sdd = -p.amplitude * p.omega * p.omega * std::sin(ph);
}

void DesiredTrajectory::point(double s, double sd, double sdd, Eigen::Vector2d& p,
                              Eigen::Vector2d& pd, Eigen::Vector2d& pdd) const {
  if (constraint_.type == "line") {
    const Eigen::Vector2d tangent(-constraint_.normal.y(), constraint_.normal.x());
    p = constraint_.point + s * tangent;
    pd = sd * tangent;
    pdd = sdd * tangent;
  } else {
    const double r = constraint_.radius, c = std::cos(s), sn = std::sin(s);
    p = constraint_.centre + r * Eigen::Vector2d(c, sn);
    pd = r * sd * Eigen::Vector2d(-sn, c);
    pdd = r * sdd * Eigen::Vector2d(-sn, c) - r * sd * sd * Eigen::Vector2d(c, sn);
  }
}

Vec DesiredTrajectory::theta_at(double s) const {
  Eigen::Vector2d p, pd, pdd;
  point(s, 0.0, 0.0, p, pd, pdd);
  Vec q(2);
  q = robot_->inverse_kinematics(p, task_.path.elbow);
  return q;
}

void DesiredTrajectory::evaluate(double t, DesiredState& out) const {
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
