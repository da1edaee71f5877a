// The HJI's law wrappers (hji_law.h): the only place where a section's stabiliser template is
// instantiated on Interval and Dual<Interval, kDirs>. Compiled with -frounding-math
// -fno-builtin-sqrt (analysis/CMakeLists.txt).
#include "hinfcon/analysis/hji/hji_law.h"

#include <utility>

namespace hinfcon::hji {

namespace {

// S is a section (section6_hinf1.h, section7_hinf2.h) or anything with its stabilizer template.
template <class S>
class SectionLaw final : public HjiLaw {
 public:
  SectionLaw(S section, std::string name) : s_(std::move(section)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void stabilizer(const VecN<double>& sigma, const VecN<double>& mu, const MatPN<double>& Omega1,
                  Stabilizer<double>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }
  void stabilizer(const VecN<Interval>& sigma, const VecN<Interval>& mu,
                  const MatPN<Interval>& Omega1, Stabilizer<Interval>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }
  void stabilizer(const VecN<DualD>& sigma, const VecN<DualD>& mu, const MatPN<DualD>& Omega1,
                  Stabilizer<DualD>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }
  void stabilizer(const VecN<DualI>& sigma, const VecN<DualI>& mu, const MatPN<DualI>& Omega1,
                  Stabilizer<DualI>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }
  void stabilizer(const VecN<DualDW>& sigma, const VecN<DualDW>& mu, const MatPN<DualDW>& Omega1,
                  Stabilizer<DualDW>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }
  void stabilizer(const VecN<DualIW>& sigma, const VecN<DualIW>& mu, const MatPN<DualIW>& Omega1,
                  Stabilizer<DualIW>& out) const override {
    s_.stabilizer(sigma, mu, Omega1, out);
  }

 private:
  S s_;
  std::string name_;
};

// A section-like law: the section S's stabiliser, then an alteration A of its outputs.
template <class S, class A>
struct Mutated {
  S base;
  template <class T>
  void stabilizer(const VecN<T>& sigma, const VecN<T>& mu, const MatPN<T>& Omega1,
                  Stabilizer<T>& out) const {
    base.stabilizer(sigma, mu, Omega1, out);
    A::alter(base, sigma, Omega1, out);
  }
};

// v = +½R⁻¹σ instead of (92)/(105).
struct FlippedSign {
  template <class S, class T>
  static void alter(const S&, const VecN<T>&, const MatPN<T>&, Stabilizer<T>& out) {
    out.v = -out.v;
  }
};

// (89)/(103) without the Φ̃1 channel's Ω1ᵀΩ1/γ², and v = −½R⁻¹σ consistent with the wrong R.
struct WrongR {
  template <class S, class T>
  static void alter(const S& section, const VecN<T>& sigma, const MatPN<T>& Omega1,
                    Stabilizer<T>& out) {
    const double g = *section.weights().phi1;  // γ2 of (89), γ1 of (103)
    out.Rinv -= Omega1.transpose().lazyProduct(Omega1) / T(g * g);
    out.v.noalias() = T(-0.5) * out.Rinv.lazyProduct(sigma);
    out.vRv = T(-0.5) * sigma.dot(out.v);
  }
};

const char* law_name(const Hinf1Section&) { return "hinf1 (92)"; }
const char* law_name(const Hinf2Section&) { return "hinf2 (105)"; }

}  // namespace

std::shared_ptr<const HjiLaw> make_law(const HinfSection& section) {
  return std::visit(
      [](const auto& s) -> std::shared_ptr<const HjiLaw> {
        using S = std::decay_t<decltype(s)>;
        return std::make_shared<SectionLaw<S>>(s, law_name(s));
      },
      section);
}

std::shared_ptr<const HjiLaw> make_mutated_law(const HinfSection& section, LawMutation mutation) {
  return std::visit(
      [mutation](const auto& s) -> std::shared_ptr<const HjiLaw> {
        using S = std::decay_t<decltype(s)>;
        switch (mutation) {
          case LawMutation::kFlippedSign:
            return std::make_shared<SectionLaw<Mutated<S, FlippedSign>>>(
                Mutated<S, FlippedSign>{s}, "flipped v");
          case LawMutation::kWrongR:
            return std::make_shared<SectionLaw<Mutated<S, WrongR>>>(Mutated<S, WrongR>{s},
                                                                    "R without Omega1");
        }
        return nullptr;
      },
      section);
}

ControllerKind kind_of(const HinfSection& section) {
  return std::visit([](const auto& s) { return std::decay_t<decltype(s)>::kKind; }, section);
}

int section_number(const HinfSection& section) {
  return std::holds_alternative<Hinf1Section>(section) ? 6 : 7;
}

}  // namespace hinfcon::hji
