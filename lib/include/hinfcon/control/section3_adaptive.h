#pragma once
// Section III: conventional adaptive control under the constraint, (35)–(37), (40)–(42).
//   v = −Kσ inside (35); u = τ_d (no inverse of the input nonlinearity);
//   Φ̂̇1 = −Γ1Ω1σ (37), without projection;
//   storage V1 = V0 + ½Φ̃1ᵀΓ1⁻¹Φ̃1 (41), V0 = ½σᵀMσ + (1+α)/(2κ)‖μ‖² (40);
//   V̇1 = −σᵀKσ − (1+α)‖μ‖² (42) (+ σᵀ(τ − τ_d) when the actuator is not ideal: a dead-zone or
//   backlash breaks (42), which the paper's Section IV sets out to repair).
#include "hinfcon/control/stabilizer.h"

namespace hinfcon {

struct AdaptiveSection {
  static constexpr ControllerKind kKind = ControllerKind::kAdaptive;
  static constexpr bool kInverse = false;
  static constexpr bool kProjectsPhi1 = false;   // (37)
  static constexpr bool kStorageHasPhi1 = true;  // V1 (41)
  static constexpr bool kUsesOmega1 = false;
  static constexpr const char* kInequality = "(42)";

  Mat K;  // symmetric positive definite
  double alpha = 1.0;

  template <class T>
  void stabilizer(const VecN<T>& sigma, const VecN<T>& /*mu*/, const MatPN<T>& /*Omega1*/,
                  Stabilizer<T>& out) const {
    out.Rinv = as_scalar<T>(K);
    out.v = -(out.Rinv.lazyProduct(sigma));  // −Kσ of (35)
    out.q = T(0.0);
    out.vRv = T(0.0);
  }
  // v does not depend on Ω1.
  void stabilizer_derivative(const Vec& sigma, const Vec&, const Regressor&, const Regressor&,
                             Vec& dv) const {
    dv.setZero(sigma.size());
  }
  // (42): S(t) − S(0) + ∫(σᵀKσ + (1+α)‖μ‖²) = 0 on the ideal actuator.
  double supply_deficit(const Stabilizer<double>&, const Vec& sigma, const Vec& mu,
                        const SupplyNorms&) const {
    return sigma.dot(K * sigma) + (1.0 + alpha) * mu.squaredNorm();
  }
  Weights weights() const { return {}; }
};

// Checks K (symmetric positive definite, at most kMaxDof joints).
std::unique_ptr<Design> make_adaptive_design(const Eigen::MatrixXd& K, double alpha);

}  // namespace hinfcon
