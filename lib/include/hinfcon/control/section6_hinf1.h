#pragma once
// Section VI: adaptive H∞ control I, (80)–(96). The disturbances are f̃ (weighed by γ1), Φ̃1 (γ2)
// and d (γ3); the virtual system is (82) in x = [σ; μ].
//   R⁻¹ = 2(1+α)²/γ1² I + Ω1ᵀΩ1/γ2² + I/γ3² + K_R                    (89)
//   v   = −½ R⁻¹ σ                                                  (92)
//   q   = ¼ σᵀK_Rσ + (1+α)(1 − (1+α)/(2γ1²)) ‖μ‖²                    (88), q ≻ 0 iff (91)
//   u = N̂⁻¹(τ_d) (72), Φ̂̇1 = Pr{−Γ1Ω1σ} (76), Φ̂̇2 = Pr{Γ2Ω2σ} (77);
//   storage V3 = V0 + ½Φ̃2ᵀΓ2⁻¹Φ̃2 (80);
//   V̇3 + q + vᵀRv ≤ γ1²‖f̃‖² + γ2²‖Φ̃1‖² + γ3²‖d‖², whose integral is (96) (paper/NOTES.md).
#include "hinfcon/control/stabilizer.h"

namespace hinfcon {

struct Hinf1Section {
  static constexpr ControllerKind kKind = ControllerKind::kHinf1;
  static constexpr bool kInverse = true;
  static constexpr bool kProjectsPhi1 = true;     // (76)
  static constexpr bool kStorageHasPhi1 = false;  // V3 (80)
  static constexpr bool kUsesOmega1 = true;
  static constexpr const char* kInequality = "(96)";

  Mat K_R;  // symmetric positive definite
  double alpha = 1.0;
  Eigen::Vector3d gamma{1.5, 2.0, 1.0};  // γ1 (f̃), γ2 (Φ̃1), γ3 (d)

  template <class T>
  void stabilizer(const VecN<T>& sigma, const VecN<T>& mu, const MatPN<T>& Omega1,
                  Stabilizer<T>& out) const {
    const double a1 = 1.0 + alpha;
    const auto& KR = as_scalar<T>(K_R);
    // (89), with lazy products: these matrices are at most 7×7 and this runs at every trial λ
    out.Rinv.noalias() = Omega1.transpose().lazyProduct(Omega1) / T(gamma[1] * gamma[1]);
    out.Rinv.diagonal().array() +=
        T(2.0 * a1 * a1 / (gamma[0] * gamma[0]) + 1.0 / (gamma[2] * gamma[2]));
    out.Rinv += KR;
    out.v.noalias() = T(-0.5) * out.Rinv.lazyProduct(sigma);  // (92)
    out.vRv = T(-0.5) * sigma.dot(out.v);                     // ¼σᵀR⁻¹σ
    const VecN<T> KRs = KR.lazyProduct(sigma);
    out.q = T(0.25) * sigma.dot(KRs) +
            T(a1 * (1.0 - a1 / (2.0 * gamma[0] * gamma[0]))) * mu.squaredNorm();  // (88)
  }
  // d(92) along dΩ1: −½ (dΩ1ᵀ(Ω1σ) + Ω1ᵀ(dΩ1 σ)) / γ², the derivative of v through
  // R⁻¹ ∋ Ω1ᵀΩ1/γ² (the Newton solve of the force loop: Ω1 depends on λ through (33)).
  void stabilizer_derivative(const Vec& sigma, const Vec&, const Regressor& Omega1,
                             const Regressor& dOmega1, Vec& dv) const {
    const ParamVec Os = Omega1.lazyProduct(sigma), dOs = dOmega1.lazyProduct(sigma);
    dv.noalias() = -0.5 / (gamma[1] * gamma[1]) *
                   (dOmega1.transpose().lazyProduct(Os) + Omega1.transpose().lazyProduct(dOs));
  }
  // (96): w = q + vᵀRv − γ1²‖f̃‖² − γ2²‖Φ̃1‖² − γ3²‖d‖².
  double supply_deficit(const Stabilizer<double>& st, const Vec&, const Vec&,
                        const SupplyNorms& w) const {
    return st.q + st.vRv - gamma[0] * gamma[0] * w.f_err2 - gamma[1] * gamma[1] * w.phi1_err2 -
           gamma[2] * gamma[2] * w.d2;
  }
  Weights weights() const { return {gamma[0], gamma[1], gamma[2]}; }
  // (91): q of (88) is positive definite iff γ1² > (1+α)/2.
  bool condition91() const { return gamma[0] * gamma[0] > (1.0 + alpha) / 2.0; }
};

// Throws ConfigError citing (91) when γ1² ≤ (1+α)/2 unless allow_violation.
std::unique_ptr<Design> make_hinf1_design(const Eigen::MatrixXd& K_R, double alpha,
                                          const Eigen::Vector3d& gamma, bool allow_violation);
Hinf1Section make_hinf1_section(const Eigen::MatrixXd& K_R, double alpha,
                                const Eigen::Vector3d& gamma, bool allow_violation);

}  // namespace hinfcon
