#pragma once
// The four controller designs of the paper (one source file each under src/control/).
#include <memory>

#include "hinfcon/control/controller.h"

namespace hinfcon {

// Section III, (35)–(37): v = −Kσ inside (35); u = τ (no inverse); storage V1 (41);
// dissipation (42): V̇1 = −σᵀKσ − (1+α)‖μ‖² (+ σᵀ(τ − τ_d) when the actuator is not ideal).
std::unique_ptr<ControllerDesign> make_adaptive_design(const Eigen::MatrixXd& K, double alpha);
// Section V, (72), (76)–(78): v = −Kσ, u = N̂⁻¹(τ_d); storage V2 (73); dissipation (79):
// V̇2 ≤ −(1+α)‖μ‖² − λmin(K)/2 ‖σ‖² + 1/(2λmin(K)) ‖d‖².
std::unique_ptr<ControllerDesign> make_adaptive_inverse_design(const Eigen::MatrixXd& K,
                                                               double alpha);
// Section VI, (88)–(92): v = −½R⁻¹σ with R⁻¹ = 2(1+α)²/γ1² I + Ω1ᵀΩ1/γ2² + I/γ3² + K_R;
// q = ¼σᵀK_Rσ + (1+α)(1 − (1+α)/(2γ1²))‖μ‖²; storage V3 (80); dissipation (96).
// Throws ConfigError citing (91) when γ1² ≤ (1+α)/2 unless allow_violation.
std::unique_ptr<ControllerDesign> make_hinf1_design(const Eigen::MatrixXd& K_R, double alpha,
                                                    const Eigen::Vector3d& gamma,
                                                    bool allow_violation);
// Section VII, (102)–(105): R⁻¹ = Ω1ᵀΩ1/γ1² + I/γ2² + K_R, q = ¼σᵀK_Rσ + (1+α)‖μ‖²; (107).
std::unique_ptr<ControllerDesign> make_hinf2_design(const Eigen::MatrixXd& K_R, double alpha,
                                                    const Eigen::Vector2d& gamma);

// Throws ConfigError unless M is square of size n, symmetric and positive definite.
void check_spd(const Eigen::MatrixXd& M, long n, const char* what);

}  // namespace hinfcon
