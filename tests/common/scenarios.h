#pragma once
// Scenario text the tests share.
#include <string>

namespace hinfcon::test {

// A spatial scenario of tests/scenario/test_scenario_chain.cpp and tests/hji/test_hji_chain.cpp
// (not the shipped lib/scenarios/puma560-plane.toml): the PUMA 560 with its wrist centre on the
// plane z = 0.3 m. θ¹ = q1, q3, q4, q5, q6 sweep; q2 follows from Ψ = 0 (at q = 0,
// ∂z/∂q2 = −0.4318 m, regular).
inline const std::string kPumaWristOnPlane = R"([robot]
type = "builtin"
name = "puma560"

[constraint]
type = "plane"
point = [0.0, 0.0, 0.3]
normal = [0.0, 0.0, 1.0]
tool = [0.0, 0.0, 0.05]
theta1 = [1, 3, 4, 5, 6]

[task]
joint = { offset = [0.0, 0.0, 0.0, 0.0, 0.0], amplitude = [0.3, 0.2, 0.4, 0.3, 0.5], omega = [1.0, 1.3, 0.7, 1.7, 2.1], guess = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0] }
lambda_d = [[0.0, -5.0]]

[start]
desired = true

[controller]
K = 20.0
K_R = 20.0
gamma_hinf1 = [1.5, 2.0, 1.0]
gamma_hinf2 = [2.0, 1.0]
Gamma1 = 2.0
Gamma2 = 1.0
phi1_box_margin = 0.5

[numerics]
T = 5.0
)";

}  // namespace hinfcon::test
