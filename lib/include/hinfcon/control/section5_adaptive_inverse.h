#pragma once
// Section V: adaptive control with the adaptive inverse of the input nonlinearity, (72)–(79).
//   v = −Kσ (78) inside τ_d (72); u = N̂⁻¹(τ_d): the smooth dead-zone inverse (53) or the smooth
//   backlash inverse (59), whose parameters Φ̂2 adapt by Φ̂̇2 = Pr{Γ2Ω2σ} (77);
//   Φ̂̇1 = Pr{−Γ1Ω1σ} (76);
//   storage V2 = V0 + ½Φ̃1ᵀΓ1⁻¹Φ̃1 + ½Φ̃2ᵀΓ2⁻¹Φ̃2 (73);
//   V̇2 ≤ −(1+α)‖μ‖² − λmin(K)/2 ‖σ‖² + 1/(2λmin(K)) ‖d‖² (79), d the residual (69).
#include "hinfcon/control/stabilizer.h"

namespace hinfcon {

struct AdaptiveInverseSection {
  static constexpr ControllerKind kKind = ControllerKind::kAdaptiveInverse;
  static constexpr bool kInverse = true;
  static constexpr bool kProjectsPhi1 = true;    // (76)
  static constexpr bool kStorageHasPhi1 = true;  // V2 (73)
  static constexpr bool kUsesOmega1 = false;
  static constexpr const char* kInequality = "(79)";

  Mat K;  // symmetric positive definite
  double alpha = 1.0;
  double k_min = 1.0;  // λmin(K)

  template <class T>
  void stabilizer(const VecN<T>& sigma, const VecN<T>& /*mu*/, const MatPN<T>& /*Omega1*/,
                  Stabilizer<T>& out) const {
    out.Rinv = as_scalar<T>(K);
    out.v = -(out.Rinv.lazyProduct(sigma));  // (78)
    out.q = T(0.0);
    out.vRv = T(0.0);
  }
  // v does not depend on Ω1.
  void stabilizer_derivative(const Vec& sigma, const Vec&, const Regressor&, const Regressor&,
                             Vec& dv) const {
    dv.setZero(sigma.size());
  }
  // (79), second line: w = (1+α)‖μ‖² + λmin/2 ‖σ‖² − ‖d‖²/(2λmin).
  double supply_deficit(const Stabilizer<double>&, const Vec& sigma, const Vec& mu,
                        const SupplyNorms& w) const {
    return (1.0 + alpha) * mu.squaredNorm() + 0.5 * k_min * sigma.squaredNorm() -
           w.d2 / (2.0 * k_min);
  }
  Weights weights() const { return {}; }
};

std::unique_ptr<Design> make_adaptive_inverse_design(const Eigen::MatrixXd& K, double alpha);

}  // namespace hinfcon
