#pragma once
// The residual-region inequalities of Theorems 2–4 integrated over a tail of one run
// (claims.h, residual_region_claim), from the recorded signals:
//
//   Section V, (79):   V̇2 ≤ −(1+α)‖μ‖² − (λ/2)‖σ‖² + ‖d‖²/(2λ),  λ = λ_min(K), S = V2 (73);
//   Section VI, (94):  V̇2 ≤ −½σᵀ{2(1+α)²/γ1² I + Ω1ᵀΩ1/γ2² + I/(2γ3²) + K_R}σ − (1+α)‖μ‖² + γ3²‖d‖²;
//   Section VII:       the same steps with (105): V̇2 ≤ −½σᵀ{Ω1ᵀΩ1/γ1² + I/(2γ2²) + K_R}σ
//                      − (1+α)‖μ‖² + γ2²‖d‖² (σᵀd ≤ ‖σ‖²/(4γ_d²) + γ_d²‖d‖², as between (93)
//                      and (94); the paper writes it for Section VI only).
//
// For the H∞ laws ½σᵀ{…}σ = ½σᵀR⁻¹σ − ‖σ‖²/(4γ_d²) = −σᵀv − ‖σ‖²/(4γ_d²) with v = −½R⁻¹σ the
// recorded stabiliser ((92), (105)), so the quadratic form needs no Ω1. The storage of (94) is V2
// = V0 + ½Φ̃1ᵀΓ1⁻¹Φ̃1 + ½Φ̃2ᵀΓ2⁻¹Φ̃2 (73), the recorded V3 (80) plus the Φ̃1 term.
#include <string>

#include <Eigen/Dense>

#include "hinfcon/reports/claims.h"

namespace hinfcon::reports {

struct ResidualForm {
  enum class Law { kSectionV, kHinf };
  Law law = Law::kSectionV;
  double alpha = 1.0;
  double lambda_K = 0.0;  // Section V: λ_min(K)
  double gamma_d = 0.0;   // H∞ laws: the d channel's γ (γ3 of (96), γ2 of (107))
  Eigen::MatrixXd Gamma1_inverse;  // H∞ laws: V2 = V3 + ½Φ̃1ᵀΓ1⁻¹Φ̃1
};

// ∫ℓ (trapezoidal on the samples of [t0, end]), ∫δ (from the integrator's ∫‖d‖² column) and the
// storage released S(t0) − S(end). Throws ConfigError when the run lacks a signal or has fewer
// than two samples in the tail.
TailBalance tail_balance(const Trajectory& tr, const ResidualForm& form, double t0,
                         const std::string& label);

}  // namespace hinfcon::reports
