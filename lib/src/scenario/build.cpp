#include "hinfcon/scenario/build.h"

#include "hinfcon/common/error.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/sim/integrator.h"

namespace hinfcon {

std::shared_ptr<const RobotModel> build_robot(const RobotSpec& spec) {
  if (spec.type == "planar2") return std::make_shared<Planar2Arm>(spec.planar2);
  if (spec.type == "builtin" || spec.type == "dh" || spec.type == "urdf")
    return std::make_shared<SerialChain>(spec.chain);
  throw ConfigError("robot.type: expected planar2, builtin, dh or urdf, got " + spec.type);
}

std::shared_ptr<const Constraint> build_constraint(const ConstraintSpec& spec,
                                                   std::shared_ptr<const RobotModel> robot) {
  if (spec.type == "line") return make_line_constraint(std::move(robot), spec.point, spec.normal);
  if (spec.type == "circle")
    return make_circle_constraint(std::move(robot), spec.centre, spec.radius);
  if (spec.type == "plane")
    return make_plane_constraint(std::move(robot), spec.point3, spec.normal3);
  if (spec.type == "sphere")
    return make_sphere_constraint(std::move(robot), spec.centre3, spec.radius);
  throw ConfigError("constraint.type: expected line, circle, plane or sphere, got " + spec.type);
}

Vec reference_configuration(const Scenario& s, const std::shared_ptr<const RobotModel>& robot) {
  if (s.start.theta) return *s.start.theta;
  if (s.task.joint && s.task.joint->guess) return *s.task.joint->guess;
  if (s.start.path_parameter) {
    const auto arm = std::dynamic_pointer_cast<const Planar2Arm>(robot);
    if (!arm)
      throw ConfigError("start.path_parameter: the path form needs robot.type = planar2; give "
                        "start.theta or task.joint.guess");
    return DesiredTrajectory(arm, s.constraint, s.task).theta_at(*s.start.path_parameter);
  }
  throw ConfigError("start: give path_parameter or theta (or task.joint.guess with desired)");
}

Partition scenario_partition(const Scenario& s, const Constraint& c, const Vec& reference) {
  Partition P;
  if (s.constraint.partition) {
    P = *s.constraint.partition;
  } else {
    VecC psi;
    MatCN J;
    c.value_and_jacobian(reference, psi, J);
    P = best_partition(J);
  }
  P.validate(c.dof(), c.num_constraints());
  return P;
}

std::shared_ptr<const DesiredTrajectory> build_desired(
    const Scenario& s, const std::shared_ptr<const RobotModel>& robot,
    const std::shared_ptr<const Constraint>& constraint, const Partition& partition,
    const Vec& reference) {
  if (s.task.joint) {
    const Vec guess = s.task.joint->guess ? *s.task.joint->guess : reference;
    return std::make_shared<DesiredTrajectory>(constraint, partition, *s.task.joint,
                                               s.task.lambda_d, guess);
  }
  const auto arm = std::dynamic_pointer_cast<const Planar2Arm>(robot);
  if (!arm)
    throw ConfigError("task.path: the path form needs robot.type = planar2; give [task.joint]");
  return std::make_shared<DesiredTrajectory>(arm, s.constraint, s.task);
}

ScenarioSetup build_setup(const Scenario& s) {
  ScenarioSetup out;
  out.robot = build_robot(s.robot);
  out.constraint = build_constraint(s.constraint, out.robot);
  const Vec reference = reference_configuration(s, out.robot);
  out.partition = scenario_partition(s, *out.constraint, reference);
  out.desired = build_desired(s, out.robot, out.constraint, out.partition, reference);
  const int n = out.robot->dof();
  if (s.start.theta) {
    out.q0 = *s.start.theta;
  } else if (s.start.path_parameter) {
    out.q0 = out.desired->theta_at(*s.start.path_parameter);
  } else if (s.start.desired) {
    DesiredState d;
    out.desired->evaluate(0.0, d);
    out.q0 = d.theta;
  } else {
    throw ConfigError("start: give path_parameter, theta or desired = true");
  }
  out.qd0 = s.start.theta_dot.size() == n ? s.start.theta_dot : Vec(Vec::Zero(n));
  out.options.T = s.numerics.T;
  out.options.rtol = s.numerics.rtol;
  out.options.atol = s.numerics.atol;
  out.options.output_rate = s.numerics.output_rate;
  out.options.method = s.numerics.method.value_or(default_integrator(s.numerics.mode));
  out.options.project_start = s.start.project;
  return out;
}

}  // namespace hinfcon
