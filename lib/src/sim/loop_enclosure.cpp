// Interval enclosures of the force loop G(λ) = λ − λ_plant(τ(λ)) of a paper law over λ ∈ [a, b]
// (one constraint), for the certified global stage of sim/force_loop.h. Compiled with
// -frounding-math -fno-builtin-sqrt (lib/CMakeLists.txt): Boost.Interval's outward rounding.
//
// The chain, with Δλ = λ + w_λ − λ_d (the measured multiplier's error) over an interval:
//   f̃ = JᵀΔλ (28),  Ω1 = Ω1⁰ + Δλ Ω1¹ (36),  v, R⁻¹ from the section's stabiliser template (92),
//   (105) — the same code the simulator runs, on intervals —,  τ_d = −f_d + α f̃ + Ω1ᵀΦ̂1 + v (72),
//   u = N̂⁻¹(τ_d) (53) (or u = τ_d),  τ = N(u) + w_τ with N the plant's dead-zone (47), monotone
//   (or the identity),  G = λ − λ_free + Bτ.
// Its generalised derivative G' = 1 + Σ_i B_i N_i'(u_i) u_i'(τ_d,i) τ_d,i'(λ), with
// τ_d' = α Jᵀ + Ω1¹ᵀΦ̂1 + dv[Ω1¹] (the stabiliser on Dual<Interval, 1>), u' from (53)'s derivative
// on intervals, and N' the hull of the dead-zone's branch slopes over the u-interval (Clarke's
// generalised derivative at a kink). The value enclosure is the natural extension intersected
// with the mean-value form G(c) + G'([a, b]) ([a, b] − c).
#include <algorithm>
#include <cfenv>

#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/common/dual.h"
#include "hinfcon/common/interval.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/section3_adaptive.h"
#include "hinfcon/control/section5_adaptive_inverse.h"
#include "hinfcon/control/section6_hinf1.h"
#include "hinfcon/control/section7_hinf2.h"
#include "instant_loop.h"

namespace hinfcon::sim_detail {

namespace {

// Speed: the HJI check's Interval (common/interval.h) saves and restores the rounding mode at every
// operation; here the whole enclosure runs under upward rounding set once (UpwardRounding) and the
// intervals use Boost's "opposite" trick (a lower bound is −((−x) rounded up)), about an order of
// magnitude faster, which the global stage at every fresh start needs (issue 15: at most 10 % of a
// run). exp is libm's value at nearest, widened by two ulps (common/interval.h), the mode put back
// up after it. Double constants that the section templates compute before lifting them to an
// interval are then rounded up instead of to nearest: a change of one ulp in a gain, far below G's
// own rounding level (sim/force_loop.h), which the enclosure of that G still certifies.
struct UpwardOppRounding : boost::numeric::interval_lib::rounded_arith_opp<double> {
  static double widen_down(double y) {
    const double lo = -std::numeric_limits<double>::infinity();
    return std::nextafter(std::nextafter(y, lo), lo);
  }
  static double widen_up(double y) {
    const double hi = std::numeric_limits<double>::infinity();
    return std::nextafter(std::nextafter(y, hi), hi);
  }
  double exp_down(double x) {
    std::fesetround(FE_TONEAREST);
    const double y = std::exp(x);
    std::fesetround(FE_UPWARD);
    return std::fmax(0.0, widen_down(y));
  }
  double exp_up(double x) {
    std::fesetround(FE_TONEAREST);
    const double y = std::exp(x);
    std::fesetround(FE_UPWARD);
    return widen_up(y);
  }
};
using I = boost::numeric::interval<
    double, boost::numeric::interval_lib::policies<
                boost::numeric::interval_lib::save_state_nothing<UpwardOppRounding>,
                boost::numeric::interval_lib::checking_base<double>>>;
using DI = Dual<I, 1>;

}  // namespace
}  // namespace hinfcon::sim_detail

namespace Eigen {
template <>
struct NumTraits<hinfcon::sim_detail::I> : NumTraits<hinfcon::Interval> {
  using Real = hinfcon::sim_detail::I;
  using NonInteger = hinfcon::sim_detail::I;
  using Nested = hinfcon::sim_detail::I;
  using Literal = hinfcon::sim_detail::I;
};
}  // namespace Eigen

namespace hinfcon::sim_detail {
namespace {

// Upward rounding for the scope of one enclosure (the opposite trick needs it), restored after.
class UpwardRounding {
 public:
  UpwardRounding() : old_(std::fegetround()) { std::fesetround(FE_UPWARD); }
  ~UpwardRounding() { std::fesetround(old_); }
  UpwardRounding(const UpwardRounding&) = delete;
  UpwardRounding& operator=(const UpwardRounding&) = delete;

 private:
  int old_;
};

// What the chain reads at the instant.
struct Chain {
  const AdaptiveLaw* law = nullptr;
  LoopTerms terms;
  const Measurement* m = nullptr;  // what the law reads (its z: Φ̂1, Φ̂2)
  const PlantInstant* plant = nullptr;
  const Actuator* actuator = nullptr;
  double w_force = 0.0;
  const Vec* w_tau = nullptr;
};

// N([lo, hi]) of the dead-zone of joint i (monotone) and the hull of its slopes there.
void actuator_range(const Chain& c, int i, const I& u, I& tau, I& slope) {
  if (c.actuator->kind() != ActuatorKind::kDeadzone) {
    tau = u;
    slope = I(1.0);
    return;
  }
  const DeadzoneParams& p = c.actuator->deadzone_joints()[static_cast<size_t>(i)];
  auto branch = [&](double x) {  // N at a point, enclosed (the branch's affine map, rounded out)
    const I X(x);
    if (x >= p.b_r) return I(p.m_r) * (X - I(p.b_r));
    if (x <= p.b_l) return I(p.m_l) * (X - I(p.b_l));
    return I(0.0);
  };
  tau = I(branch(u.lower()).lower(), branch(u.upper()).upper());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto touch = [&](double s) {
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  };
  if (u.lower() <= p.b_l) touch(p.m_l);
  if (u.upper() >= p.b_r) touch(p.m_r);
  if (u.upper() > p.b_l && u.lower() < p.b_r) touch(0.0);
  slope = I(lo, hi);
}

// u = N̂⁻¹(τ_d) of joint i and its derivative, on intervals.
void inverse_range(const Chain& c, int i, const I& tau_d, I& u, I& du) {
  if (c.law->inverse() != ActuatorKind::kDeadzone) {
    u = tau_d;
    du = I(1.0);
    return;
  }
  const Eigen::Vector4d phi(
      Eigen::Map<const Eigen::Vector4d>(c.m->z.data() + c.law->layout().phi2 + 4 * i));
  const double e0 = c.law->adaptation().e0;
  u = smooth_deadzone_inverse_and_derivative_of(phi, tau_d, e0, du);  // (53), d(53)/dτ_d
}

// The section-dependent part: τ_d over Δλ ∈ dl and its derivative τ_d'(λ) over it.
template <class S>
void desired_torque_range(const Chain& c, const S& section, const I& dl, VecN<I>& tau_d,
                          VecN<I>& dtau_d) {
  const int n = static_cast<int>(c.terms.sigma->size()), p = c.law->layout().p;
  const MatCN& J = c.m->c.J;
  const Regressor& O0 = *c.terms.Omega1_0;
  const Regressor& O1 = c.terms.Omega1_lam[0];
  MatPN<I> Om(p, n);
  MatPN<DI> Od(p, n);
  for (int r = 0; r < p; ++r)
    for (int k = 0; k < n; ++k) {
      Om(r, k) = I(O0(r, k)) + dl * I(O1(r, k));  // (36)
      Od(r, k) = DI(Om(r, k));
      Od(r, k).v[0] = I(O1(r, k));
    }
  VecN<I> sigma(n), mu(n);
  VecN<DI> sigma_d(n), mu_d(n);
  for (int k = 0; k < n; ++k) {
    sigma[k] = I((*c.terms.sigma)[k]);
    mu[k] = I((*c.terms.mu)[k]);
    sigma_d[k] = DI(sigma[k]);
    mu_d[k] = DI(mu[k]);
  }
  Stabilizer<I> st;
  section.stabilizer(sigma, mu, Om, st);  // (92), (105), or −Kσ
  Stabilizer<DI> sd;
  section.stabilizer(sigma_d, mu_d, Od, sd);
  const Eigen::Map<const Eigen::VectorXd> phi1 = c.m->z.segment(c.law->layout().phi1, p);
  const double alpha = c.law->gains().alpha;
  tau_d.resize(n);
  dtau_d.resize(n);
  for (int k = 0; k < n; ++k) {
    I om = I(0.0), o1 = I(0.0);
    for (int r = 0; r < p; ++r) {
      om += Om(r, k) * I(phi1[r]);
      o1 += I(O1(r, k)) * I(phi1[r]);
    }
    tau_d[k] = -I((*c.terms.f_d)[k]) + I(alpha) * (I(J(0, k)) * dl) + om + st.v[k];  // (72)
    dtau_d[k] = I(alpha) * I(J(0, k)) + o1 + sd.v[k].v[0];
  }
}

// G and G' over Λ of the chain with section S.
template <class S>
void loop_range(const Chain& c, const S& section, const I& lambda, I& g, I& dg) {
  const I dl = lambda + I(c.w_force) - I((*c.terms.lambda_d)[0]);
  VecN<I> tau_d, dtau_d;
  desired_torque_range(c, section, dl, tau_d, dtau_d);
  const MatCN& B = c.plant->B();
  I Btau = I(0.0), dB = I(0.0);
  for (int i = 0; i < tau_d.size(); ++i) {
    I u, du, tau, slope;
    inverse_range(c, i, tau_d[i], u, du);
    actuator_range(c, i, u, tau, slope);
    if (c.w_tau) tau += I((*c.w_tau)[i]);  // τ = N(u) + w_τ
    Btau += I(B(0, i)) * tau;
    dB += I(B(0, i)) * slope * du * dtau_d[i];
  }
  g = lambda - I(c.plant->lambda_free()[0]) + Btau;
  dg = I(1.0) + dB;
}

// Dispatches the section of the law's design to loop_range.
class RangeVisitor final : public SectionVisitor {
 public:
  RangeVisitor(const Chain& c, const I& lambda) : c_(c), lambda_(lambda) {}
  void visit(const AdaptiveSection& s) override { loop_range(c_, s, lambda_, g, dg); }
  void visit(const AdaptiveInverseSection& s) override { loop_range(c_, s, lambda_, g, dg); }
  void visit(const Hinf1Section& s) override { loop_range(c_, s, lambda_, g, dg); }
  void visit(const Hinf2Section& s) override { loop_range(c_, s, lambda_, g, dg); }
  I g, dg;

 private:
  const Chain& c_;
  I lambda_;
};

}  // namespace

bool enclose_loop(const ClosedLoop& cl, const ClosedLoop::Instant& in, bool sample, double a,
                  double b, Range& g, Range& dg) {
  const AdaptiveLaw* law = cl.law().adaptive();
  const Actuator& act = cl.plant().actuator;
  if (!law || cl.plant().num_constraints() != 1 || !(sample || cl.force_dependent())) return false;
  if (act.kind() == ActuatorKind::kBacklash || law->inverse() == ActuatorKind::kBacklash)
    return false;
  Chain c;
  c.law = law;
  c.terms = AdaptiveLaw::loop_terms(*in.law);
  if (!c.terms.lambda_enters) return false;
  c.m = in.velocity_error ? &in.m_law : &in.m;
  c.plant = &in.plant;
  c.actuator = &act;
  if (in.w.attached) {
    c.w_force = in.w.w_force[0];
    c.w_tau = &in.w.w_tau;
  }
  const UpwardRounding upward;
  const I box(a, b);
  RangeVisitor whole(c, box);
  law->design().accept(whole);
  const double mid = 0.5 * (a + b);
  RangeVisitor centre(c, I(mid));
  law->design().accept(centre);
  // mean-value form: G(c) + G'(Λ)(Λ − c), intersected with the natural extension
  const I mv = centre.g + whole.dg * (box - I(mid));
  const double lo = std::max(whole.g.lower(), mv.lower()), hi = std::min(whole.g.upper(), mv.upper());
  g = {lo, hi};
  dg = {whole.dg.lower(), whole.dg.upper()};
  return true;
}

}  // namespace hinfcon::sim_detail
