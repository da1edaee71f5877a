#pragma once
// Built-in serial chains, selectable by name. The source of every number is stated next to it in
// builtin_robots.cpp.
//   planar3  three-link planar arm in a horizontal plane (the planar2 reference links, three times)
//   puma560  Unimation PUMA 560, Armstrong, Khatib & Burdick (1986), modified DH
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/robot/serial_chain.h"

namespace hinfcon {

std::vector<std::string> builtin_robot_names();
// The DH table of a built-in robot; ConfigError listing the known names otherwise.
DhTable builtin_robot_table(const std::string& name);
std::shared_ptr<SerialChain> make_builtin_robot(const std::string& name);

}  // namespace hinfcon
