#pragma once
// The readers of the sections of a scenario file, put together by parse_scenario
// (scenario_file.cpp), and the checks that need the built models (validate.cpp). Every problem is
// a ConfigError "<file>:<line>: <field>: <what>" (common/toml_reader.h). Not installed.
#include <string>

#include "hinfcon/common/toml_reader.h"
#include "hinfcon/scenario/scenario.h"

namespace hinfcon::detail {

// [robot]; `source` locates a relative URDF file.
void read_robot(const TomlTable& t, const std::string& source, RobotSpec& out);
// [constraint]; `task_dim`: 2 for a planar robot (line, circle), 3 for a spatial one (plane,
// sphere).
void read_constraint(const TomlTable& t, const RobotSpec& robot, int n, int task_dim,
                     ConstraintSpec& out);
// [task]; `planar2`: the path form (elbow, path) is available; otherwise [task.joint] is required.
void read_task(const TomlTable& t, bool planar2, int n, int m, TaskSpec& out);
// [start]; `joint_form`: the task is [task.joint] (start.desired allowed, start.path_parameter
// not).
void read_start(const TomlTable& t, int n, bool joint_form, StartSpec& out);
// [actuator]: the dead-zone (47) and the backlash (51).
void read_actuator(const TomlTable& t, int n, ActuatorSpec& out);
// [controller]; `gamma2_size` is the size of the actuator parameter vector Φ2 that Gamma2 adapts,
// `phi1` the true Φ1 that the default estimate and box scale.
void read_controller(const TomlTable& t, int n, int gamma2_size, const Eigen::VectorXd& phi1,
                     ControllerSpec& out);
// [numerics]
void read_numerics(const TomlTable& t, NumericsSpec& out);
// [disturbance]: exogenous channels (control/exogenous.h).
void read_disturbance(const TomlTable& t, int n, int m, DisturbanceSpec& out);

// The checks that need the models: start on the constraint, J2 regular there, the desired motion
// feasible on [0, T]. `top` is the file's top-level table.
void check_motion(const TomlTable& top, const Scenario& sc);

}  // namespace hinfcon::detail
