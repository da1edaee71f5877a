#pragma once
// What drives the constrained plant: a law that maps the measurement (θ, θ̇ and the measured
// constraint force f = Jᵀλ) and its own states z (controller estimates, filters, actuator memory,
// running integrals) to the joint torque τ, and gives ż.
//
// τ may depend on λ: the contact force and the controller form an algebraic loop
// (paper/NOTES.md). The simulator solves that loop exactly at every evaluation, calling torque()
// for trial values of λ; a law must therefore make torque() a pure function of its arguments.
#include <cstdint>
#include <string>
#include <vector>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"

namespace hinfcon {

// Everything known at one instant without the force: time, state on the manifold, the
// constraint geometry (Ψ, J, J̇ — the controller knows the surface) and L, L̇ (15).
struct Measurement {
  double t = 0.0;
  // Piecewise-constant inputs (λ_d) are read at this time: the start of the integration segment,
  // so an evaluation at the very end of a segment (t = a breakpoint) still sees the segment's value.
  double input_time = 0.0;
  Vec q, qd;
  ConstraintEval c;
  Mat L, L_dot;       // n×(n−m)
  const double* z = nullptr;  // the law's states (num_states() of them)
  // Non-zero: a number unique to this instant (the simulator numbers each solve), which a law may
  // use as the key of its caches instead of comparing t, θ, θ̇ and z. Whoever changes the fields
  // (or what z points to) of a numbered Measurement must set instant = 0 or a new number.
  std::uint64_t instant = 0;
};

// A fresh instant number (Measurement::instant), unique in the process.
std::uint64_t next_instant_number();

class ClosedLoopLaw {
 public:
  virtual ~ClosedLoopLaw() = default;
  virtual std::string name() const = 0;
  virtual int num_states() const = 0;
  virtual void initial_states(const Measurement& m0, double* z0) const = 0;
  // False when τ does not depend on λ: the simulator then computes λ in closed form.
  virtual bool torque_depends_on_force() const = 0;
  // Where the loop solve starts when there is no previous root to continue from (t = 0): a law
  // whose torque is affine in λ at f̃ = 0 returns λ_d, the root of its affine part. False: the
  // simulator starts from the multiplier of zero torque.
  virtual bool multiplier_guess(const Measurement& /*m*/, VecC& /*lambda*/) const { return false; }
  // The joint torque for multiplier λ (measured force f = Jᵀλ).
  virtual void torque(const Measurement& m, const VecC& lambda, Vec& tau) const = 0;
  // τ and its derivative ∂τ/∂λ (n×m) at λ, for the Newton solve of the loop. False: the law has
  // no derivative here, and the simulator differentiates torque() by forward differences.
  virtual bool torque_jacobian(const Measurement& /*m*/, const VecC& /*lambda*/, Vec& /*tau*/,
                               MatNC& /*dtau*/) const {
    return false;
  }
  // ż at the solved loop; qdd is the plant's acceleration.
  virtual void state_derivative(const Measurement& m, const VecC& lambda, const Vec& tau,
                                const Vec& qdd, double* zdot) const = 0;
  // Extra columns for the trajectory, and their values at a solved instant.
  virtual std::vector<std::string> signal_names() const { return {}; }
  virtual void signals(const Measurement& /*m*/, const VecC& /*lambda*/, const Vec& /*tau*/,
                       const Vec& /*qdd*/, double* /*out*/) const {}
  // Times in (0, T) where the law's inputs jump (λ_d steps): integration restarts there.
  virtual std::vector<double> breakpoints(double /*T*/) const { return {}; }
  // Event functions g_k (zero at a non-smooth point, e.g. a dead-zone breakpoint): the simulator
  // locates each zero crossing and restarts the integrator there instead of stepping over it.
  virtual int num_events() const { return 0; }
  virtual void events(const Measurement& /*m*/, const VecC& /*lambda*/, const Vec& /*tau*/,
                      double* /*g*/) const {}
  // Discrete-time part of a law (a sampled-data controller with zero-order hold). When true, the
  // simulator calls sample() at every breakpoint t_k (the integrator stops there anyway), after
  // solving the instant with the states of the interval that ends at t_k, and restarts the
  // integration from the states sample() wrote. The law's held values live in z with zero
  // derivative, so torque() stays a pure function of (m, λ) between samples.
  virtual bool has_samples() const { return false; }
  virtual void sample(const Measurement& /*m*/, const VecC& /*lambda*/, double* /*z*/) const {}
  // True when the force a sample measures is that of the new input (the sample solves the
  // controller-contact loop at t_k, with sample_torque(): the torque the law would apply from a
  // sample taken with multiplier λ); false when it is the force under the input held until t_k.
  virtual bool sample_solves_loop() const { return false; }
  virtual void sample_torque(const Measurement& /*m*/, const VecC& /*lambda*/,
                             Vec& /*tau*/) const {}
};

}  // namespace hinfcon
