#pragma once
// The energy accounting of a paper law along the true closed loop: where the law's estimates meet
// the plant's true parameters (paper/NOTES.md, "Derivations re-checked"). Integrated as part of
// the state:
//   closed loop  M σ̇ + C σ = (1+α) f̃ + Ω1ᵀ Φ̃1 + v + (τ − τ_d),  Φ̃ = Φ̂ − Φ,
//   V0 = ½ σᵀMσ + (1+α)/(2κ) ‖μ‖² (40), storage S = V0 (+ ½Φ̃1ᵀΓ1⁻¹Φ̃1) (+ ½Φ̃2ᵀΓ2⁻¹Φ̃2), as the
//   section says (V1 (41), V2 (73), V3 (80)),
//   predicted rate Ṡ = (1+α)(σ−μ)ᵀf̃ + σᵀΩ1ᵀΦ̃1 + σᵀv + σᵀ(τ−τ_d) − (1+α)‖μ‖²
//                     (+ Φ̃1ᵀΓ1⁻¹Φ̂̇1) (+ Φ̃2ᵀΓ2⁻¹Φ̂̇2),
//   energy balance E(t) = S(t) − S(0) − ∫Ṡ (an identity: integration-error level),
//   dissipation residual D(t) = S(t) − S(0) + ∫w, w the section's supply deficit, ≤ 0.
// The time modes add their explicit terms to Ṡ: σᵀ(τ_d(t_k) − τ_d(t)) (the hold error of
// modes/sampled.h) and σᵀe_s (the sensor error of modes/sensor.h).
//
// Exogenous channels (control/exogenous.h): the storage and the output are those of the true
// state (σ from the true θ̇), the predicted rate gains σᵀ(e_Ω − Jᵀw_λ) with e_Ω = (Ω1cᵀ − Ω1ᵀ)Φ1
// (regressor at the measured minus at the true velocities), the d channel of the inequality
// becomes d_eff = d + e_Ω − Jᵀw_λ + (v_c − v(x)) and the deficit gains −π_v; four more states hold
// ∫‖w_τ‖², ∫‖w_λ‖², ∫‖w_v‖² and ∫π_v.
//
// States: ∫Ṡ (from S(0)), ∫w (from −S(0)), ∫‖f̃‖², ∫‖Φ̃1‖², ∫‖d‖², ∫(q + vᵀRv), and the four of the
// exogenous channels when they are attached.
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/plant/plant.h"

namespace hinfcon {

// The exogenous inputs at one instant (empty vectors: not attached).
struct ExoValues {
  Vec w_tau, w_vel;
  VecC w_force;
  bool attached = false, velocity = false;  // attached; the velocity channel is on
};

// The instant the accounting reads: the true measurement, the law's signals at the solved loop
// (from the measured θ̇, λ), its states and rates, the torque applied and the actuator's state.
struct AccountingInstant {
  const Measurement* m = nullptr;
  const ControllerSignals* s = nullptr;
  const double* z_law = nullptr;
  const double* zdot_law = nullptr;  // rates only
  const Vec* tau = nullptr;
  const double* z_actuator = nullptr;
  const ExoValues* w = nullptr;
};

class Accounting {
 public:
  Accounting(const AdaptiveLaw& law, const Plant& plant, bool exogenous);
  int num_states() const { return exo_ ? 10 : 6; }
  void initial_states(const AccountingInstant& x, double* z) const;
  void rates(const AccountingInstant& x, double* zdot) const;
  void declare_signals(Columns& c) const;
  void signals(const AccountingInstant& x, const double* z, double* out) const;
  // The storage S at the instant (V1, V2 or V3 of the true state).
  double storage(const AccountingInstant& x) const;

 private:
  // d (69) of every joint (τ − τ_d for a law without inverse).
  Vec disturbance(const AccountingInstant& x) const;
  // σ of the true state (σ of the law's signals without a velocity error).
  Vec true_sigma(const AccountingInstant& x) const;
  double v0(const AccountingInstant& x, const Vec& sigma_x) const;
  // The true-state output q(x) + v(x)ᵀRv(x), d_eff and e_Ω of the exogenous accounting.
  void exogenous_terms(const AccountingInstant& x, const Vec& sigma_x, const Vec& dist,
                       double& z_x, Vec& d_eff, Vec& e_omega) const;

  const AdaptiveLaw& law_;
  const Plant& plant_;
  bool exo_;
  ParamVec phi1_true_;
  Eigen::VectorXd phi2_true_;
};

}  // namespace hinfcon
