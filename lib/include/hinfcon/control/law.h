#pragma once
// A control law as the closed loop sees it: from what is measured at an instant (θ, θ̇, the
// constraint geometry and the measured multiplier λ_m) and its own states z (estimates, filters,
// held inputs) to the command u, and ż. What the command does to the plant (τ = N(u) through the
// true actuator, the contact force it produces) belongs to the plant (plant/plant.h); the two meet
// in the simulator only (sim/closed_loop.h).
//
// An instant is evaluated in two stages on a workspace the caller owns (Pinocchio's Model/Data
// split): prepare() once per instant computes everything the measured force does not enter, and
// command() then costs only the λ-dependent part, because the force loop asks for u at many trial
// λ of one instant (paper/NOTES.md: the algebraic loop). command() is a pure function of the
// prepared instant and λ_m; rates() and signals() read the instant at its last command (the
// solved loop).
#include <cassert>
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/common/columns.h"
#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"

namespace hinfcon {

class AdaptiveLaw;

// The law's states z at an instant, owned: a copy taken when the instant is measured, never a
// view into the caller's state vector, so a Measurement cannot outlive what the law reads (issue
// 18: a pointer into a freed vector was read). assign() reuses the capacity, so an evaluation
// allocates nothing after the first; segment() checks its range in debug builds.
class LawStates {
 public:
  void assign(const double* z, int n) { v_.assign(z, z + n); }
  int size() const { return static_cast<int>(v_.size()); }
  const double* data() const { return v_.data(); }
  double operator[](int i) const {
    assert(i >= 0 && i < size());
    return v_[static_cast<std::size_t>(i)];
  }
  Eigen::Map<const Eigen::VectorXd> segment(int offset, int n) const {
    assert(offset >= 0 && n >= 0 && offset + n <= size());
    return Eigen::Map<const Eigen::VectorXd>(v_.data() + offset, n);
  }

 private:
  std::vector<double> v_;
};

// Everything known at one instant without the force: time, state on the manifold, the
// constraint geometry (Ψ, J, J̇ — the controller knows the surface) and L, L̇ (15).
struct Measurement {
  double t = 0.0;
  // Piecewise-constant inputs (λ_d) are read at this time: the start of the integration segment,
  // so an evaluation at the very end of a segment (t = a breakpoint) still sees the segment's value.
  double input_time = 0.0;
  Vec q, qd;
  ConstraintEval c;
  Mat L, L_dot;               // n×(n−m)
  LawStates z;  // the law's states (at least num_states() of them), a copy
};

// A law's per-instant data; each law defines its own.
class LawWorkspace {
 public:
  virtual ~LawWorkspace() = default;
};

class Law {
 public:
  virtual ~Law() = default;
  virtual std::string name() const = 0;
  virtual int num_states() const = 0;
  // z(0). Where the law needs a measured force before the first solved instant (a backlash
  // inverse's filter, the first sample, a sensor's f_m(0)) it takes lambda0, the force measured
  // at t0 before any torque has acted: λ_d(0) (plus a force channel's error w_λ(0)).
  virtual void initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const = 0;
  // False when u does not depend on the measured force: the simulator then computes λ in closed
  // form (and the force loop has no fold).
  virtual bool command_depends_on_force() const = 0;
  // Where the loop solve starts when there is no root to continue from (t = 0, after a jump): a
  // law whose command is affine in λ at f̃ = 0 returns λ_d, the root of its affine part. False:
  // the simulator starts from the multiplier of zero torque.
  virtual bool multiplier_guess(const Measurement& /*m*/, VecC& /*lambda*/) const { return false; }

  virtual std::unique_ptr<LawWorkspace> make_workspace() const = 0;
  virtual void prepare(const Measurement& m, LawWorkspace& w) const = 0;
  // u for the measured multiplier λ_m at the prepared instant; with du (n×m) also ∂u/∂λ_m. False
  // when du was asked for and the law has none (the loop then differentiates numerically).
  virtual bool command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
                       MatNC* du) const = 0;
  // ż at the instant's last command.
  virtual void rates(const Measurement& m, LawWorkspace& w, double* zdot) const = 0;
  // Times in (0, T) where the law's inputs jump (λ_d steps, sample instants): integration
  // restarts there.
  virtual std::vector<double> breakpoints(double /*T*/) const { return {}; }

  // Discrete-time part (a sampled-data law with zero-order hold). At every breakpoint the
  // simulator solves the instant with the states of the interval that ends there and calls
  // sample(), which writes the new held values into z; the integration restarts from them.
  virtual bool has_samples() const { return false; }
  // True when a sample measures the force of its own new input: the sample instant then solves
  // the loop of sample_command() (the command a sample taken at λ_m would hold).
  virtual bool sample_solves_loop() const { return false; }
  virtual bool sample_command(const Measurement& /*m*/, LawWorkspace& /*w*/,
                              const VecC& /*lambda_m*/, Vec& /*u*/, MatNC* /*du*/) const {
    return false;
  }
  virtual void sample(const Measurement& /*m*/, LawWorkspace& /*w*/, const VecC& /*lambda_m*/,
                      double* /*z*/) const {}
  // A held command cannot cross an actuator's kink between samples: no events are needed then.
  virtual bool holds_command() const { return false; }

  // The paper law inside (itself, or the law a time mode wraps), for the energy accounting and the
  // analyses; null for other laws.
  virtual const AdaptiveLaw* adaptive() const { return nullptr; }

  // The law's columns of the trajectory (common/columns.h), and their values at the instant's
  // last command, in the order declared.
  virtual void declare_signals(Columns& /*c*/) const {}
  virtual void signals(const Measurement& /*m*/, LawWorkspace& /*w*/, double* /*out*/) const {}
};

// A law without states whose command is a pure function of the measurement and λ_m (a baseline, a
// test law): command_of() is the whole law; the two-stage protocol above is done here.
class StatelessLaw : public Law {
 public:
  int num_states() const override { return 0; }
  void initial_states(const Measurement&, const VecC&, double*) const override {}
  std::unique_ptr<LawWorkspace> make_workspace() const override {
    return std::make_unique<LawWorkspace>();
  }
  void prepare(const Measurement&, LawWorkspace&) const override {}
  bool command(const Measurement& m, LawWorkspace&, const VecC& lambda_m, Vec& u,
               MatNC* du) const override {
    command_of(m, lambda_m, u);
    return du == nullptr;
  }
  void rates(const Measurement&, LawWorkspace&, double*) const override {}

 protected:
  virtual void command_of(const Measurement& m, const VecC& lambda_m, Vec& u) const = 0;
};

}  // namespace hinfcon
