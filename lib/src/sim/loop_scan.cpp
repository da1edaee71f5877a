// The force loop of a paper law at one instant as a scalar function of λ, for the root count's scan
// (ForceLoop::count_roots, instant_loop.h: ScanChain). The same chain as loop_enclosure.cpp, on
// doubles, with the λ-independent part of the instant folded into a few numbers once per scan:
// with x = Δλ − x_c (Δλ = λ + w_λ − λ_d),
//   τ_d,i(λ) = c0_i + c1_i x + c2_i x²   exactly, because f̃ = JᵀΔλ (28) and Ω1 = Ω1⁰ + Δλ Ω1¹ (36)
//     enter (72) linearly and v (92)/(105) through R⁻¹ ∋ Ω1ᵀΩ1/γ² quadratically (Sections III and V:
//     v = −Kσ, no Δλ at all);
//   u_i = N̂⁻¹(τ_d,i) (53) (or u = τ_d),  τ_i = N_i(u_i) + w_τ,i (47),  G = λ − λ_free + Bτ,
//   G' = 1 + Σ_i B_i N_i'(u_i) u_i'(τ_d,i) (c1_i + 2 c2_i x),
// so a point costs two exponentials per joint instead of the law's command and its derivative.
// The coefficients come from v at three Δλ across the scan's window; v is checked against the
// quadratic at a fourth, and the chain declines (the scan then evaluates G through the law) when
// it does not match: a section whose v is not quadratic in Ω1 is not scanned this way.
#include <cmath>

#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/control/adaptive_law.h"
#include "instant_loop.h"

namespace hinfcon::sim_detail {

namespace {
// v from the stabiliser and v from its quadratic agree to this, relative to the size of v's terms:
// the quadratic is exact, so they differ by rounding (a few ε times the terms, amplified by the
// 1/h² of the second difference at most 4×); 1e-9 leaves six orders of magnitude.
constexpr double kQuadraticCheck = 1e-9;
}  // namespace

bool ScanChain::prepare(const ClosedLoop& cl, const ClosedLoop::Instant& in, bool sample,
                        double lo, double hi) {
  ok_ = false;
  const AdaptiveLaw* law = cl.law().adaptive();
  const Actuator& act = cl.plant().actuator;
  // the continuous-time paper law itself (a time mode's wrapper has its own command), one
  // constraint, an ideal or dead-zone plant and inverse: the cases loop_enclosure.cpp encloses
  if (sample || !law || static_cast<const Law*>(law) != &cl.law() ||
      cl.plant().num_constraints() != 1 || !cl.force_dependent())
    return false;
  if (act.kind() == ActuatorKind::kBacklash || law->inverse() == ActuatorKind::kBacklash)
    return false;
  const LoopTerms terms = AdaptiveLaw::loop_terms(*in.law);
  if (!terms.lambda_enters || terms.m != 1) return false;
  const Measurement& m = in.velocity_error ? in.m_law : in.m;
  n_ = static_cast<int>(terms.sigma->size());
  const int p = law->layout().p;
  const Regressor& O0 = *terms.Omega1_0;
  const Regressor& O1 = terms.Omega1_lam[0];
  const Eigen::Map<const Eigen::VectorXd> phi1 = m.z.segment(law->layout().phi1, p);
  const double alpha = law->gains().alpha;
  w_force_ = in.w.attached ? in.w.w_force[0] : 0.0;
  lambda_d_ = (*terms.lambda_d)[0];
  lambda_free_ = in.plant.lambda_free()[0];
  // the window in x: Δλ over [lo, hi], centred
  const double dl_lo = lo + w_force_ - lambda_d_, dl_hi = hi + w_force_ - lambda_d_;
  xc_ = 0.5 * (dl_lo + dl_hi);
  const double h = 0.5 * (dl_hi - dl_lo);
  if (!(h > 0.0) || !std::isfinite(xc_)) return false;
  const Design& design = law->design();
  auto v_at = [&](double dl, Vec& v) {
    const Regressor Om = O0 + dl * O1;  // (36)
    Stabilizer<double> st;
    design.stabilizer(*terms.sigma, *terms.mu, Om, st);  // (92), (105), or −Kσ
    v = st.v;
  };
  Vec v0, vp, vm, vq;
  v_at(xc_, v0);
  v_at(xc_ + h, vp);
  v_at(xc_ - h, vm);
  v_at(xc_ + 0.5 * h, vq);
  const Vec a0 = -*terms.f_d + O0.transpose() * phi1;
  for (int i = 0; i < n_; ++i) {
    const double a1 = alpha * m.c.J(0, i) + O1.col(i).dot(phi1);  // ∂(72)/∂Δλ without v
    const double v1 = (vp[i] - vm[i]) / (2.0 * h), v2 = (vp[i] + vm[i] - 2.0 * v0[i]) / (2.0 * h * h);
    const double quarter = v0[i] + 0.5 * h * v1 + 0.25 * h * h * v2;
    const double size = 1.0 + std::abs(v0[i]) + std::abs(vp[i]) + std::abs(vm[i]);
    if (!(std::abs(quarter - vq[i]) <= kQuadraticCheck * size)) return false;
    c0_[i] = a0[i] + a1 * xc_ + v0[i];
    c1_[i] = a1 + v1;
    c2_[i] = v2;
    B_[i] = in.plant.B()(0, i);
    w_tau_[i] = in.w.attached ? in.w.w_tau[i] : 0.0;
    if (law->inverse() == ActuatorKind::kDeadzone)
      phi2_[i] = Eigen::Map<const Eigen::Vector4d>(m.z.data() + law->layout().phi2 + 4 * i);
  }
  inverse_ = law->inverse() == ActuatorKind::kDeadzone;
  e0_ = law->adaptation().e0;
  deadzone_ = act.kind() == ActuatorKind::kDeadzone ? act.deadzone_joints().data() : nullptr;
  ok_ = true;
  return true;
}

void ScanChain::eval(double lambda, double& g, double& dg, double* ev) const {
  const double x = (lambda + w_force_ - lambda_d_) - xc_;
  double btau = 0.0, bslope = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double td = c0_[i] + x * (c1_[i] + x * c2_[i]), dtd = c1_[i] + 2.0 * c2_[i] * x;
    double u = td, du = 1.0;
    if (inverse_) {  // (53) and its derivative, chi_r/chi_l of (54) once
      const Eigen::Vector4d& ph = phi2_[i];
      const double cr = chi_r_of(td, e0_), cl = chi_l_of(td, e0_);
      const double ar = (td - ph[1]) / ph[0], al = (td - ph[3]) / ph[2];
      u = ar * cr + al * cl;
      du = cr / ph[0] + cl / ph[2] + (ar - al) * (2.0 / e0_) * cr * cl;
    }
    double tau = u, slope = 1.0;
    if (deadzone_) {  // (47)
      if (ev) {  // its kinks (Actuator::events)
        ev[2 * i] = u - deadzone_[i].b_r;
        ev[2 * i + 1] = u - deadzone_[i].b_l;
      }
      tau = deadzone(deadzone_[i], u);
      slope = deadzone_slope(deadzone_[i], u);
    }
    btau += B_[i] * (tau + w_tau_[i]);
    bslope += B_[i] * slope * du * dtd;
  }
  g = lambda - lambda_free_ + btau;
  dg = 1.0 + bslope;
}

}  // namespace hinfcon::sim_detail
