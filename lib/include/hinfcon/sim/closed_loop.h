#pragma once
// The closed loop: the true plant (plant/plant.h), a control law (control/law.h), the exogenous
// disturbance channels (control/exogenous.h) and, for the paper's laws, the energy accounting
// (sim/accounting.h). The only place where what is true and what is estimated meet.
//
// Integrated state y = [θ¹ (r), θ̇¹ (r) | z], z = [the law's states | the actuator's memory | the
// accounting]: the plant's independent coordinates and the closed loop's states.
// At an instant: θ, θ̇ on the manifold; what the law reads (θ̇ + w_v, λ + w_λ); the law's command
// u; the torque τ = N(u) + w_τ; the plant's multiplier λ_plant(τ) and θ̈.
#include <memory>
#include <optional>

#include "hinfcon/control/exogenous.h"
#include "hinfcon/control/law.h"
#include "hinfcon/plant/plant.h"
#include "hinfcon/sim/accounting.h"

namespace hinfcon {

class ClosedLoop {
 public:
  // Throws ConfigError when the plant is incomplete, sizes disagree, or a channel's size does not
  // match the robot.
  ClosedLoop(Plant plant, const Law& law, std::shared_ptr<const ExogenousInput> exogenous);

  const Plant& plant() const { return plant_; }
  const Law& law() const { return law_; }
  const ExogenousInput* exogenous() const { return exo_.get(); }
  int independent() const { return r_; }
  // |y| = 2r + |z|.
  int state_size() const { return 2 * r_ + num_states(); }
  // |z|: the law's, the actuator's and the accounting's states.
  int num_states() const { return acc_off_ + (acc_ ? acc_->num_states() : 0); }
  int actuator_offset() const { return act_off_; }  // in z

  // τ depends on λ: the loop must be solved (the law's command sees the force and the actuator
  // passes the command on instantly).
  bool force_dependent() const {
    return law_.command_depends_on_force() && plant_.actuator.memoryless();
  }
  // A sample instant solves the loop of the law's sample command.
  bool sample_loop() const {
    return law_.has_samples() && law_.sample_solves_loop() && plant_.actuator.memoryless();
  }
  // The actuator's kinks, unless the law holds its command between samples.
  int num_events() const { return law_.holds_command() ? 0 : plant_.actuator.num_events(); }
  // The law's breakpoints and the exogenous input's jumps in (0, T), sorted.
  std::vector<double> breakpoints(double T) const;

  // One instant's data (the loop solve evaluates τ at many trial λ of one instant). It owns a copy
  // of the states it was prepared with (m.z, Measurement's LawStates), so it stays valid when the
  // caller's state vector goes away.
  struct Instant {
    Measurement m;      // the true state on the manifold (m.z: all of the closed loop's states)
    Measurement m_law;  // what the law reads: θ̇ + w_v (m itself without a velocity channel)
    PlantInstant plant;
    std::unique_ptr<LawWorkspace> law;
    ExoValues w;
    // The closed loop's states at this instant (the copy in m.z).
    const double* z() const { return m.z.data(); }
    VecC lambda;                // the multiplier, once solved
    Vec u, tau, qdd;            // the command and torque at the last torque() call
    double loop_residual = 0.0, loop_slope = 0.0;
    int loop_iterations = 0, loop_roots = 1;
    bool velocity_error = false;  // m_law differs from m
    // The λ (and sample flag) of the last torque() call, whose u, τ and law signals are current:
    // a repeated call (the root after the solve found it) is not recomputed.
    VecC command_lambda;
    bool command_valid = false, command_sample = false;
  };
  Instant make_instant() const;

  // Puts y on the manifold (measure_on_manifold) and prepares the instant with z = y + 2r. q_guess
  // carries θ² from instant to instant.
  void measure(double t, double input_time, const double* y, double singular_tol, Vec& q_guess,
               Instant& in) const;
  // Prepares the instant of in.m (filled by the caller: t, input_time, θ, θ̇ on the manifold, the
  // constraint geometry, L, L̇) with a copy of the states z: factors the plant, reads the
  // exogenous input and prepares the law.
  void prepare(Instant& in, const double* z) const;
  // τ(λ) at the instant: the law's command for the measured force λ + w_λ through N(u) + w_τ,
  // with dτ/dλ when asked (false: no derivative). sample: the law's sample command.
  bool torque(Instant& in, const VecC& lambda, Vec& tau, MatNC* dtau, bool sample) const;
  // ẏ at the instant (the law's last command is the solved loop's; in.qdd the plant's θ̈).
  void derivative(Instant& in, double* ydot) const;
  // ż alone (the law, the actuator, the accounting) at the instant's last command.
  void rates(Instant& in, double* zdot) const;
  void events(const Instant& in, double* g) const { plant_.actuator.events(in.u, g); }
  // The law's held values at a sample instant, written into the law's part of z.
  void sample(Instant& in, double* z) const;

  // z(0) of the law, the actuator and the accounting, at the start (θ0, θ̇0 on the manifold),
  // with the force measured as λ_d(0) where a part needs one (control/law.h).
  void initial_states(const Measurement& m0, double* z0) const;
  void declare_signals(Columns& c) const;
  void signals(Instant& in, double* out) const;

 private:
  void read_exogenous(double t, double input_time, Instant& in) const;
  AccountingInstant accounting_instant(const Instant& in, const double* zdot_law) const;

  Plant plant_;
  const Law& law_;
  std::shared_ptr<const ExogenousInput> exo_;
  std::optional<Accounting> acc_;
  int n_ = 0, m_ = 0, r_ = 0, act_off_ = 0, acc_off_ = 0;
  int law_columns_ = 0;  // the law's columns of the trajectory
};

}  // namespace hinfcon
