#pragma once
// Exact simulation of the constrained manipulator (1)–(5) under a closed-loop law, on CVODES.
//
// Formulation: coordinate partitioning. The integrated state is y = [θ¹, θ̇¹, z]; at every
// evaluation θ² is solved from Ψ(θ¹, θ²) = 0 by Newton (to 1e-13) and θ̇² = −J2⁻¹J1θ̇¹ (13), so the
// position and velocity constraints hold to round-off by construction (no drift, no Baumgarte
// terms). The accelerations and the multiplier come from the full constrained equations
//   M θ̈ = τ(λ) + Jᵀλ − Cθ̇ − G,   J θ̈ + J̇ θ̇ = 0,
// i.e. the loop equation F(λ) = (J M⁻¹ Jᵀ) λ + J̇θ̇ + J M⁻¹ (τ(λ) − Cθ̇ − G) = 0, solved by Newton
// started from the last root (continuation); inside the integration first by chord steps from
// the root extrapolated in time, with Newton as the fallback (simulator.cpp). When τ does not
// depend on λ this is one linear solve. dF/dλ = J M⁻¹ (I + ∂τ/∂f) Jᵀ must stay nonsingular with positive determinant on the
// physical root (NOTES: Theorem 1, condition 3); a loop with no root (a fold) stops the run with a
// NumericalError naming the time and the state.
//
// Sampled-data laws (ClosedLoopLaw::has_samples): the law's breakpoints include its sample
// instants; at each one the integration stops, the instant is solved (with the held input, or
// with the loop of sample_torque() when the law's sample sees its own new input), the law writes
// its held values (sample()) and the integrator restarts from them.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hinfcon/common/kinds.h"
#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/robot/robot_model.h"
#include "hinfcon/sim/closed_loop.h"

namespace hinfcon {

struct Plant {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const Constraint> constraint;
  Partition partition;
};

struct SimOptions {
  double t0 = 0.0, T = 20.0;
  double rtol = 1e-8, atol = 1e-10;
  double output_rate = 100.0;     // samples per second (t0 and T always included)
  // Adams (fixed-point iteration) or BDF (Newton, dense direct solver).
  IntegratorMethod method = IntegratorMethod::kAdams;
  long max_steps = 500000;        // per interval between restarts
  // CVODE's smallest step (s). Approaching a fold of the force loop, every trial stage beyond it
  // fails (recoverably) and the accepted steps shrink towards the fold without reaching it; below
  // this step the run stops with the fold's message, its time and state. 0: 10 ε max(1, |T|),
  // a tenth of the lower bound CVODE puts on its own initial step (100 ε |t|), so it never limits
  // a step CVODE would choose (at rtol 1e-9 restart steps of a few 1e-12 s occur).
  double min_step = 0.0;
  double singular_tol = 1e-6;     // |det J2| below this (relative to max(1, |J|)^m) stops the run
  double loop_tol = 1e-12;        // |F(λ)| at the solved loop, scaled by 1 + |J M⁻¹ Jᵀ λ|
  double on_manifold_tol = 1e-9;  // |Ψ(θ(0))| accepted without projection
  bool project_start = false;     // put θ(0) on Ψ = 0 (θ¹ kept) instead of refusing it
  // Errors that stop the run are returned in the trajectory (stopped_early, message) instead of
  // thrown, so the part that was computed can still be written.
  bool keep_partial_on_failure = true;
  // Every k-th recorded sample (0: never), count the roots of a single-constraint loop by sign
  // changes of g(λ) = λ − λ_plant(τ(λ)) on 100 intervals of [λ* − W, λ* + W], W = 20 N + 2|λ*|,
  // plus the root pairs hidden inside an interval where the slope of g changes sign (simulator.cpp).
  int root_count_every = 10;
  // A plant state (θ¹, θ̇¹), multiplier or acceleration beyond this magnitude (or not finite)
  // stops the run: the closed loop diverged. A recoverable failure at a trial stage, like a fold.
  double divergence_limit = 1e10;
};

struct SolverStats {
  std::string method;
  long steps = 0, rhs_evals = 0, error_test_failures = 0, nonlinear_iterations = 0,
       nonlinear_failures = 0;
  long events = 0, restarts = 0;
  long loop_solves = 0, loop_iterations = 0;
  // Wall time inside the force-loop solve (Newton, slope check; the closed form when τ does not
  // depend on λ) and inside the root counting scans, both part of wall_time_s.
  double loop_solve_s = 0.0, root_count_s = 0.0;
  double last_step = 0.0;
};

struct Trajectory {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;  // one per sample, in `names` order
  SolverStats stats;
  double wall_time_s = 0.0;               // in-process wall time of the integration
  std::string start_note;                 // e.g. "theta(0) projected onto Psi = 0 (|dtheta2| = …)"
  bool stopped_early = false;
  double stop_time = 0.0;
  std::string stop_message;

  int column(const std::string& name) const;  // throws ConfigError for an unknown name
  std::vector<double> series(const std::string& name) const;
  double max_abs(const std::string& name) const;
};

class Simulator {
 public:
  Simulator(Plant plant, const ClosedLoopLaw& law, SimOptions options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Runs from θ(0), θ̇(0). θ(0) must satisfy |Ψ| ≤ on_manifold_tol unless project_start is set;
  // θ̇(0) is made consistent through θ̇² = −J2⁻¹J1θ̇¹ and the change reported in start_note.
  Trajectory run(const Vec& q0, const Vec& qd0);

  // Evaluates the solved instant at (t, y) without integrating (for tests and analyses):
  // θ, θ̇ on the manifold, λ, τ and θ̈.
  struct Instant {
    Measurement m;
    VecC lambda;
    Vec tau, qdd;
    double loop_residual = 0.0;
    int loop_iterations = 0;
    // det dG/dλ = det(I + A⁻¹ J M⁻¹ ∂τ/∂λ), G = λ − λ_plant(τ(λ)), of the sign of det dF/dλ: at
    // the root here and in recorded samples, at the chord's start inside the integration
    double loop_slope = 0.0;
    int loop_roots = 1;       // roots of the loop found by the scan (recorded samples only)
  };
  void solve_instant(double t, const double* y, Instant& out);
  // Sets the configuration whose θ² starts the Newton solve of solve_instant (the branch).
  void set_continuation(const Vec& q);
  int state_size() const;

  const Plant& plant() const { return plant_; }

 private:
  struct Impl;
  // solve_instant; at_sample: the instant at a sample of a sampled-data law (ClosedLoopLaw::
  // sample_solves_loop), where the loop of the law's sample_torque() is solved instead.
  // slope_at_root: Instant::loop_slope at the root (false inside the integration's callbacks:
  // there the chord solve keeps the slope of its start, simulator.cpp).
  void solve(double t, const double* y, Instant& out, bool at_sample, bool slope_at_root);
  Plant plant_;
  const ClosedLoopLaw& law_;
  SimOptions opt_;
  std::unique_ptr<Impl> impl_;
  bool count_roots_ = false;
};

}  // namespace hinfcon
