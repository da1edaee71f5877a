#pragma once
// From a checked Scenario to the objects a run needs: the true plant, the desired motion, the
// start state and the integrator options.
#include <memory>

#include "hinfcon/scenario/desired.h"
#include "hinfcon/scenario/scenario.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon {

struct ScenarioSetup {
  std::shared_ptr<const Planar2Arm> robot;
  std::shared_ptr<const Constraint> constraint;
  Partition partition;
  std::shared_ptr<const DesiredTrajectory> desired;
  Vec q0, qd0;      // start, θ(0) on the constraint
  SimOptions options;

  Plant plant() const { return Plant{robot, constraint, partition}; }
};

// Throws ConfigError when the robot, constraint or start cannot be built.
ScenarioSetup build_setup(const Scenario& s);

// The robot of a scenario with the parameters of the spec (used by controllers for Φ1 sizes).
std::shared_ptr<const Planar2Arm> build_robot(const RobotSpec& spec);
std::shared_ptr<const Constraint> build_constraint(const ConstraintSpec& spec,
                                                   std::shared_ptr<const RobotModel> robot);

}  // namespace hinfcon
