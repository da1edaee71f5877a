#pragma once
// Section VII: adaptive H∞ control II, (97)–(107). The disturbances are Φ̃1 (weighed by γ1) and d
// (γ2) — Section VII renumbers the γ's (paper/NOTES.md); f̃ is no disturbance here: it lies in
// the range of Jᵀ and drops out of V̇ by (16). The virtual system is (98).
//   R⁻¹ = Ω1ᵀΩ1/γ1² + I/γ2² + K_R                                   (103)
//   v   = −½ R⁻¹ σ                                                  (105)
//   q   = ¼ σᵀK_Rσ + (1+α)‖μ‖²                                      (102)
//   u = N̂⁻¹(τ_d) (72), Φ̂̇1 = Pr{−Γ1Ω1σ} (76), Φ̂̇2 = Pr{Γ2Ω2σ} (77);
//   storage V3 = V0 + ½Φ̃2ᵀΓ2⁻¹Φ̃2 (80);
//   V̇3 + q + vᵀRv ≤ γ1²‖Φ̃1‖² + γ2²‖d‖², whose integral is (107).
#include "hinfcon/control/stabilizer.h"

namespace hinfcon {

struct Hinf2Section {
  static constexpr ControllerKind kKind = ControllerKind::kHinf2;
  static constexpr bool kInverse = true;
  static constexpr bool kProjectsPhi1 = true;     // (76)
  static constexpr bool kStorageHasPhi1 = false;  // V3 (80)
  static constexpr bool kUsesOmega1 = true;
  static constexpr const char* kInequality = "(107)";

  Mat K_R;  // symmetric positive definite
  double alpha = 1.0;
  Eigen::Vector2d gamma{2.0, 1.0};  // γ1 (Φ̃1), γ2 (d)

  template <class T>
  void stabilizer(const VecN<T>& sigma, const VecN<T>& mu, const MatPN<T>& Omega1,
                  Stabilizer<T>& out) const {
    const auto& KR = as_scalar<T>(K_R);
    // (103), with lazy products: these matrices are at most 7×7 and this runs at every trial λ
    out.Rinv.noalias() = Omega1.transpose().lazyProduct(Omega1) / T(gamma[0] * gamma[0]);
    out.Rinv.diagonal().array() += T(1.0 / (gamma[1] * gamma[1]));
    out.Rinv += KR;
    out.v.noalias() = T(-0.5) * out.Rinv.lazyProduct(sigma);  // (105)
    out.vRv = T(-0.5) * sigma.dot(out.v);                     // ¼σᵀR⁻¹σ
    const VecN<T> KRs = KR.lazyProduct(sigma);
    out.q = T(0.25) * sigma.dot(KRs) + T(1.0 + alpha) * mu.squaredNorm();  // (102)
  }
  // d(105) along dΩ1: −½ (dΩ1ᵀ(Ω1σ) + Ω1ᵀ(dΩ1 σ)) / γ², the derivative of v through
  // R⁻¹ ∋ Ω1ᵀΩ1/γ² (the Newton solve of the force loop: Ω1 depends on λ through (33)).
  void stabilizer_derivative(const Vec& sigma, const Vec&, const Regressor& Omega1,
                             const Regressor& dOmega1, Vec& dv) const {
    const ParamVec Os = Omega1.lazyProduct(sigma), dOs = dOmega1.lazyProduct(sigma);
    dv.noalias() = -0.5 / (gamma[0] * gamma[0]) *
                   (dOmega1.transpose().lazyProduct(Os) + Omega1.transpose().lazyProduct(dOs));
  }
  // (107): w = q + vᵀRv − γ1²‖Φ̃1‖² − γ2²‖d‖².
  double supply_deficit(const Stabilizer<double>& st, const Vec&, const Vec&,
                        const SupplyNorms& w) const {
    return st.q + st.vRv - gamma[0] * gamma[0] * w.phi1_err2 - gamma[1] * gamma[1] * w.d2;
  }
  Weights weights() const { return {std::nullopt, gamma[0], gamma[1]}; }
};

std::unique_ptr<Design> make_hinf2_design(const Eigen::MatrixXd& K_R, double alpha,
                                          const Eigen::Vector2d& gamma);
Hinf2Section make_hinf2_section(const Eigen::MatrixXd& K_R, double alpha,
                                const Eigen::Vector2d& gamma);

}  // namespace hinfcon
