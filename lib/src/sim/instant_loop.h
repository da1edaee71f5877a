#pragma once
// What the simulator's translation units share (not part of the public API).
#include <string>
#include <vector>

#include "hinfcon/sim/closed_loop.h"
#include "hinfcon/sim/force_loop.h"

namespace hinfcon::sim_detail {

// The flag of a NumericalError for a diverged closed loop (SimOptions::divergence_limit),
// recoverable at a trial stage like a fold.
inline constexpr const char* kDivergenceFlag = "divergence";

// Enclosures of G and of its generalised derivative over λ ∈ [a, b] at the instant (one
// constraint, a paper law in continuous time or at a solved sample, an ideal or dead-zone plant;
// false otherwise). loop_enclosure.cpp, compiled with -frounding-math.
bool enclose_loop(const ClosedLoop& cl, const ClosedLoop::Instant& in, bool sample, double a,
                  double b, Range& g, Range& dg);

// G and dG/dλ of a paper law's single-constraint loop at one instant as a function of λ alone, for
// the root count's scan (loop_scan.cpp): the λ-independent part folded into the coefficients of
// τ_d's quadratic in Δλ once, a point then costs two exponentials per joint. prepare() is false
// where the chain does not apply (the scan then evaluates G through the law).
class ScanChain {
 public:
  bool prepare(const ClosedLoop& cl, const ClosedLoop::Instant& in, bool sample, double lo,
               double hi);
  bool ready() const { return ok_; }
  // ev (null: not wanted): the dead-zone's event functions u_i − b_r,i, u_i − b_l,i at λ, the
  // order of Actuator::events (num_events() of them).
  void eval(double lambda, double& g, double& dg, double* ev = nullptr) const;
  int num_events() const { return deadzone_ ? 2 * n_ : 0; }

 private:
  bool ok_ = false, inverse_ = false;
  int n_ = 0;
  double xc_ = 0.0, w_force_ = 0.0, lambda_d_ = 0.0, lambda_free_ = 0.0, e0_ = 0.0;
  double c0_[kMaxDof] = {}, c1_[kMaxDof] = {}, c2_[kMaxDof] = {}, B_[kMaxDof] = {},
         w_tau_[kMaxDof] = {};
  Eigen::Vector4d phi2_[kMaxDof];
  const DeadzoneParams* deadzone_ = nullptr;
};

// G(λ) = λ − λ_plant(τ(λ)) at one instant of the closed loop, D = I + B ∂τ/∂λ with the law's
// own ∂τ/∂λ where it has one, else forward differences of τ.
class InstantLoop final : public LoopFunction {
 public:
  InstantLoop(const ClosedLoop& cl, ClosedLoop::Instant& in, bool sample)
      : cl_(cl), in_(in), sample_(sample), m_(cl.plant().num_constraints()) {}
  int size() const override { return m_; }
  void residual(const VecC& l, VecC& g) override {
    cl_.torque(in_, l, tau_, nullptr, sample_);
    residual_of(l, g);
  }
  void residual_and_slope(const VecC& l, VecC& g, MatC& D) override {
    D.resize(m_, m_);
    if (cl_.torque(in_, l, tau_, &dtau_, sample_)) {
      D = MatC::Identity(m_, m_) + in_.plant.B() * dtau_;
    } else {
      cl_.torque(in_, l, tau_, nullptr, sample_);
      for (int j = 0; j < m_; ++j) {
        VecC lp = l;
        const double dl = 1e-7 * (1.0 + std::abs(l[j]));
        lp[j] += dl;
        cl_.torque(in_, lp, tau_h_, nullptr, sample_);
        D.col(j) = VecC::Unit(m_, j) + in_.plant.B() * ((tau_h_ - tau_) / dl);
      }
    }
    residual_of(l, g);
  }
  double term_scale() const override {
    return (l_.cwiseAbs() + lp_.cwiseAbs() + in_.plant.B().cwiseAbs() * tau_.cwiseAbs()).maxCoeff();
  }
  bool enclose(double a, double b, Range& g, Range& dg) override {
    return enclose_loop(cl_, in_, sample_, a, b, g, dg);
  }
  bool prepare_scan(double lo, double hi) override {
    return scan_.prepare(cl_, in_, sample_, lo, hi);
  }
  void scan_point(double l, double& g, double& dg, std::vector<double>& ev) override {
    ev.resize(static_cast<size_t>(scan_.num_events()));
    scan_.eval(l, g, dg, ev.data());
  }
  int kinks(const VecC& l, std::vector<double>& g) override {
    const Actuator& act = cl_.plant().actuator;
    const int k = act.num_events();
    g.resize(static_cast<size_t>(k));
    if (k == 0) return 0;
    cl_.torque(in_, l, tau_, nullptr, sample_);
    act.events(in_.u, g.data());
    return k;
  }
  std::string kink_name(int k) const override {
    return "joint " + std::to_string(k / 2 + 1) + ", dead-zone breakpoint " +
           (k % 2 == 0 ? "b_r" : "b_l");
  }
  void fresh_start(VecC& l) override {
    if (!cl_.law().multiplier_guess(in_.m, l)) l = in_.plant.lambda(Vec::Zero(in_.m.q.size()));
  }
  std::string state_text() const override {
    return "theta = " + format_vector(in_.m.q) + ", theta_dot = " + format_vector(in_.m.qd);
  }

 private:
  // g = λ − λ_plant(τ) at the τ of the last torque evaluation (kept for term_scale).
  void residual_of(const VecC& l, VecC& g) {
    l_ = l;
    lp_ = in_.plant.lambda(tau_);
    g = l - lp_;
  }
  const ClosedLoop& cl_;
  ClosedLoop::Instant& in_;
  bool sample_;
  int m_;
  Vec tau_, tau_h_;
  MatNC dtau_;
  VecC l_, lp_;
  ScanChain scan_;
};

}  // namespace hinfcon::sim_detail
