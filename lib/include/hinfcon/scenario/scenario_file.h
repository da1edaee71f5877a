#pragma once
// Reading scenarios: built-in ones by name, or a TOML file by path. Every field is validated; an
// error is a ConfigError whose one-line message names the file, the line and the field, e.g.
//   my.toml:12: robot.m: masses must be positive, got -1
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/scenario/scenario.h"

namespace hinfcon {

// Names of the built-in scenarios ("planar2-wall", "planar2-wall-vertical").
std::vector<std::string> builtin_scenario_names();
// The TOML text of a built-in scenario; throws ConfigError for an unknown name.
std::string builtin_scenario_text(const std::string& name);

// A built-in name, or a path to a .toml file.
Scenario load_scenario(const std::string& name_or_path);
// Parses and validates TOML text; `source` is used in messages (a path or "builtin:<name>").
Scenario parse_scenario(const std::string& text, const std::string& source,
                        const std::string& name);

// A robot with or without a constraint, from a file that holds only what it needs (`hinfcon
// inspect`): [robot] as in a scenario, optionally [constraint]; the other scenario sections are
// allowed and ignored, so a scenario file works too. A built-in scenario's name gives its robot
// and constraint.
struct RobotFile {
  std::string source;
  RobotSpec robot;
  std::optional<ConstraintSpec> constraint;
};
RobotFile load_robot_file(const std::string& name_or_path);
RobotFile parse_robot_file(const std::string& text, const std::string& source);

}  // namespace hinfcon
