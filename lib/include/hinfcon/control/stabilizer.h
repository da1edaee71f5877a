#pragma once
// What differs between the paper's Sections III, V, VI and VII: the stabilising term v, the
// weight R⁻¹ it is built from, the output q(x) + vᵀRv, which storage the section uses, whether
// the input nonlinearity is inverted and Φ̂1 projected, and the supply of its dissipation
// inequality. Each section is one struct in its own header (section3_adaptive.h,
// section5_adaptive_inverse.h, section6_hinf1.h, section7_hinf2.h) whose maths is written once as
// templates on the scalar: the simulator runs it on double, the force loop's Newton solve
// differentiates it with ceres::Jet (SectionDesign below), and the HJI check encloses it over
// boxes with intervals and dual numbers (analysis/hji).
//
// A section S provides
//   static constexpr ControllerKind kKind;
//   static constexpr bool kInverse;          u = N̂⁻¹(τ_d) (53)/(59), else u = τ_d
//   static constexpr bool kProjectsPhi1;     Φ̂̇1 = Pr{−Γ1Ω1σ} (76), else −Γ1Ω1σ (37)
//   static constexpr bool kStorageHasPhi1;   the storage holds ½Φ̃1ᵀΓ1⁻¹Φ̃1 (V1, V2), else V3 (80)
//   static constexpr bool kUsesOmega1;       v depends on Ω1 (VI, VII) or not (III, V: v = −Kσ)
//   static constexpr const char* kInequality;  "(42)", "(79)", "(96)", "(107)"
//   template <class T> void stabilizer(const VecN<T>& σ, const VecN<T>& μ, const MatPN<T>& Ω1,
//                                      Stabilizer<T>& out) const;
//   double supply_deficit(const Stabilizer<double>& st, const Vec& σ, const Vec& μ,
//                         const SupplyNorms& w) const;      w of S(t) − S(0) + ∫w ≤ 0
//   Weights weights() const;                              the γ of each disturbance channel
#include <ceres/jet.h>

#include <memory>
#include <optional>
#include <string>

#include "hinfcon/common/kinds.h"
#include "hinfcon/common/types.h"

namespace hinfcon {

// The stabiliser's outputs at one state: R⁻¹ (K for Sections III and V), v, q(x) and vᵀRv.
template <class T>
struct Stabilizer {
  MatN<T> Rinv;
  VecN<T> v;
  T q = T(0.0), vRv = T(0.0);
};

// The squared norms the supply rates weigh: ‖f̃‖², ‖Φ̃1‖², ‖d‖².
struct SupplyNorms {
  double f_err2 = 0.0, phi1_err2 = 0.0, d2 = 0.0;
};

// The γ that weighs each disturbance channel of a section's inequality (none: the channel is not
// an input of that inequality). Sections III and V have no γ.
struct Weights {
  std::optional<double> f_err;  // f̃: γ1 of (96)
  std::optional<double> phi1;   // Φ̃1: γ2 of (96), γ1 of (107)
  std::optional<double> d;      // d (69): γ3 of (96), γ2 of (107)
};

// A section's law as a runtime object: what AdaptiveLaw and the analyses call.
class Design {
 public:
  virtual ~Design() = default;
  virtual ControllerKind kind() const = 0;
  std::string name() const { return name_of(kind()); }
  virtual bool uses_inverse() const = 0;
  virtual bool projects_phi1() const = 0;
  virtual bool storage_has_phi1() const = 0;
  virtual std::string inequality() const = 0;
  virtual Weights weights() const = 0;
  virtual void stabilizer(const Vec& sigma, const Vec& mu, const Regressor& Omega1,
                          Stabilizer<double>& out) const = 0;
  // dv along a change dΩ1 of the regressor at (σ, μ, Ω1): the force loop's Newton solve needs it,
  // since Ω1 depends on λ through ν̇ (33). From the stabiliser's template on ceres::Jet.
  virtual void stabilizer_derivative(const Vec& sigma, const Vec& mu, const Regressor& Omega1,
                                     const Regressor& dOmega1, Vec& dv) const = 0;
  virtual double supply_deficit(const Stabilizer<double>& st, const Vec& sigma, const Vec& mu,
                                const SupplyNorms& w) const = 0;
};

// The runtime wrapper of a section S (as ceres::AutoDiffCostFunction wraps a cost functor).
template <class S>
class SectionDesign final : public Design {
 public:
  explicit SectionDesign(S section) : s_(std::move(section)) {}
  const S& section() const { return s_; }
  ControllerKind kind() const override { return S::kKind; }
  bool uses_inverse() const override { return S::kInverse; }
  bool projects_phi1() const override { return S::kProjectsPhi1; }
  bool storage_has_phi1() const override { return S::kStorageHasPhi1; }
  std::string inequality() const override { return S::kInequality; }
  Weights weights() const override { return s_.weights(); }
  void stabilizer(const Vec& sigma, const Vec& mu, const Regressor& Omega1,
                  Stabilizer<double>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }
  void stabilizer_derivative(const Vec& sigma, const Vec& mu, const Regressor& Omega1,
                             const Regressor& dOmega1, Vec& dv) const override {
    dv.setZero(sigma.size());
    if (!S::kUsesOmega1) return;  // v = −Kσ
    using J = ceres::Jet<double, 1>;
    MatPN<J> O(Omega1.rows(), Omega1.cols());
    for (Eigen::Index i = 0; i < O.rows(); ++i)
      for (Eigen::Index j = 0; j < O.cols(); ++j) {
        O(i, j) = J(Omega1(i, j));
        O(i, j).v[0] = dOmega1(i, j);
      }
    Stabilizer<J> st;
    s_.stabilizer(VecN<J>(sigma.cast<J>()), VecN<J>(mu.cast<J>()), O, st);
    for (Eigen::Index i = 0; i < dv.size(); ++i) dv[i] = st.v[i].v[0];
  }
  double supply_deficit(const Stabilizer<double>& st, const Vec& sigma, const Vec& mu,
                        const SupplyNorms& w) const override {
    return s_.supply_deficit(st, sigma, mu, w);
  }

 private:
  S s_;
};

// Throws ConfigError unless M is square of size n, symmetric and positive definite.
void check_spd(const Eigen::MatrixXd& M, long n, const char* what);

}  // namespace hinfcon
