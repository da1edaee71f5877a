#pragma once
// Serial chains from URDF (read with liburdfdom). The robot must be one chain from the root link:
// revolute or continuous joints, possibly with fixed joints between them.
//
// Each revolute joint becomes a RevoluteJoint with before = the joint <origin> (parent link frame
// to joint frame), the joint <axis>, and after = identity, so link frame i is the URDF child link
// frame. A link attached by a fixed joint is merged into the moving link before it (its inertia
// added, its frame carried into the next joint's placement); fixed links before the first
// revolute joint belong to the base, whose inertia is ignored. The end-effector point is the
// origin of the last link of the chain, in the frame of the last moving link. Gravity is
// (0, 0, −9.81) m/s² in the root link frame. Each <inertial> gives the mass, the centre of mass
// (origin xyz), and the inertia tensor about it in the axes of origin rpy.
//
// ConfigError, naming the file and the joint or link, for: a file that does not parse, a number
// that is not finite (with its line), a prismatic, floating or planar joint, a branch (a link with
// two or more child joints), a link turned by a revolute joint without <inertial>, a negative
// mass, and a zero axis. A massless or physically inconsistent <inertial> (check_link_inertia) is
// a warning: a link attached by a fixed joint in SerialChainDescription::warnings, a moving link
// (with the links fixed to it merged) in SerialChain::warnings(), named by its URDF link.
#include <string>

#include "hinfcon/robot/serial_chain.h"

namespace hinfcon {

SerialChainDescription load_urdf_file(const std::string& path);
// `source` names the text in messages.
SerialChainDescription load_urdf_string(const std::string& xml,
                                        const std::string& source = "<string>");

}  // namespace hinfcon
