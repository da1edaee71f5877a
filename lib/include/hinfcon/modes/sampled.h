#pragma once
// Sampled-data control with a zero-order hold, wrapped around a continuous-time law of the paper
// (paper/NOTES.md: the algebraic loop and how it is broken).
//
// At t_k = k·Ts the wrapped law evaluates u_k = N̂⁻¹(τ_d(t_k)) (u_k = τ_d(t_k) for Section III)
// from the measurement at t_k and holds u_k together with the τ_d(t_k) and τ̇_d(t_k) it was
// computed for (states with zero derivative, set at the sample instant, an integrator restart).
// Which force does a sample see? (SampleForce)
//   kSolved (default): the force of the new input, i.e. the controller-contact loop is solved at
//     t_k (u_k is the continuous law's u at t_k, then held). This is the sample-and-hold of the
//     continuous law; it converges to it as Ts → 0 — and it inherits the continuous loop's folds.
//   kHeld: the force under the input held over [t_{k−1}, t_k) (closed form: the held torque no
//     longer depends on λ). This is the causal sampled loop; with rigid contact it is a discrete
//     iteration λ_{k+1} = λ_plant(τ(λ_k)) whose multiplier is 1 − det dF/dλ = −(loop slope − 1):
//     on the reference scenario the slope is 4 to 14 along the run, so this loop diverges for
//     every Ts (a finding: the force feedthrough α f̃ + κM̂ f̃ needs sensor dynamics or compliance
//     to be sampled).
// At t = 0 the first sample solves the loop too (kSolved) or measures λ_d(0) (kHeld). The
// continuous states (μ, Φ̂1, Φ̂2, the τ_d filter, the actuator's play, the accounting) keep
// integrating with the current measurement: μ̇, ν̇, Ω1, v and τ_d(t) are evaluated at the current
// instant, Φ̂̇2 uses the regressor of the held input Ω2(u_k, τ_d(t_k)).
// Accounting (sim/accounting.h): with τ_d(t) the continuous law at the current instant,
//   τ − τ_d(t) = [τ − τ_d(t_k)] + [τ_d(t_k) − τ_d(t)],
// the second bracket (the hold error, signal hold_err) is a separate term of Ṡ, so the energy
// balance stays an exact identity. D(t) uses the paper's d (69) of the held input only,
// d = τ − τ_d(t_k) − Ω2ᵀ(Φ2 − Φ̂2), so the hold error is not covered by the inequality: it shows
// up as D > 0, shrinking with Ts.
//
// States: the wrapped law's, then the held u, τ_d, τ̇_d (3n).
#include <memory>

#include "hinfcon/control/adaptive_law.h"

namespace hinfcon {

class SampledLaw final : public Law {
 public:
  // Throws ConfigError naming numerics.Ts unless Ts is positive and finite.
  SampledLaw(std::unique_ptr<AdaptiveLaw> law, double Ts, SampleForce force);

  std::string name() const override { return law_->name(); }
  int num_states() const override { return held_ + 3 * n_; }
  void initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const override;
  bool command_depends_on_force() const override { return false; }
  bool multiplier_guess(const Measurement& m, VecC& l) const override {
    return law_->multiplier_guess(m, l);
  }
  std::unique_ptr<LawWorkspace> make_workspace() const override { return law_->make_workspace(); }
  void prepare(const Measurement& m, LawWorkspace& w) const override { law_->prepare(m, w); }
  // The held u_k; the signals are those of the continuous law at this instant with the applied
  // input (u_k, τ_d(t_k), τ̇_d(t_k)) and the hold error.
  bool command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
               MatNC* du) const override;
  void rates(const Measurement& m, LawWorkspace& w, double* zdot) const override;
  // The wrapped law's breakpoints (its λ_d steps). The sample instants k·Ts, where integration
  // restarts too, are not listed (T = 1000 s at Ts = 1e-4 s would be 1e7 of them, set up before
  // the first step): the simulator finds them one at a time with next_sample().
  std::vector<double> breakpoints(double T) const override;
  // The first k·Ts (k ≥ 1) beyond t + 1e-9·max(1, |t|), so that one within that tolerance of t
  // counts as t's own.
  double next_sample(double t) const;
  bool has_samples() const override { return true; }
  bool sample_solves_loop() const override { return force_ == SampleForce::kSolved; }
  // The continuous law's command at this instant: what a sample would hold.
  bool sample_command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
                      MatNC* du) const override {
    return law_->command(m, w, lambda_m, u, du);
  }
  // At t = k·Ts: hold u, τ_d, τ̇_d of the continuous law at (m, λ_m); a breakpoint that is not a
  // sample instant (a λ_d step off the grid) leaves z unchanged.
  void sample(const Measurement& m, LawWorkspace& w, const VecC& lambda_m,
              double* z) const override;
  bool holds_command() const override { return true; }
  void declare_signals(Columns& c) const override;
  void signals(const Measurement& m, LawWorkspace& w, double* out) const override;
  const AdaptiveLaw* adaptive() const override { return law_.get(); }

  const AdaptiveLaw& law() const { return *law_; }
  double period() const { return Ts_; }
  SampleForce sample_force() const { return force_; }

 private:
  bool on_sample_grid(double t) const;

  std::unique_ptr<AdaptiveLaw> law_;
  double Ts_;
  SampleForce force_;
  int n_ = 0, held_ = 0;  // joints; offset of the held values in z
  int inner_columns_ = 0;  // the wrapped law's columns
};

}  // namespace hinfcon
