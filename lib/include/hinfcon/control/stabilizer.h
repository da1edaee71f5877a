#pragma once
// What differs between the paper's Sections III, V, VI and VII: the stabilising term v, the
// weight R⁻¹ it is built from, the output q(x) + vᵀRv, which storage the section uses, whether
// the input nonlinearity is inverted and Φ̂1 projected, and the supply of its dissipation
// inequality. Each section is one struct in its own header (section3_adaptive.h,
// section5_adaptive_inverse.h, section6_hinf1.h, section7_hinf2.h) whose maths is written once as
// templates on the scalar: the simulator runs it on double, the force loop's Newton solve
// differentiates it along the regressor (SectionDesign below), and the HJI check and the force
// loop's global stage enclose it over boxes with intervals and dual numbers (analysis/hji,
// sim/loop_enclosure.cpp).
//
// A section S provides
//   static constexpr ControllerKind kKind;
//   static constexpr bool kInverse;          u = N̂⁻¹(τ_d) (53)/(59), else u = τ_d
//   static constexpr bool kProjectsPhi1;     Φ̂̇1 = Pr{−Γ1Ω1σ} (76), else −Γ1Ω1σ (37)
//   static constexpr bool kStorageHasPhi1;   the storage holds ½Φ̃1ᵀΓ1⁻¹Φ̃1 (V1, V2), else V3 (80)
//   static constexpr bool kUsesOmega1;       v depends on Ω1 (VI, VII) or not (III, V: v = −Kσ);
//                                            where it does, v is quadratic in Ω1 (R⁻¹ ∋ Ω1ᵀΩ1/γ²)
//   static constexpr const char* kInequality;  "(42)", "(79)", "(96)", "(107)"
//   template <class T> void stabilizer(const VecN<T>& σ, const VecN<T>& μ, const MatPN<T>& Ω1,
//                                      Stabilizer<T>& out) const;
//   void stabilizer_derivative(σ, μ, Ω1, dΩ1, dv) const;   dv along dΩ1 (0 when !kUsesOmega1), the
//                                            derivative of the template, checked against it on
//                                            dual numbers (tests/control)
//   double supply_deficit(const Stabilizer<double>& st, const Vec& σ, const Vec& μ,
//                         const SupplyNorms& w) const;      w of S(t) − S(0) + ∫w ≤ 0
//   Weights weights() const;                              the γ of each disturbance channel
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "hinfcon/common/kinds.h"
#include "hinfcon/common/types.h"

namespace hinfcon {

// A gain matrix in the scalar T of a stabiliser: itself for double (no copy on the simulator's
// path), else lifted element by element.
template <class T>
decltype(auto) as_scalar(const Mat& M) {
  if constexpr (std::is_same_v<T, double>)
    return (M);
  else
    return MatN<T>(M.template cast<T>());
}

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

struct AdaptiveSection;
struct AdaptiveInverseSection;
struct Hinf1Section;
struct Hinf2Section;

// Reaches a design's section struct, so that an analysis instantiates the section's templates on
// its own scalar types in its own translation units (the interval code of the force loop's global
// stage needs -frounding-math; a virtual function per scalar type would put it here).
class SectionVisitor {
 public:
  virtual ~SectionVisitor() = default;
  virtual void visit(const AdaptiveSection& s) = 0;
  virtual void visit(const AdaptiveInverseSection& s) = 0;
  virtual void visit(const Hinf1Section& s) = 0;
  virtual void visit(const Hinf2Section& s) = 0;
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
  // since Ω1 depends on λ through ν̇ (33). From the stabiliser itself (SectionDesign).
  virtual void stabilizer_derivative(const Vec& sigma, const Vec& mu, const Regressor& Omega1,
                                     const Regressor& dOmega1, Vec& dv) const = 0;
  virtual double supply_deficit(const Stabilizer<double>& st, const Vec& sigma, const Vec& mu,
                                const SupplyNorms& w) const = 0;
  virtual void accept(SectionVisitor& v) const = 0;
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
    s_.stabilizer_derivative(sigma, mu, Omega1, dOmega1, dv);
  }
  double supply_deficit(const Stabilizer<double>& st, const Vec& sigma, const Vec& mu,
                        const SupplyNorms& w) const override {
    return s_.supply_deficit(st, sigma, mu, w);
  }
  void accept(SectionVisitor& v) const override { v.visit(s_); }

 private:
  S s_;
};

// Throws ConfigError unless M is square of size n, symmetric and positive definite.
void check_spd(const Eigen::MatrixXd& M, long n, const char* what);

}  // namespace hinfcon
