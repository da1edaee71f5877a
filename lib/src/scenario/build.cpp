#include "hinfcon/scenario/build.h"

#include "hinfcon/common/error.h"
#include "hinfcon/constraint/surfaces.h"

namespace hinfcon {

std::shared_ptr<const Planar2Arm> build_robot(const RobotSpec& spec) {
  if (spec.type != "planar2")
    throw ConfigError("robot.type: only planar2 is built in, got " + spec.type);
  return std::make_shared<Planar2Arm>(spec.planar2);
}

std::shared_ptr<const Constraint> build_constraint(const ConstraintSpec& spec,
                                                   std::shared_ptr<const RobotModel> robot) {
  if (spec.type == "line") return make_line_constraint(std::move(robot), spec.point, spec.normal);
  if (spec.type == "circle")
    return make_circle_constraint(std::move(robot), spec.centre, spec.radius);
  throw ConfigError("constraint.type: expected line or circle, got " + spec.type);
}

ScenarioSetup build_setup(const Scenario& s) {
  ScenarioSetup out;
  out.robot = build_robot(s.robot);
  out.constraint = build_constraint(s.constraint, out.robot);
  out.desired = std::make_shared<DesiredTrajectory>(out.robot, s.constraint, s.task);
  const int n = out.robot->dof();
  if (s.start.theta) {
    out.q0 = *s.start.theta;
  } else if (s.start.path_parameter) {
    out.q0 = out.desired->theta_at(*s.start.path_parameter);
  } else {
    throw ConfigError("start: give path_parameter or theta");
  }
  out.qd0 = s.start.theta_dot.size() == n ? s.start.theta_dot : Vec(Vec::Zero(n));
  if (s.constraint.partition) {
    out.partition = *s.constraint.partition;
  } else {
    VecC psi;
    MatCN J;
    out.constraint->value_and_jacobian(out.q0, psi, J);
    out.partition = best_partition(J);
  }
  out.partition.validate(n, out.constraint->num_constraints());
  out.options.T = s.numerics.T;
  out.options.rtol = s.numerics.rtol;
  out.options.atol = s.numerics.atol;
  out.options.output_rate = s.numerics.output_rate;
  out.options.project_start = s.start.project;
  return out;
}

}  // namespace hinfcon
