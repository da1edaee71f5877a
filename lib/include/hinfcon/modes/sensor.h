#pragma once
// A force sensor with finite bandwidth between the contact and a continuous-time law of the paper
// (paper/NOTES.md: it breaks the algebraic loop).
//
// The law measures f_m, a first-order sensor ḟ_m = ω_s (Jᵀλ − f_m), f_m(0) = J(θ(0))ᵀλ_d(0), and
// uses f̃_m = f_m − f_d in place of f̃ everywhere (μ̇ (29), ν̇ (33), τ_d (35)); τ no longer depends
// on λ. The closed loop becomes
//   M σ̇ + C σ = (1+α) f̃_m + Ω1ᵀ Φ̃1 + v + (τ − τ_d) + e_s,  e_s = Jᵀλ − f_m,
// so Ṡ gets the explicit sensor-error term σᵀe_s (signal sensor_err) and the energy balance stays
// exact (sim/accounting.h); the designs' f̃ channel (hinf1's γ1) is the measured f̃_m, and σᵀe_s
// is not covered by the inequality (D > 0 possible, shrinking as ω_s grows). At high bandwidths
// the system is stiff: BDF is then much faster than Adams.
//
// States: the wrapped law's, then f_m (n).
#include <memory>

#include "hinfcon/control/adaptive_law.h"

namespace hinfcon {

class SensorLaw final : public Law {
 public:
  // Throws ConfigError naming numerics.sensor_bandwidth unless it is positive and finite.
  SensorLaw(std::unique_ptr<AdaptiveLaw> law, double bandwidth);

  std::string name() const override { return law_->name(); }
  int num_states() const override { return f_m_ + n_; }
  void initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const override;
  bool command_depends_on_force() const override { return false; }
  bool multiplier_guess(const Measurement& m, VecC& l) const override {
    return law_->multiplier_guess(m, l);
  }
  std::unique_ptr<LawWorkspace> make_workspace() const override { return law_->make_workspace(); }
  void prepare(const Measurement& m, LawWorkspace& w) const override;
  // The law's command at the sensor's force; λ_m (the true multiplier) enters the sensor error.
  bool command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
               MatNC* du) const override;
  void rates(const Measurement& m, LawWorkspace& w, double* zdot) const override;
  std::vector<double> breakpoints(double T) const override { return law_->breakpoints(T); }
  void declare_signals(Columns& c) const override;
  void signals(const Measurement& m, LawWorkspace& w, double* out) const override;
  const AdaptiveLaw* adaptive() const override { return law_.get(); }

  const AdaptiveLaw& law() const { return *law_; }
  double bandwidth() const { return bandwidth_; }

 private:
  std::unique_ptr<AdaptiveLaw> law_;
  double bandwidth_;
  int n_ = 0, f_m_ = 0;  // joints; offset of f_m in z
  int inner_columns_ = 0;  // the wrapped law's columns
};

}  // namespace hinfcon
