#pragma once
// From a checked Scenario to the objects a run needs: the true plant, the desired motion, the
// start state and the integrator options.
#include <memory>

#include "hinfcon/scenario/desired.h"
#include "hinfcon/scenario/scenario.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon {

struct ScenarioSetup {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const Constraint> constraint;
  Partition partition;
  std::shared_ptr<const DesiredTrajectory> desired;
  Vec q0, qd0;      // start, θ(0) on the constraint
  SimOptions options;

  // The plant with an ideal actuator (control/factory.h puts the requested one in).
  Plant plant() const { return Plant{robot, constraint, partition, Actuator()}; }
};

// Throws ConfigError when the robot, constraint or start cannot be built.
ScenarioSetup build_setup(const Scenario& s);

// The robot of a scenario with the parameters of the spec: a Planar2Arm for type planar2, a
// SerialChain of spec.chain otherwise.
std::shared_ptr<const RobotModel> build_robot(const RobotSpec& spec);
std::shared_ptr<const Constraint> build_constraint(const ConstraintSpec& spec,
                                                   std::shared_ptr<const RobotModel> robot);

// The joint angles the partition is chosen at when the scenario does not fix it (start.theta,
// else task.joint.guess, else the path-form start θ at start.path_parameter), and the partition:
// constraint.theta1 or the best-conditioned J2 there.
Vec reference_configuration(const Scenario& s, const std::shared_ptr<const RobotModel>& robot);
Partition scenario_partition(const Scenario& s, const Constraint& c, const Vec& reference);

// The desired motion of the scenario: the joint form when task.joint is given, else the planar2
// path form. `reference` is the fallback guess for θ_d(0) of the joint form.
std::shared_ptr<const DesiredTrajectory> build_desired(
    const Scenario& s, const std::shared_ptr<const RobotModel>& robot,
    const std::shared_ptr<const Constraint>& constraint, const Partition& partition,
    const Vec& reference);

}  // namespace hinfcon
