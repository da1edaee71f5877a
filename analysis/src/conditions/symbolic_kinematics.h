#pragma once
// The tool point p(θ) of a serial chain as GiNaC expressions in the joint angles, for the x, y, z
// of a constraint expression (expression_constraint.h). The same recursion as the chain's own
// kinematics (chain_dynamics.h, chain_joint_poses and chain_tool_kinematics): link i sits at
//   X_i(θ_i) = (R0_i + sin θ_i R1_i + (1 − cos θ_i) R2_i,  p0_i + sin θ_i p1_i + (1 − cos θ_i) p2_i)
// in frame i − 1, and p = P.p + P.R tool with P = X_1 ⋯ X_n. Not installed.
#include <ginac/ginac.h>

#include <array>
#include <vector>

#include "hinfcon/robot/chain_dynamics.h"

namespace hinfcon::conditions::detail {

// [x, y, z] of the chain's tool point (m: SerialChain::model(), or a RobotMathsVisitor's visit); `q` holds the n joint-angle symbols. Entries of the
// chain's constant matrices below 1e-15 in magnitude (the round-off of cos(pi/2) in a DH row)
// are taken as exact zeros, so that they drop out of the expressions.
std::array<GiNaC::ex, 3> tool_point(const ChainModel<double>& m, const std::vector<GiNaC::ex>& q);

}  // namespace hinfcon::conditions::detail
