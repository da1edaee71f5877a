#pragma once
// The law the HJI check evaluates: a section's stabiliser template (Hinf1Section::stabilizer<T>,
// (89), (92), (88); Hinf2Section::stabilizer<T>, (103), (105), (102)) behind a runtime interface
// with one overload per scalar of the check, as ceres::AutoDiffCostFunction wraps a functor. The
// check runs the simulator's own code, on points (double), over boxes (Interval) and with
// derivatives (the Dual types of the mean-value form).
//
// The wrappers are instantiated in analysis/src/hji/law.cpp only, so that every Interval
// evaluation of a law is compiled with -frounding-math -fno-builtin-sqrt (interval.h). That is
// also why the deliberately wrong laws that test the checker are built here and not in the tests.
#include <memory>
#include <string>
#include <variant>

#include "hinfcon/common/dual.h"
#include "hinfcon/common/interval.h"
#include "hinfcon/control/section6_hinf1.h"
#include "hinfcon/control/section7_hinf2.h"

namespace hinfcon::hji {

// Derivative directions of the mean-value form: θ¹ (r), θ̇¹ (r), σ (n), μ (n), λ̃ (m), θ̇_r¹ (r),
// θ̈_r¹ (r), 4r + 2n + m = 6n − 3m of them. kDirs = 9 for two joints and one constraint (the
// planar arm); kWideDirs for any other arm up to kMaxDof joints (its unused directions stay 0).
constexpr int kDirs = 9;
constexpr int kWideDirs = 6 * kMaxDof - 3;
using DualD = Dual<double, kDirs>;
using DualI = Dual<Interval, kDirs>;
using DualDW = Dual<double, kWideDirs>;
using DualIW = Dual<Interval, kWideDirs>;

// The sections with an HJI: VI ((85), γ's of f̃, Φ̃1, d) and VII ((100), γ's of Φ̃1, d).
using HinfSection = std::variant<Hinf1Section, Hinf2Section>;

class HjiLaw {
 public:
  virtual ~HjiLaw() = default;
  virtual std::string name() const = 0;
  // R⁻¹, v, q(x) and ¼σᵀR⁻¹σ at (σ, μ, Ω1).
  virtual void stabilizer(const VecN<double>& sigma, const VecN<double>& mu,
                          const MatPN<double>& Omega1, Stabilizer<double>& out) const = 0;
  virtual void stabilizer(const VecN<Interval>& sigma, const VecN<Interval>& mu,
                          const MatPN<Interval>& Omega1, Stabilizer<Interval>& out) const = 0;
  virtual void stabilizer(const VecN<DualD>& sigma, const VecN<DualD>& mu,
                          const MatPN<DualD>& Omega1, Stabilizer<DualD>& out) const = 0;
  virtual void stabilizer(const VecN<DualI>& sigma, const VecN<DualI>& mu,
                          const MatPN<DualI>& Omega1, Stabilizer<DualI>& out) const = 0;
  virtual void stabilizer(const VecN<DualDW>& sigma, const VecN<DualDW>& mu,
                          const MatPN<DualDW>& Omega1, Stabilizer<DualDW>& out) const = 0;
  virtual void stabilizer(const VecN<DualIW>& sigma, const VecN<DualIW>& mu,
                          const MatPN<DualIW>& Omega1, Stabilizer<DualIW>& out) const = 0;
};

// The section's own law: "hinf1 (92)" or "hinf2 (105)".
std::shared_ptr<const HjiLaw> make_law(const HinfSection& section);

// Deliberately wrong laws, each of which the checker must catch (tests/hji):
//   kFlippedSign: v = +½R⁻¹σ instead of (92)/(105);
//   kWrongR: R⁻¹ without the Φ̃1 channel's Ω1ᵀΩ1/γ², v = −½R⁻¹σ consistent with the wrong R.
enum class LawMutation { kFlippedSign, kWrongR };
std::shared_ptr<const HjiLaw> make_mutated_law(const HinfSection& section, LawMutation mutation);

// The section's controller (hinf1, hinf2) and the paper's section number (6, 7).
ControllerKind kind_of(const HinfSection& section);
int section_number(const HinfSection& section);

}  // namespace hinfcon::hji
