#pragma once
// The paper's four controllers in closed loop with the plant's actuator, as one ClosedLoopLaw.
//
// Shared signals, Section III-B (with the NOTES corrections):
//   θ̃ = θ − θ_d (23)–(24),  θ̇_r¹ = θ̇_d¹ − Λ θ̃¹ (25),  θ̇_r = L θ̇_r¹ (26),
//   s = θ̇¹ − θ̇_r¹ (27),  f̃ = f − f_d with f = Jᵀλ, f_d = Jᵀλ_d (28),
//   μ̇ = −κ μ − κ f̃ (29),  σ = L s + μ (30),  ν = θ̇_r − μ (31),
//   ν̇ = L θ̈_r¹ + L̇ θ̇_r¹ + κ(μ + f̃) (33), θ̈_r¹ = θ̈_d¹ − Λ(θ̇¹ − θ̇_d¹),
//   Ω1 = Ω1(θ, θ̇, ν̇, ν) (36),
//   τ_d = −f_d + α f̃ + Ω1ᵀ Φ̂1 + v (35)/(72), u = τ_d (III, or an ideal actuator) or
//   u = N̂⁻¹(τ_d) (53)/(59), Φ̂̇1 = −Γ1 Ω1 σ (37) or Pr{−Γ1 Ω1 σ} (76), Φ̂̇2 = Pr{Γ2 Ω2 σ} (77).
// What differs between Sections III, V, VI and VII (v, R, q, storage, dissipation inequality) is a
// ControllerDesign (one file each under src/control/).
//
// Accounting, integrated as part of the state (paper/NOTES.md):
//   closed loop  M σ̇ + C σ = (1+α) f̃ + Ω1ᵀ Φ̃1 + v + (τ − τ_d),
//   V0 = ½ σᵀMσ + (1+α)/(2κ) ‖μ‖² (40), storage S = V0 (+ ½Φ̃1ᵀΓ1⁻¹Φ̃1) (+ ½Φ̃2ᵀΓ2⁻¹Φ̃2),
//   predicted rate Ṡ = (1+α)(σ−μ)ᵀf̃ + σᵀΩ1ᵀΦ̃1 + σᵀv + σᵀ(τ−τ_d) − (1+α)‖μ‖²
//                     (+ Φ̃1ᵀΓ1⁻¹Φ̂̇1) (+ Φ̃2ᵀΓ2⁻¹Φ̂̇2),
//   energy balance E(t) = S(t) − S(0) − ∫Ṡ (an equality: integration-error level),
//   dissipation residual D(t) = S(t) − S(0) + ∫ w, with w the design's supply deficit, ≤ 0.
// Exogenous channels (exogenous.h, set_exogenous): w_τ is added to τ, w_λ to the measured λ and w_v
// to the measured θ̇. The storage and the output are then those of the true state (σ from the true
// θ̇), the predicted rate gains σᵀ(e_Ω − Jᵀw_λ) with e_Ω = (Ω1cᵀ − Ω1ᵀ)Φ1 (regressor at the measured
// minus at the true velocities), the d channel of the inequality becomes
// d_eff = d + e_Ω − Jᵀw_λ + (v_c − v(x)) and the deficit gains −π_v (exogenous.h); four more
// accounting states hold ∫‖w_τ‖², ∫‖w_λ‖², ∫‖w_v‖² and ∫π_v. Without set_exogenous the state
// layout and every operation are those of the undisturbed controller.
//
// Time modes (TimeMode below; paper/NOTES.md: the algebraic loop and how it is broken).
//   continuous  the controller and the contact force are solved together at every evaluation
//               (the simulator's loop solve; the loop may fold, see simulator.h).
//   sampled     sampled-data controller, period Ts, zero-order hold on u. At t_k = k·Ts the law
//               evaluates u_k = N̂⁻¹(τ_d(t_k)) (u_k = τ_d(t_k) for Section III) from the measurement
//               at t_k and holds u_k together with the τ_d(t_k) and τ̇_d(t_k) it was computed for
//               (states with zero derivative, set at the sample instant, which is an integrator
//               restart). Which force does the sample see? (TimeMode::sample_force)
//                 kSolved (default): the force of the new input, i.e. the controller-contact loop
//                   is solved at t_k (u_k is the continuous law's u at t_k, then held). This is the
//                   sample-and-hold of the continuous law; it converges to it as Ts → 0.
//                 kHeld: the force under the input held over [t_{k−1}, t_k) (closed form: the held
//                   torque no longer depends on λ). This is the causal sampled loop, and with rigid
//                   contact it is a discrete iteration λ_{k+1} = λ_plant(τ(λ_k)) whose multiplier
//                   is 1 − det dF/dλ = −(loop slope − 1): on the reference scenario the slope is 4
//                   to 14 along the run, so this loop diverges for every Ts (a finding: the force
//                   feedthrough α f̃ + κM̂ f̃ needs sensor dynamics or compliance to be sampled).
//               At t = 0 the first sample solves the loop too (kSolved; the simulator samples at
//               t0) or measures λ_d(0) (kHeld), as the backlash start does (no torque has acted
//               yet). The continuous states (μ, Φ̂1, Φ̂2, the τ_d filter, the actuator's
//               play, the accounting) keep integrating with the current measurement: μ̇, ν̇, Ω1, v
//               and τ_d(t) are evaluated at the current instant, Φ̂̇2 uses the regressor of the held
//               input Ω2(u_k, τ_d(t_k)).
//               Accounting: with τ_d(t) the continuous law at the current instant,
//                 τ − τ_d(t) = [τ − τ_d(t_k)] + [τ_d(t_k) − τ_d(t)],
//               the second bracket (the hold error, signal hold_err) is a separate term of Ṡ, so
//               the energy balance stays an exact identity. D(t) uses the paper's d (69) of the
//               held input only, d = τ − τ_d(t_k) − Ω2ᵀ(Φ2 − Φ̂2), so the hold error is not covered
//               by the inequality: it shows up as D > 0, shrinking with Ts.
//   sensor      the controller measures f_m, a first-order force sensor
//               ḟ_m = ω_s (Jᵀλ − f_m), f_m(0) = J(θ(0))ᵀλ_d(0), and uses f̃_m = f_m − f_d in place
//               of f̃ everywhere (μ̇ (29), ν̇ (33), τ_d (35)); τ no longer depends on λ (the loop is
//               broken). The closed loop becomes
//                 M σ̇ + C σ = (1+α) f̃_m + Ω1ᵀ Φ̃1 + v + (τ − τ_d) + e_s,  e_s = Jᵀλ − f_m,
//               so Ṡ gets the explicit sensor-error term σᵀe_s (signal sensor_err) and the energy
//               balance stays exact; the designs' f̃ channel (hinf1's γ1) is the measured f̃_m, and
//               σᵀe_s is not covered by the inequality (D > 0 possible, shrinking as ω_s grows).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/actuator/backlash.h"
#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/actuator/projection.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/control/exogenous.h"
#include "hinfcon/robot/robot_model.h"
#include "hinfcon/scenario/desired.h"
#include "hinfcon/sim/closed_loop.h"

namespace hinfcon {

// Per-instant signals of the controller (sizes: n joints, r = n − m, p, n2 = |Φ2|).
struct ControllerSignals {
  DesiredState d;
  VecC lambda_d;
  Vec theta_err, s, sigma, mu, nu, nu_dot, f_d, f_err;  // with the measured θ̇ and λ
  Vec sigma_x;                 // σ of the true state (= sigma without a velocity error)
  Vec w_tau, w_vel;            // exogenous inputs at this instant (empty when not attached)
  VecC w_force;
  Regressor Omega1;
  Vec v, tau_d, u, tau, dist;  // dist = d of (69) (τ − τ_d for an uncompensated actuator)
  // τ̇_d estimate of the backlash inverse (filtered, NOTES (59)); 0 otherwise.
  Vec tau_d_dot;
  // The τ_d and τ̇_d that the applied input u was computed for: τ_d, τ̇_d in continuous and
  // sensor modes, the held τ_d(t_k), τ̇_d(t_k) in sampled mode.
  Vec tau_d_u, tau_d_dot_u;
  Vec hold;        // sampled: hold error τ_d(t_k) − τ_d(t); 0 otherwise
  Vec sensor_err;  // sensor: e_s = Jᵀλ − f_m; 0 otherwise
  Mat Rinv;                    // R⁻¹ of the design (K for III and V)
  double q = 0.0, vRv = 0.0;   // q(x) and vᵀRv (VI, VII)
};

// What differs between the sections.
class ControllerDesign {
 public:
  virtual ~ControllerDesign() = default;
  virtual std::string name() const = 0;
  // Section III drives the actuator with u = τ (uncompensated); V–VII use the inverse N̂⁻¹.
  virtual bool uses_inverse() const = 0;
  // Section III uses (37) without projection; V–VII use (76).
  virtual bool projects_phi1() const = 0;
  // The storage includes ½Φ̃1ᵀΓ1⁻¹Φ̃1 (V1, V2) or not (V3 (80)).
  virtual bool storage_has_phi1() const = 0;
  // v, R⁻¹, q and vᵀRv from σ, μ and Ω1.
  virtual void stabilizer(ControllerSignals& s) const = 0;
  // The derivative of v along a change dΩ1 of the regressor at the signals s (σ, μ fixed): what
  // the force loop's Newton solve needs, since Ω1 depends on λ through ν̇ (33).
  virtual void stabilizer_derivative(const ControllerSignals& s, const Regressor& dOmega1,
                                     Vec& dv) const = 0;
  // Supply deficit w of the design's dissipation inequality, S(t) − S(0) + ∫w ≤ 0, given
  // ‖f̃‖², ‖Φ̃1‖², ‖d‖².
  virtual double supply_deficit(const ControllerSignals& s, double f2, double phi2,
                                double d2) const = 0;
  // Equation of the inequality, for summaries: "(42)", "(79)", "(96)", "(107)".
  virtual std::string inequality() const = 0;
};

struct ControllerGains {
  double Lambda = 5.0, kappa = 20.0, alpha = 1.0;
  Eigen::MatrixXd K, K_R;
  Eigen::VectorXd gamma;  // the design's γ's
};

struct AdaptationSettings {
  Eigen::MatrixXd Gamma1, Gamma2;  // diagonal, positive
  ParamVec phi1_hat0;
  Box phi1_box;
  Eigen::VectorXd phi2_hat0;
  Box phi2_box;
  ProjectionOptions projection;
  double e0 = 0.2;             // tanh width of the smooth inverses (54)
  double tau_d_filter = 0.01;  // s, first-order filter giving τ̇_d for the backlash inverse
};

struct TimeMode {
  TimeModeKind kind = TimeModeKind::kContinuous;
  SampleForce sample_force = SampleForce::kSolved;
  double Ts = 1e-3;                               // s, sampled: controller period
  double sensor_bandwidth = 2.0 * 3.14159265358979323846 * 100.0;  // rad/s, sensor: ω_s
};

struct ActuatorModel {
  ActuatorKind kind = ActuatorKind::kIdeal;
  std::vector<DeadzoneParams> deadzone;  // true parameters, per joint
  std::vector<BacklashParams> backlash;
  double backlash_relax = 1e-3;          // s, time constant of the continuous play operator
};

class AdaptiveController final : public ClosedLoopLaw {
 public:
  AdaptiveController(std::unique_ptr<ControllerDesign> design,
                     std::shared_ptr<const RobotModel> robot,
                     std::shared_ptr<const DesiredTrajectory> desired, Partition partition,
                     ControllerGains gains, AdaptationSettings adaptation, ActuatorModel actuator,
                     TimeMode mode = TimeMode{});

  std::string name() const override { return design_->name(); }
  const ControllerDesign& design() const { return *design_; }
  int num_states() const override { return n_states_; }
  void initial_states(const Measurement& m0, double* z0) const override;
  bool torque_depends_on_force() const override {
    return act_.kind != ActuatorKind::kBacklash && mode_.kind == TimeModeKind::kContinuous;
  }
  void torque(const Measurement& m, const VecC& lambda, Vec& tau) const override;
  // Continuous mode (where τ depends on λ): the chain (28) → (36) → v → (35)/(72) → (53) → (47),
  //   ∂τ_i/∂λ_j = N_i'(u_i) (∂u_i/∂τ_d,i) (α J_jᵀ + Ω1ʲᵀΦ̂1 + ∂v/∂Ω1[Ω1ʲ])_i,
  // with Ω1ʲ = ∂Ω1/∂λ_j (prepare() below) and N' the dead-zone's branch slope.
  bool torque_jacobian(const Measurement& m, const VecC& lambda, Vec& tau,
                       MatNC& dtau) const override;
  bool multiplier_guess(const Measurement& m, VecC& lambda) const override {
    lambda = desired_->lambda_d(m.input_time);
    return true;
  }
  void state_derivative(const Measurement& m, const VecC& lambda, const Vec& tau, const Vec& qdd,
                        double* zdot) const override;
  std::vector<std::string> signal_names() const override;
  void signals(const Measurement& m, const VecC& lambda, const Vec& tau, const Vec& qdd,
               double* out) const override;
  // λ_d steps, the exogenous input's jumps, and in sampled mode the sample instants k·Ts in (0, T).
  std::vector<double> breakpoints(double T) const override;
  int num_events() const override;
  void events(const Measurement& m, const VecC& lambda, const Vec& tau, double* g) const override;
  bool has_samples() const override { return mode_.kind == TimeModeKind::kSampled; }
  // Sampled mode: at t = k·Ts, hold u, τ_d, τ̇_d of the continuous law at (m, λ); a breakpoint
  // that is not a sample instant (a λ_d step off the grid) leaves z unchanged.
  void sample(const Measurement& m, const VecC& lambda, double* z) const override;
  bool sample_solves_loop() const override {
    return mode_.kind == TimeModeKind::kSampled && mode_.sample_force == SampleForce::kSolved &&
           act_.kind != ActuatorKind::kBacklash;  // backlash: τ is the play's memory, not λ's
  }
  // The torque of the continuous law's input at this instant (what a sample would hold).
  void sample_torque(const Measurement& m, const VecC& lambda, Vec& tau) const override;
  const TimeMode& time_mode() const { return mode_; }

  // Everything at one instant (for analyses and tests).
  void compute(const Measurement& m, const VecC& lambda, ControllerSignals& s) const;
  // Storage S of the design at an instant.
  double storage(const Measurement& m, const ControllerSignals& s) const;
  int num_phi2() const { return n2_; }

  // Attaches exogenous disturbance channels (exogenous.h); call before the controller is
  // simulated (it adds accounting states). The constraint is needed when the velocity channel is
  // on (L̇ at the measured θ̇); throws ConfigError when it is missing or a channel's size does not
  // match the robot. nullptr detaches.
  void set_exogenous(std::shared_ptr<const ExogenousInput> input,
                     std::shared_ptr<const Constraint> constraint);
  const ExogenousInput* exogenous() const { return exo_.get(); }

 private:
  void rates(const Measurement& m, const ControllerSignals& s, double* zdot) const;
  // The true-state output q(x) + v(x)ᵀRv(x), d_eff and e_Ω of the accounting (exogenous.h).
  void exogenous_accounting(const Measurement& m, const ControllerSignals& s, double& z_x,
                            Vec& d_eff, Vec& e_omega) const;
  // fresh: the input u of the continuous law at this instant even in sampled mode (what a sample
  // would hold), instead of the held one.
  void compute(const Measurement& m, const VecC& lambda, ControllerSignals& s, bool fresh) const;
  // An instant in two stages (controller.cpp), so that the force loop, which asks for τ at many
  // trial λ of one instant, repeats only the part that depends on λ:
  //   prepare  everything the measured force does not enter: θ̃, s, σ, ν, μ, the exogenous
  //            inputs, ν̇ at f̃ = 0 and the regressor (36) split by its linearity in ν̇,
  //            Ω1(λ) = Ω1(ν̇⁰) + Σ_j Δλ_j Ω1ʲ with Δλ = λ + w_λ − λ_d, ν̇ = ν̇⁰ + κ JᵀΔλ (33) and
  //            Ω1ʲ the regressor's acceleration part at κ J_jᵀ;
  //   finish   f̃ (28), ν̇ (33), Ω1 (36), v, τ_d (35)/(72), u (53)/(59), τ, and with
  //            `disturbance` also d (69).
  struct Prepared;
  struct PreparedEntry;
  void prepare(const Measurement& m, Prepared& p) const;
  // The prepared instant of m through a per-thread cache of the last two (controller.cpp).
  const PreparedEntry& prepared(const Measurement& m) const;
  // has_fixed: s already holds the λ-independent signals of p (a previous finish of p).
  void finish(const Measurement& m, const Prepared& p, const VecC& lambda, ControllerSignals& s,
              bool fresh, bool disturbance, bool has_fixed) const;
  void finish_disturbance(const Measurement& m, ControllerSignals& s) const;
  bool on_sample_grid(double t) const;
  // compute() through small per-thread caches of the last prepared instants and the last
  // evaluations (controller.cpp); the reference stays valid until the next evaluate() call on
  // this thread. disturbance = false may leave s.dist unset (what torque() needs).
  const ControllerSignals& evaluate(const Measurement& m, const VecC& lambda, bool fresh,
                                    bool disturbance = true) const;

  std::unique_ptr<ControllerDesign> design_;
  std::shared_ptr<const RobotModel> robot_;  // the controller uses only its structure (regressor);
                                             // the true M enters the accounting only
  std::shared_ptr<const DesiredTrajectory> desired_;
  Partition P_;
  ControllerGains g_;
  AdaptationSettings a_;
  ActuatorModel act_;
  TimeMode mode_;
  std::uint64_t serial_ = 0;  // unique per law object: the key of the evaluation caches
  bool inverse_ = false;
  int n_ = 0, r_ = 0, p_ = 0, n2_ = 0;
  // state layout
  std::shared_ptr<const ExogenousInput> exo_;
  std::shared_ptr<const Constraint> constraint_;
  bool exo_vel_ = false;
  // i_mode_: sampled: held u, τ_d, τ̇_d (3n); sensor: f_m (n)
  int i_mu_ = 0, i_phi1_ = 0, i_phi2_ = 0, i_bl_ = 0, i_filt_ = 0, i_mode_ = 0, i_acc_ = 0,
      n_states_ = 0;
  ParamVec phi1_true_;
  Eigen::VectorXd phi2_true_;
};

}  // namespace hinfcon
