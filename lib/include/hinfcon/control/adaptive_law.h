#pragma once
// The paper's four laws in continuous time, one Design (a section, control/stabilizer.h) each,
// composed with the shared signals of control/signals.h:
//   τ_d = −f_d + α f̃ + Ω1ᵀΦ̂1 + v (35)/(72),  v, R⁻¹, q from the section;
//   u = τ_d (Section III, or an ideal plant) or u = N̂⁻¹(τ_d): the smooth dead-zone inverse (53)
//     or the smooth backlash inverse (59) on τ_d and a filtered τ̇_d (NOTES (59));
//   μ̇ = −κμ − κf̃ (29),  Φ̂̇1 = −Γ1Ω1σ (37) or Pr{−Γ1Ω1σ} (76),  Φ̂̇2 = Pr{Γ2Ω2σ} (77) with
//     Ω2 = blockdiag(ω2i) (67), ω2i of (57) or (62) at the applied input.
// The law knows the structure of the plant (the regressor of (8), the constraint, the kind of
// input nonlinearity it inverts), never its true parameters: those live in the plant, and the
// energy accounting that compares the two is sim/accounting.h. The sampled-data and force-sensor
// time modes wrap this law (modes/).
//
// States z: μ (n), Φ̂1 (p), Φ̂2 (n2 = 4n dead-zone, 3n backlash, 0 without inverse), and for the
// backlash inverse the τ_d filter (n).
#include <memory>
#include <optional>

#include "hinfcon/actuator/projection.h"
#include "hinfcon/control/law.h"
#include "hinfcon/control/signals.h"
#include "hinfcon/robot/robot_model.h"
#include "hinfcon/scenario/desired.h"

namespace hinfcon {

struct ControllerGains {
  double Lambda = 5.0, kappa = 20.0, alpha = 1.0;
};

struct AdaptationSettings {
  Eigen::MatrixXd Gamma1, Gamma2;  // diagonal, positive
  ParamVec phi1_hat0;
  Box phi1_box;
  // Set: Φ̂1 (a serial chain's ten parameters per link) is kept physically consistent by
  // project_consistent (actuator/projection.h) in place of the box, in all four laws (Section
  // III's (37) has no projection in the paper; this one keeps V̇1 ≤ its unprojected value (42)).
  std::optional<ConsistencyProjection> phi1_consistency;
  Eigen::VectorXd phi2_hat0;
  Box phi2_box;
  ProjectionOptions projection;
  double e0 = 0.2;             // tanh width of the smooth inverses (54)
  double tau_d_filter = 0.01;  // s, first-order filter giving τ̇_d for the backlash inverse
};

// Where each part of z sits (offsets into the law's states).
struct AdaptiveLayout {
  int mu = 0, phi1 = 0, phi2 = 0, filter = 0, size = 0;
  int n = 0, p = 0, n2 = 0;
};

// The λ-dependent part of a prepared instant (adaptive_law.cpp's workspace), read by the
// enclosures of the force loop (sim/loop_enclosure.cpp): with Δλ = λ_m − λ_d,
//   f̃ = JᵀΔλ (28),  Ω1 = Ω1⁰ + Σ_j Δλ_j Ω1ʲ (36),  τ_d = −f_d + α f̃ + Ω1ᵀΦ̂1 + v(σ, μ, Ω1) (35)/(72).
struct LoopTerms {
  const Vec* sigma = nullptr;
  const Vec* mu = nullptr;
  const Vec* f_d = nullptr;
  const VecC* lambda_d = nullptr;
  const Regressor* Omega1_0 = nullptr;
  const Regressor* Omega1_lam = nullptr;  // m of them
  int m = 0;
  bool lambda_enters = false;  // false: the force is measured by a sensor (no loop)
};

class AdaptiveLaw final : public Law {
 public:
  // `inverse`: the input nonlinearity the law compensates (kIdeal: none, u = τ_d). Sections V–VII
  // invert it; Section III never does. Throws ConfigError for gains, boxes or sizes that do not fit.
  AdaptiveLaw(std::unique_ptr<Design> design, std::shared_ptr<const RobotModel> robot,
              std::shared_ptr<const DesiredTrajectory> desired, Partition partition,
              ControllerGains gains, AdaptationSettings adaptation, ActuatorKind inverse);

  std::string name() const override { return design_->name(); }
  int num_states() const override { return layout_.size; }
  void initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const override;
  bool command_depends_on_force() const override { return true; }
  bool multiplier_guess(const Measurement& m, VecC& lambda) const override {
    lambda = desired_->lambda_d(m.input_time);
    return true;
  }
  std::unique_ptr<LawWorkspace> make_workspace() const override;
  void prepare(const Measurement& m, LawWorkspace& w) const override;
  // ∂u/∂λ_j = (∂u_i/∂τ_d,i)(α J_jᵀ + Ω1ʲᵀΦ̂1 + ∂v/∂Ω1[Ω1ʲ])_i with Ω1ʲ = ∂Ω1/∂λ_j; none for the
  // backlash inverse (its plant has memory, so the loop never asks).
  bool command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
               MatNC* du) const override;
  void rates(const Measurement& m, LawWorkspace& w, double* zdot) const override;
  std::vector<double> breakpoints(double T) const override { return desired_->breakpoints(T); }
  void declare_signals(Columns& c) const override;
  void signals(const Measurement& m, LawWorkspace& w, double* out) const override;
  const AdaptiveLaw* adaptive() const override { return this; }

  // For the time modes, the accounting and the analyses.
  const Design& design() const { return *design_; }
  const ControllerGains& gains() const { return g_; }
  const AdaptationSettings& adaptation() const { return a_; }
  const AdaptiveLayout& layout() const { return layout_; }
  const Partition& partition() const { return P_; }
  const RobotModel& robot() const { return *robot_; }
  const DesiredTrajectory& desired() const { return *desired_; }
  // The nonlinearity inverted (kIdeal: none).
  ActuatorKind inverse() const { return inverse_; }
  // Whether Φ̂1 is projected (the box of (76), or the consistency projection of any law).
  bool projects_phi1() const { return design_->projects_phi1() || a_.phi1_consistency.has_value(); }
  int num_phi2() const { return layout_.n2; }
  // The signals of the workspace's last command.
  static const ControllerSignals& signals_of(const LawWorkspace& w);
  static ControllerSignals& signals_of(LawWorkspace& w);
  // prepare() with the controller's measured joint-space force f_m (a force sensor, modes/
  // sensor.h) in place of Jᵀλ_m: f̃ = f_m − f_d no longer depends on λ.
  void prepare_with_force(const Measurement& m, const Vec& f_measured, LawWorkspace& w) const;
  // The λ-dependent terms of the workspace's prepared instant.
  static LoopTerms loop_terms(const LawWorkspace& w);
  // Everything at one instant on a fresh workspace (tests, analyses).
  ControllerSignals evaluate(const Measurement& m, const VecC& lambda_m) const;

 private:
  void prepare_common(const Measurement& m, LawWorkspace& w, const Vec* f_measured) const;
  // u from τ_d (53)/(59); with `chain` also ∂u_i/∂τ_d,i (dead-zone or none: the loop asks for no
  // derivative of the backlash inverse), from the same evaluation of (53).
  void input(const Measurement& m, ControllerSignals& s, Vec* chain = nullptr) const;
  void input_jacobian(const Measurement& m, const LawWorkspace& w, const Vec& chain,
                      MatNC& du) const;

  std::unique_ptr<Design> design_;
  std::shared_ptr<const RobotModel> robot_;  // the structure of (8): the regressor
  std::shared_ptr<const DesiredTrajectory> desired_;
  Partition P_;
  ControllerGains g_;
  AdaptationSettings a_;
  ActuatorKind inverse_;
  AdaptiveLayout layout_;
  Eigen::VectorXd gamma1_;  // the diagonal of Γ1, contiguous for the consistency projection
};

}  // namespace hinfcon
